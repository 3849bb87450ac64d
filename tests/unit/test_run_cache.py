"""The convergence studies' run cache: keys follow the scene and the code, writes are atomic."""

from __future__ import annotations

import json

import fem_impact.compare.convergence.runs as runs
from fem_impact import load_scene


def test_key_depends_on_scene_and_code(monkeypatch):
    base = load_scene("axial-free")
    other = load_scene("axial-free", ["bodies.rod.modes.count=12"])
    assert runs.scene_key(base) == runs.scene_key(load_scene("axial-free"))
    assert runs.scene_key(base) != runs.scene_key(other)
    before = runs.scene_key(base)
    monkeypatch.setattr(runs, "code_fingerprint", lambda: "edited physics")
    assert runs.scene_key(base) != before


def test_fingerprint_follows_file_contents_and_names(tmp_path, monkeypatch):
    """An edit that keeps a file's name and size must change the fingerprint (a cached e
    from other code would be reused otherwise); files of other kinds must not."""
    (tmp_path / "physics").mkdir()
    source = tmp_path / "physics" / "contact.py"
    source.write_text("EXPONENT = 1.5\n")
    monkeypatch.setattr(runs, "source_roots", lambda: [tmp_path])

    def fingerprint():
        runs.code_fingerprint.cache_clear()
        return runs.code_fingerprint()

    first = fingerprint()
    assert first == fingerprint() and len(first) == 20
    source.write_text("EXPONENT = 2.5\n")                 # same name, same size
    assert fingerprint() != first
    source.write_text("EXPONENT = 1.5\n")
    assert fingerprint() == first
    source.rename(tmp_path / "physics" / "contacts.py")
    assert fingerprint() != first
    (tmp_path / "physics" / "contacts.py").rename(source)
    (tmp_path / "notes.txt").write_text("not code")
    assert fingerprint() == first
    runs.code_fingerprint.cache_clear()


def test_fingerprint_covers_the_physics_sources():
    import fem_impact
    import fem_impact.meshes
    import fem_impact.modal
    roots = {p.resolve() for p in runs.source_roots()}
    for package in (fem_impact, fem_impact.modal, fem_impact.meshes):
        assert runs.Path(package.__file__).parent.resolve() in roots
    names = [p.name for root in roots for p in root.rglob("*") if p.suffix in runs.SOURCE_SUFFIXES]
    assert {"bodies.py", "hertz.py", "analytic.py", "axial-free.toml", "rod-1.5m.vtk"} <= set(names)


def test_cache_round_trip_and_merge(tmp_path):
    path = tmp_path / "runs.json"
    a = runs.RunCache(path)
    a.put("k1", {"e": 0.5})
    a.save()
    b = runs.RunCache(path)          # a second study sharing the file
    b.put("k2", {"e": 0.6})
    a.put("k3", {"e": 0.7})
    b.save()
    a.save()
    assert set(json.loads(path.read_text())["runs"]) == {"k1", "k2", "k3"}
    assert not list(tmp_path.glob(".cache-*"))       # no temporary file left behind
    path.write_text("{not json")
    assert runs.RunCache(path).runs == {}            # unreadable: start afresh
