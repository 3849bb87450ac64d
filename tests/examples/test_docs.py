"""The documentation site builds with warnings as errors, and a broken internal link or
heading anchor fails that build (the CI step of .ci/run). Needs the `docs` extra."""

import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("sphinx", reason="the documentation site needs the 'docs' extra")
pytest.importorskip("myst_parser", reason="the documentation site needs the 'docs' extra")

pytestmark = [pytest.mark.example, pytest.mark.timeout(300)]
ROOT = Path(__file__).resolve().parents[2]
# what docs/ imports from beside it (linked); what it includes is copied, since Sphinx
# resolves the links of an included file from where the file really is
BESIDE = ("fem_impact", "modal", "compare", "meshes")


def _build(source: Path, out: Path):
    return subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b",
                           "html", str(source), str(out)], capture_output=True, text=True,
                          timeout=280)


def _copy_of_the_docs(tmp_path) -> Path:
    """docs/ copied (without its build), the code it documents linked beside it."""
    import shutil
    shutil.copytree(ROOT / "docs", tmp_path / "docs", ignore=shutil.ignore_patterns("_build"))
    for name in BESIDE:
        (tmp_path / name).symlink_to(ROOT / name)
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    for name in ("README.md", "CHANGELOG.md", "CITATION.cff", "LICENSE"):
        shutil.copy(ROOT / name, tmp_path / name)
    return tmp_path / "docs"


def test_site_builds_without_warnings_and_has_the_generated_pages(tmp_path):
    done = _build(ROOT / "docs", tmp_path / "html")
    assert done.returncode == 0, done.stderr[-4000:]
    scenes = (tmp_path / "html" / "scenes.html").read_text(encoding="utf-8")
    assert "yield_pressure" in scenes and "second_moment_of_area" in scenes
    cli = (tmp_path / "html" / "cli.html").read_text(encoding="utf-8")
    assert "--scheduler" in cli and "--mass" in cli            # sweep's and modes' options
    api = (tmp_path / "html" / "api.html").read_text(encoding="utf-8")
    assert 'id="fem_impact.simulate"' in api and 'id="fem_impact.sweep"' in api


def test_a_broken_link_or_anchor_fails_and_a_new_page_joins_the_navigation(tmp_path):
    docs = _copy_of_the_docs(tmp_path)
    (docs / "new-page.md").write_text("# A page added later\n\nSee [the model](model.md#1-planar-"
                                      "floating-frame-of-reference-ffr-for-a-slender-body).\n")
    done = _build(docs, tmp_path / "ok")
    assert done.returncode == 0, done.stderr[-4000:]
    assert 'href="new-page.html"' in (tmp_path / "ok" / "index.html").read_text(encoding="utf-8")
    (docs / "broken.md").write_text("# Broken\n\n[gone](no-such-page.md) and "
                                    "[no heading](model.md#no-such-section)\n")
    done = _build(docs, tmp_path / "broken")
    assert done.returncode != 0
    assert "no-such-page.md" in done.stderr and "no-such-section" in done.stderr
