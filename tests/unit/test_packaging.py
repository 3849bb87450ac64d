"""A non-editable install (`pip install .`) ships exactly the packages pyproject.toml lists:
every folder of Python code in the repository must be among them."""

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
MAPPED = {"fem_impact": "fem_impact", "modal": "fem_impact.modal", "meshes": "fem_impact.meshes",
          "compare": "fem_impact.compare"}


def _listed():
    if sys.version_info < (3, 11):
        pytest.skip("tomllib is Python 3.11+")
    import tomllib
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]
    return set(config["packages"]), config["package-dir"]


def test_every_code_folder_is_an_installed_package():
    listed, package_dir = _listed()
    assert {v: k for k, v in package_dir.items()} == MAPPED
    found = set()
    for top, name in MAPPED.items():
        for init in (ROOT / top).rglob("__init__.py"):
            relative = init.parent.relative_to(ROOT / top).parts
            found.add(".".join((name, *relative)))
    assert found <= listed, f"packages missing from pyproject.toml: {sorted(found - listed)}"
    assert listed <= found | {"fem_impact.scene.builtin", "fem_impact.meshes"}, sorted(listed - found)


def test_project_urls_and_licence_metadata():
    """pip show's links and licence: Homepage, Documentation, Source, Changelog; with no
    public host known they are paths in the source tree, and each must exist. The licence
    is a PEP 639 expression with its file (setuptools refuses licence classifiers beside it)."""
    if sys.version_info < (3, 11):
        pytest.skip("tomllib is Python 3.11+")
    import tomllib
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    urls = project["urls"]
    assert set(urls) == {"Homepage", "Documentation", "Source", "Changelog"}
    for label, url in urls.items():
        if "://" not in url:
            assert (ROOT / url).exists(), (label, url)
    assert project["license"] == "BSD-3-Clause" and project["license-files"] == ["LICENSE"]
    assert not [c for c in project["classifiers"] if c.startswith("License ::")]
    extras = project["optional-dependencies"]
    heavy = ("pyvista", "dask", "pyarrow")
    assert not [r for r in extras["dev"] for h in heavy if r.startswith(h)]
    assert all(any(r.startswith(h) for r in extras["test"]) for h in heavy)
