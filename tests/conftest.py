"""Shared fixtures: paper scenes are simulated once per test session; the compiled core is
compiled (or loaded) once, before the first test, in a subprocess with a hard timeout."""

import functools
import os
import subprocess
import sys
import time

import pytest

import fem_impact
from fem_impact.kernel import jit

COMPILE_TIMEOUT = 600        # s of wall time: 20x the compiled core's compile on a quiet machine


def pytest_sessionstart(session):
    """Compile the compiled core up front, so that no test carries its one-time cost (about
    20 s of CPU on a cold cache) and a stalled compile fails here, visibly, instead of
    hanging inside numba where pytest's timeout cannot reach it."""
    if not jit.numba_available() or os.environ.get("FEM_IMPACT_JIT") == "0" or jit.cache_is_warm("linear"):
        return
    start = time.perf_counter()
    print(f"\nfem-impact tests: compiling the kernel's compiled core once ({jit.cache_dir()}) ...",
          file=sys.stderr, flush=True)
    try:
        done = subprocess.run([sys.executable, "-m", "fem_impact.kernel.jit"], capture_output=True,
                              text=True, timeout=COMPILE_TIMEOUT)
    except subprocess.TimeoutExpired:
        pytest.exit(f"compiling the compiled core took more than {COMPILE_TIMEOUT} s", returncode=1)
    if done.returncode != 0:
        pytest.exit(f"compiling the compiled core failed:\n{done.stderr[-2000:]}", returncode=1)
    print(f"fem-impact tests: {done.stdout.strip()} ({time.perf_counter() - start:.0f} s wall)",
          file=sys.stderr, flush=True)


@functools.lru_cache(maxsize=None)
def _run(name, overrides=()):
    return fem_impact.simulate(fem_impact.load_scene(name, list(overrides)))


@pytest.fixture(scope="session")
def run_scene():
    """run_scene(name, overrides=()) -> SimulationResult, cached for the session."""
    return _run
