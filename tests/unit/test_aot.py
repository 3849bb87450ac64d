"""The linear core built ahead of time (solvers/kernel/aot.py): where its module lives, a
module that cannot be loaded, a build that fails, Ctrl-C during a build. No compiling here:
the real build is the session's warm-up (tests/conftest.py) and its results are checked in
tests/examples/test_compiled_kernel.py."""

import importlib.machinery
import io
import os
import signal
import sys

import numpy as np
import pytest

from fem_impact.solvers.kernel import aot, jit, notices
from fem_impact.solvers.kernel.linear import run_linear as CORE

pytestmark = pytest.mark.timeout(60)


TYPES = aot.argument_types((np.zeros(3), 1.0))


def test_the_module_is_named_for_this_cpu_these_argument_types_and_this_python(tmp_path):
    path = aot.module_path(tmp_path, CORE, TYPES)
    assert path.parent == tmp_path
    assert path.name.startswith(f"fem_impact_run_linear-{aot.host_cpu()}-")
    assert path.name.endswith(importlib.machinery.EXTENSION_SUFFIXES[0])
    assert len(aot.host_cpu()) == 12 and int(aot.host_cpu(), 16) >= 0
    assert not aot.any_built(tmp_path, CORE)
    path.write_bytes(b"")
    assert aot.any_built(tmp_path, CORE)


@pytest.mark.parametrize("other", [
    (np.zeros(3, dtype=np.int64), 1.0),           # read as float64 by a float64 signature
    (np.zeros((3, 1)), 1.0),                      # read as 1-D
    (np.zeros(6)[::2], 1.0),                      # strided, read as contiguous
    (np.zeros((2, 3)).T, 1.0),                    # Fortran order
    (np.zeros(3), 1),                             # an int where a float was compiled
    (np.zeros(3), True),
    ((np.zeros(3), 1.0),),                        # a tuple of them
])
def test_arguments_of_other_types_get_a_module_of_their_own(tmp_path, other):
    """pycc's wrapper reads each argument as its signature's type without checking it, so
    every difference numba's typing sees must name another module."""
    readonly = np.zeros(3)
    readonly.flags.writeable = False
    assert aot.argument_types(other) != TYPES
    assert aot.module_path(tmp_path, CORE, aot.argument_types(other)) != aot.module_path(tmp_path, CORE, TYPES)
    assert aot.argument_types((readonly, 1.0)) != TYPES
    assert aot.argument_types((np.ones(3), 2.0)) == TYPES      # the values do not matter
    assert aot.argument_types((np.ones(3), np.float64(2.0))) == TYPES   # nor a float's kind


def test_a_module_that_cannot_be_loaded_is_removed_with_one_line(tmp_path, monkeypatch):
    stream = io.StringIO()
    monkeypatch.setattr(sys, "stderr", stream)
    assert aot.load(tmp_path, CORE, TYPES) is None and stream.getvalue() == ""      # none there: nothing said
    path = aot.module_path(tmp_path, CORE, TYPES)
    path.write_bytes(b"\x7fELF not really a shared object")
    assert aot.load(tmp_path, CORE, TYPES) is None
    assert not path.exists()
    lines = stream.getvalue().splitlines()
    assert len(lines) == 1 and str(path) in lines[0] and "built again" in lines[0]


def test_what_is_not_a_regular_file_is_never_loaded_removed_or_replaced(tmp_path, monkeypatch):
    monkeypatch.setattr(sys, "stderr", io.StringIO())
    path = aot.module_path(tmp_path, CORE, TYPES)
    path.mkdir()
    assert aot.load(tmp_path, CORE, TYPES) is None and path.is_dir()
    with pytest.raises(FileExistsError, match="not a regular file"):
        aot._compile_into(CORE, (), path)
    assert path.is_dir()


def test_a_failed_build_says_why_once_and_hands_the_core_to_numba(tmp_path, monkeypatch):
    stream = io.StringIO()
    monkeypatch.setattr(sys, "stderr", stream)

    def no_compiler(func, args, target):
        raise RuntimeError("Attempted to compile AOT function without the compiler used by `numpy.distutils` "
                           "present. If using conda try:\n\n#> conda install gcc_linux-64 gxx_linux-64")
    monkeypatch.setattr(aot, "_compile_into", no_compiler)
    assert aot.build(CORE, (1.0,), tmp_path, TYPES) is None
    said = stream.getvalue().splitlines()
    assert len(said) == 1 and "without the compiler" in said[0] and "fem-impact compile" in said[0]
    assert "conda" not in said[0]
    assert aot.failed(tmp_path, CORE) and "RuntimeError" in (tmp_path / "fem_impact_run_linear.failed").read_text()
    aot.forget_failure(tmp_path)
    assert not aot.failed(tmp_path, CORE)


def test_the_first_compiled_run_falls_back_to_numbas_dispatcher(tmp_path, monkeypatch):
    """A cold cache whose build fails: the run announces the compile once and is computed
    by numba's dispatcher of the same source (here a stand-in)."""
    stream = io.StringIO()
    monkeypatch.setattr(sys, "stderr", stream)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.delenv("FEM_IMPACT_AOT", raising=False)
    monkeypatch.setattr(jit, "_COMPILED", {})
    monkeypatch.setattr(notices, "_ANNOUNCED", set())
    monkeypatch.setattr(aot, "build", lambda func, args, folder, types: None)
    monkeypatch.setattr(jit, "_dispatched", lambda kind: (lambda *args: ("numba's dispatcher", args)))
    entry = jit.compiled_entry("linear")
    assert jit.call(entry, 1, 2) == ("numba's dispatcher", (1, 2))
    assert jit.call(entry, 3) == ("numba's dispatcher", (3,))
    assert stream.getvalue().count("compiling the modal kernel's linear core") == 1


def test_ctrl_c_during_a_build_is_an_interrupt_not_a_failure(tmp_path, monkeypatch):
    """Ctrl-C reaches the C compiler too, which dies: the build's error is then the
    interrupt's doing, so no failure is noted (the next run builds) and KeyboardInterrupt
    is raised once the build has returned."""
    monkeypatch.setattr(sys, "stderr", io.StringIO())
    if signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
        monkeypatch.setattr(signal, "getsignal", lambda signum: signal.default_int_handler)

    def interrupted(func, args, target):
        os.kill(os.getpid(), signal.SIGINT)
        raise RuntimeError("gcc: interrupted")
    monkeypatch.setattr(aot, "_compile_into", interrupted)
    with pytest.raises(KeyboardInterrupt):
        aot.build(CORE, (1.0,), tmp_path, TYPES)
    assert not aot.failed(tmp_path, CORE)


def test_a_cache_folder_that_cannot_be_made_hands_the_core_to_numba(tmp_path, monkeypatch):
    stream = io.StringIO()
    monkeypatch.setattr(sys, "stderr", stream)
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert aot.build(CORE, (1.0,), blocker / "cache", TYPES) is None
    assert "could not be built" in stream.getvalue() and blocker.read_text() == "not a folder"


def test_each_set_of_argument_types_runs_its_own_module(tmp_path, monkeypatch):
    """The entry looks its module up by the call's argument types, once a set: a call
    with another dtype never reaches a module compiled for the first."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.delenv("FEM_IMPACT_AOT", raising=False)
    monkeypatch.setattr(jit, "_COMPILED", {})
    loads = []

    def load(folder, func, types):
        loads.append(types)
        return lambda *args: ("module", len(loads))
    monkeypatch.setattr(aot, "load", load)
    entry = jit.compiled_entry("linear")
    assert jit.call(entry, np.zeros(3), 1.0) == ("module", 1)
    assert jit.call(entry, np.ones(3), 2.0) == ("module", 1)             # the same types: loaded once
    assert jit.call(entry, np.zeros(3, dtype=np.int64), 1.0) == ("module", 2)
    assert loads == [TYPES, aot.argument_types((np.zeros(3, dtype=np.int64), 1.0))]


def test_the_nonlinear_loop_built_ahead_builds_its_state_loops_after_it(tmp_path, monkeypatch):
    """Right after the nonlinear loop's build, the results' loops over the states are built
    too (`jit._compile_state_loops`), as numba's dispatcher of the loop does; a load alone
    builds nothing."""
    from fem_impact.solvers.kernel import driver
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.delenv("FEM_IMPACT_AOT", raising=False)
    monkeypatch.setattr(sys, "stderr", io.StringIO())
    monkeypatch.setattr(jit, "_COMPILED", {})
    monkeypatch.setattr(notices, "_ANNOUNCED", set())
    after = []
    monkeypatch.setattr(jit, "_compile_state_loops", lambda args: after.append(args))
    monkeypatch.setattr(aot, "load", lambda folder, func, types: None)
    monkeypatch.setattr(aot, "build", lambda func, args, folder, types: (lambda *a: (func.__name__, a)))
    entry = jit.compiled_entry("nonlinear")
    assert entry.func is driver.run_kernel
    assert jit.call(entry, 1.0) == ("run_kernel", (1.0,)) and after == [(1.0,)]
    assert jit.call(entry, 2.0) == ("run_kernel", (2.0,)) and after == [(1.0,)]    # built once
    assert "nonlinear core" in sys.stderr.getvalue()


def test_the_state_loops_built_with_the_nonlinear_loop_are_not_announced_again(tmp_path, monkeypatch):
    """The nonlinear loop's line covers its state loops (built right after it); alone, a
    state loop's build has its own line."""
    from fem_impact.model import motion
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.delenv("FEM_IMPACT_AOT", raising=False)
    monkeypatch.delenv("FEM_IMPACT_JIT", raising=False)
    monkeypatch.setattr(jit, "_COMPILED", {})
    monkeypatch.setattr(aot, "load", lambda folder, func, types: None)
    monkeypatch.setattr(aot, "build", lambda func, args, folder, types: (lambda *a: func.__name__))
    for with_loop, lines in ((True, 1), (False, 2)):
        monkeypatch.setattr(sys, "stderr", io.StringIO())
        monkeypatch.setattr(notices, "_ANNOUNCED", set())
        monkeypatch.setattr(jit, "_COMPILED", {})
        if with_loop:
            notices.announce("nonlinear")
        assert jit.compiled_function(motion.energy_rows)(1.0) == "energy_rows"
        assert jit.compiled_function(motion.momentum_rows)(1.0) == "momentum_rows"
        assert sys.stderr.getvalue().count("fem-impact: compiling") == lines


def test_a_tuple_is_read_once_and_few_are_held(monkeypatch):
    monkeypatch.setattr(aot, "_TUPLES", {})
    first = (np.zeros(3), 1.0)
    assert aot.argument_types((first,)) == aot.argument_types(((np.ones(3), 2.0),))
    first[0].flags.writeable = False        # never done to the kernel's tuples: read once
    assert aot.argument_types((first,)) == aot.argument_types(((np.ones(3), 2.0),))
    for _ in range(3 * aot.TUPLES_KEPT):
        aot.argument_types(((np.zeros(2), 1),))
    assert len(aot._TUPLES) <= aot.TUPLES_KEPT


def test_a_piece_built_ahead_says_so_once_and_prunes_other_versions(tmp_path, monkeypatch):
    """A piece called from Python (here `arrowhead.clamped_modes`) built for new argument
    types: one line on stderr before the build, not again for its next types, and the
    first compile of the process prunes other versions' stale folders (`cache_versions`)."""
    from fem_impact.solvers.kernel import arrowhead
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.delenv("FEM_IMPACT_AOT", raising=False)
    monkeypatch.delenv("FEM_IMPACT_JIT", raising=False)
    monkeypatch.setattr(sys, "stderr", io.StringIO())
    monkeypatch.setattr(jit, "_COMPILED", {})
    monkeypatch.setattr(notices, "_ANNOUNCED", set())
    stale = tmp_path / "fem-impact" / "numba" / ("e" * 16)
    stale.mkdir(parents=True)
    os.utime(stale, (0.0, 0.0))
    for k in range(3):                                # the three kept: written just now
        (stale.parent / f"{k:016x}").mkdir()
    monkeypatch.setattr(aot, "load", lambda folder, func, types: None)
    monkeypatch.setattr(aot, "build", lambda func, args, folder, types: (lambda *a: (func.__name__, a)))
    piece = jit.compiled_function(arrowhead.clamped_modes)
    assert piece(1.0) == ("clamped_modes", (1.0,))
    assert piece(np.zeros(2))[0] == "clamped_modes"          # other types: built, not announced again
    text = sys.stderr.getvalue()
    assert text.count("compiling the modal kernel's piece arrowhead.clamped_modes") == 1
    assert text.count("removed 1 cache folder of other kernel versions") == 1 and not stale.exists()


def test_a_module_is_loaded_only_with_the_bytes_its_build_wrote(tmp_path, monkeypatch):
    """A module's digest is written beside it by its build (`aot.intact`); a module whose
    bytes differ, or without its digest, is removed with its digest, one line on stderr,
    and never imported."""
    stream = io.StringIO()
    monkeypatch.setattr(sys, "stderr", stream)
    path = aot.module_path(tmp_path, CORE, TYPES)
    path.write_bytes(b"\x7fELF" + bytes(range(256)) * 4)
    assert not aot.intact(path)                                   # no digest
    aot.digest_path(path).write_text(aot._digest(path) + "\n", encoding="ascii")
    assert aot.intact(path)
    imported = []
    monkeypatch.setattr(importlib.util, "module_from_spec", lambda spec: imported.append(spec) or 1 / 0)
    with open(path, "r+b") as module:                             # a page's worth overwritten
        module.seek(100)
        module.write(b"\0" * 40)
    assert aot.load(tmp_path, CORE, TYPES) is None and not imported
    assert not path.exists() and not aot.digest_path(path).exists()
    assert "bytes are not those its build wrote" in stream.getvalue() and "built again" in stream.getvalue()


def test_a_truncated_module_built_here_does_not_kill_the_process(tmp_path):
    """The linear core's module as the session's warm-up built it (tests/conftest.py),
    copied with its digest and truncated: loading it in a child process says so and
    returns None, where importing it died of SIGBUS (exit -7) with nothing on stderr."""
    built = sorted(jit.cache_dir().glob(aot.module_name(CORE) + "-*" + importlib.machinery.EXTENSION_SUFFIXES[0]))
    if not built or not aot.intact(built[0]):
        pytest.skip("no module of the linear core built ahead in this session's cache")
    copy = tmp_path / built[0].name
    copy.write_bytes(built[0].read_bytes()[:len(built[0].read_bytes()) // 2])
    aot.digest_path(copy).write_bytes(aot.digest_path(built[0]).read_bytes())
    code = ("import sys; from pathlib import Path; from fem_impact.solvers.kernel import aot; "
            "from fem_impact.solvers.kernel.linear import run_linear; "
            f"aot.module_path = lambda folder, func, types: Path({str(copy)!r}); "
            "print(aot.load(Path('.'), run_linear, ()))")
    import subprocess
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=50)
    assert done.returncode == 0, (done.returncode, done.stderr)
    assert done.stdout.strip() == "None" and "removed and built again" in done.stderr
    assert not copy.exists()


def test_minus_q_silences_the_compile_lines(tmp_path, monkeypatch, capsys):
    """The CLI's -q: no compile line (the CLI runs its command inside
    `notices.quiet_announcements`); without -q the same command says it once."""
    from fem_impact import cli
    from fem_impact.cli import commands
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))

    def compiling(args):
        notices.announce("linear")
        return 0
    monkeypatch.setattr(commands, "scenes_command", compiling)
    for flags, lines in ((["-q"], 0), ([], 1)):
        monkeypatch.setattr(notices, "_ANNOUNCED", set())
        assert cli.main(["scenes"] + flags) == 0
        assert capsys.readouterr().err.count("compiling the modal kernel's linear core") == lines
