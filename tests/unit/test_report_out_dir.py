"""`report --out DIR` replaces DIR as a whole, so it must only ever hold what the report
wrote: a folder with anything else is refused (exit 2 naming --out), never emptied."""

from __future__ import annotations

import os

import pytest

from fem_impact.cli import main
from fem_impact.compare.report import build
from fem_impact.errors import SceneError

pytestmark = pytest.mark.timeout(60)


# how the report's files begin (as the report has written them since 2026-12-15)
WRITTEN = {"report.html": f"<!DOCTYPE html>\n<html>\n<head>\n<title>{build.TITLE}</title>",
           "report.md": f"# {build.TITLE} (quick)\n\nScenes: axial-free.",
           "report.json": '{\n "command": "fem-impact report", "scenes": []}',
           "runs.json": '{"version": "0.3.0",\n"digests": {},\n"runs": {\n\n}}\n'}


def _report(folder, extra=()):
    """A folder laid out like a finished report (as earlier versions wrote it, too)."""
    folder.mkdir()
    for name in build.REPORT_FILES:
        (folder / name).write_text(WRITTEN[name])
    (folder / "figures").mkdir()
    (folder / "figures" / "force.png").write_bytes(b"\x89PNG")
    for name in extra:
        (folder / name).write_text("mine")
    return folder


def _tester_project(tmp_path):
    """The exploratory tester's folder: one report-named file beside the user's code."""
    proj = tmp_path / "proj"
    proj.mkdir()
    (proj / "runs.json").write_text("{}")
    (proj / "main.py").write_text("code")
    (proj / "src").mkdir()
    return proj


def _snapshot(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def test_the_cli_refuses_a_folder_holding_user_files_and_leaves_it_as_it_was(tmp_path, capsys):
    proj = _tester_project(tmp_path)
    before = _snapshot(proj)
    assert main(["report", "--out", str(proj), "--quick", "axial-free"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("fem-impact report: error: --out: ") and "--out: --out" not in err
    assert "main.py, src" in err and "Traceback" not in err
    assert "new or empty folder" in err and "previous report only" in err
    assert _snapshot(proj) == before and (proj / "main.py").read_text() == "code"


@pytest.mark.parametrize("make, named", [
    (_tester_project, "main.py"),
    (lambda t: _report(t / "r", extra=["notes.txt"]), "notes.txt"),
    (lambda t: _report(t / "r", extra=["figures/mine.txt"]), "figures/mine.txt"),
    (lambda t: _report(t / "r", extra=[".hidden"]), ".hidden"),
])
def test_a_folder_with_anything_the_report_did_not_write_is_refused(tmp_path, make, named):
    folder = make(tmp_path)
    with pytest.raises(SceneError) as info:
        build.check_out_dir(folder)
    assert info.value.field == "--out" and named in str(info.value)


@pytest.mark.parametrize("name, mine", [
    ("report.json", '{"title": "my own report", "pages": 3}'),
    ("report.json", "not JSON at all"),
    ("report.md", "# Weekly report\n"),
    ("report.html", "<html><title>Q3 report</title></html>"),
    ("runs.json", '{"runs": 5, "athlete": "me"}'),
    ("runs.json", "[]"),
])
def test_a_users_own_file_of_a_reports_name_is_not_taken_for_the_reports(tmp_path, name, mine):
    """A folder holding only `report.json` (say) of the user's own was taken for a previous
    report and replaced as a whole: the file must read as the report writes it."""
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / name).write_text(mine)
    with pytest.raises(SceneError) as info:
        build.check_out_dir(folder)
    assert info.value.field == "--out" and f"holds {name}," in str(info.value)
    assert (folder / name).read_text() == mine


def test_each_file_of_a_previous_report_is_recognised_alone(tmp_path):
    """A run stopped before the swap leaves runs.json alone; any one of the files, as the
    report writes it, is a previous report's."""
    for name, text in WRITTEN.items():
        folder = tmp_path / name.replace(".", "-")
        folder.mkdir()
        (folder / name).write_text(text)
        assert build.check_out_dir(folder) == folder


def test_links_and_figures_without_a_report_are_not_taken_for_the_reports(tmp_path):
    mine = tmp_path / "mine.json"
    mine.write_text("{}")
    folder = tmp_path / "r"
    folder.mkdir()
    os.symlink(mine, folder / "runs.json")               # removing it is not ours to do
    with pytest.raises(SceneError, match="runs.json"):
        build.check_out_dir(folder)
    plots = tmp_path / "plots"
    (plots / "figures").mkdir(parents=True)
    (plots / "figures" / "fig1.png").write_bytes(b"\x89PNG")   # no report.md beside them
    with pytest.raises(SceneError, match="holds figures,"):
        build.check_out_dir(plots)


def test_new_empty_and_previous_report_folders_are_accepted(tmp_path):
    assert build.check_out_dir(tmp_path / "new") == tmp_path / "new"
    (tmp_path / "empty").mkdir()
    build.check_out_dir(tmp_path / "empty")
    killed = _report(tmp_path / "r", extra=[".runs.json.k3j2x9.tmp"])   # a run killed mid-save
    assert build.check_out_dir(killed) == killed
    first = tmp_path / "first"                   # a first run stopped before the swap
    first.mkdir()
    (first / "runs.json").write_text("{}")
    build.check_out_dir(first)


def test_the_swap_refuses_when_a_user_file_appeared_during_the_run(tmp_path):
    out = _report(tmp_path / "r")
    new = tmp_path / ".r.tmp-1"
    new.mkdir()
    (new / "report.html").write_text("new")
    (out / "draft.txt").write_text("written while the report ran")
    with pytest.raises(SceneError, match="draft.txt"):
        build._replace(new, out)
    assert (out / "draft.txt").read_text() == "written while the report ran"
    assert (out / "report.html").read_text() == WRITTEN["report.html"]


def test_the_swap_replaces_a_previous_report_and_leaves_nothing_beside_it(tmp_path, monkeypatch):
    out = _report(tmp_path / "r")
    new = tmp_path / ".r.tmp-1"
    new.mkdir()
    (new / "report.html").write_text("new")
    monkeypatch.chdir(out)                              # `--out .`: the folder has no name
    build._replace(new, build.Path("."))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]
    assert _snapshot(tmp_path / "r") == ["report.html"]


def test_a_cache_inside_the_report_folder_is_refused_before_anything_runs(tmp_path):
    """The swap would take a --cache file inside OUT with it."""
    out = tmp_path / "r"
    with pytest.raises(SceneError) as info:
        build.generate_report(["axial-free"], out, quick=True, cache_path=out / "mine.json",
                              progress=False)
    assert info.value.field == "--cache" and "outside" in str(info.value)
    assert not out.exists() and not list(tmp_path.iterdir())
    build.check_cache_path(out / "runs.json", out)             # the report's own cache
    build.check_cache_path(tmp_path / "cache.json", out)
    build.check_cache_path(None, out)


def test_a_scene_named_twice_is_reported_once(tmp_path, monkeypatch):
    """`report axial-free axial-free` computed and wrote every section twice."""
    seen = []

    class Stop(Exception):
        pass

    def compute(names, *args, **kwargs):
        seen.append(list(names))
        raise Stop
    monkeypatch.setattr(build, "compute", compute)
    with pytest.raises(Stop):
        build.generate_report(["axial-free", "axial-rigid", "axial-free"], out=tmp_path / "r", progress=False)
    assert seen == [["axial-free", "axial-rigid"]]
    assert not (tmp_path / "r").exists()
