"""A kernel cache folder that cannot be written: runs go interpreted with one line on
stderr where nothing is cached yet; `solver.jit = true` and `fem-impact compile` are refused
naming the fix. No kernel is compiled here (the runs below are interpreted)."""

import os
import subprocess
import sys

import pytest

from fem_impact.errors import SceneError
from fem_impact.solvers.kernel import jit, notices

pytestmark = [pytest.mark.skipif(not jit.numba_available(), reason="numba is not installed"),
              pytest.mark.timeout(60)]


@pytest.fixture
def unwritable(tmp_path, monkeypatch):
    """XDG_CACHE_HOME a regular file (as a read-only mount, nothing can be made under it)."""
    home = tmp_path / "file"
    home.write_text("not a folder")
    monkeypatch.setenv("XDG_CACHE_HOME", str(home))
    monkeypatch.delenv("FEM_IMPACT_JIT", raising=False)
    monkeypatch.setattr(notices, "_ANNOUNCED", set())
    monkeypatch.setattr(jit, "_COMPILED", {})
    jit._cannot_compile.cache_clear()
    jit._unwritable.cache_clear()
    yield home
    jit._cannot_compile.cache_clear()
    jit._unwritable.cache_clear()


def test_a_writable_cache_folder_is_made(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert jit.cache_unwritable() == "" and jit.cache_dir().is_dir()
    assert not [p for p in jit.cache_dir().iterdir() if p.name.startswith(".probe-")]   # the probe file gone


def test_auto_runs_interpreted_and_says_so_once(unwritable, capsys):
    assert "cannot be written" in jit.cache_unwritable()
    assert jit.use_compiled("auto", True) is False
    assert jit.use_compiled("auto", True) is False
    said = capsys.readouterr().err
    assert said.count("this process runs the kernel interpreted") == 1 and "XDG_CACHE_HOME" in said


def test_true_is_refused_naming_the_field_and_the_fix(unwritable, capsys):
    with pytest.raises(SceneError) as refused:
        jit.use_compiled(True, True)
    assert refused.value.field == "solver.jit" and "XDG_CACHE_HOME" in str(refused.value)
    assert "interpreted (the same results" not in capsys.readouterr().err     # nothing contradicts it


def test_a_warm_cache_is_read_where_it_cannot_be_written(unwritable, monkeypatch, capsys):
    monkeypatch.setattr(jit, "cache_is_warm", lambda kind="linear": True)
    assert jit.use_compiled("auto", True) is True and capsys.readouterr().err == ""


def test_a_piece_not_in_the_cache_runs_as_written(unwritable):
    from fem_impact.solvers.kernel import basis
    assert jit.compiled_function(basis.fill_slot) is basis.fill_slot


def _cli(args, home):
    env = dict(os.environ, XDG_CACHE_HOME=str(home))
    env.pop("FEM_IMPACT_JIT", None)
    return subprocess.run([sys.executable, "-m", "fem_impact", *args], env=env, capture_output=True,
                          text=True, timeout=50)


def test_the_cli_runs_interpreted_and_compile_is_refused(tmp_path):
    home = tmp_path / "file"
    home.write_text("not a folder")
    done = _cli(["run", "axial-free", "--set", "bodies.rod.modes.count=4"], home)
    assert done.returncode == 0, done.stderr
    assert "e = " in done.stdout and "runs the kernel interpreted" in done.stderr
    assert "Traceback" not in done.stderr and "compiling" not in done.stderr
    refused = _cli(["compile"], home)
    assert refused.returncode == 2 and "XDG_CACHE_HOME" in refused.stderr and "Traceback" not in refused.stderr
    assert home.read_text() == "not a folder"
