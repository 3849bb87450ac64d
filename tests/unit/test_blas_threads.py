"""A clamped frame of many coordinates runs with BLAS on one thread (fem_impact/solvers/blas.py)."""

import pytest
from threadpoolctl import threadpool_info, threadpool_limits

import fem_impact
from fem_impact.solvers import blas
from fem_impact.solvers.kernel import relinearised


def _blas_threads():
    """{library path: threads} of every BLAS library loaded."""
    return {lib["filepath"]: lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"}


def _threads_while_splitting(monkeypatch, scene):
    """BLAS threads seen by the run's first split, with two allowed outside the run."""
    return _threads_while(monkeypatch, lambda: fem_impact.simulate(scene))


def _threads_while(monkeypatch, call):
    """BLAS threads seen by the first `split_form` inside `call()`, with two allowed
    outside it, and the threads before and after."""
    seen = []
    split_form = relinearised.split_form

    def watched(*args):
        seen.append(_blas_threads())
        return split_form(*args)
    monkeypatch.setattr(relinearised, "split_form", watched)
    blas.controller()                  # SciPy's OpenBLAS loaded, as a run of this size loads it
    with threadpool_limits(limits=2, user_api="blas"):
        outside = _blas_threads()
        call()
        after = _blas_threads()
    if set(outside.values()) != {2}:
        pytest.skip("BLAS allows one thread only on this machine: nothing to pin")
    return outside, seen[0], after


@pytest.mark.timeout(60)
def test_a_clamped_frame_of_at_least_pin_size_coordinates_splits_on_one_blas_thread(monkeypatch):
    """The clamped frame at 70 modes (71 coordinates ≥ PIN_SIZE = 64): one thread for every
    BLAS library while it splits (two made the 80-mode run about 9× slower in wall time,
    docs/performance.md), the caller's two restored after the run."""
    scene = fem_impact.load_scene("transverse-rigid", ["bodies.beam.modes.count=70"])
    outside, inside, after = _threads_while_splitting(monkeypatch, scene)
    assert inside and set(inside.values()) == {1}
    assert after == outside


@pytest.mark.timeout(60)
def test_a_small_run_leaves_the_blas_threads_as_they_are(monkeypatch):
    """The clamped frame at 30 modes (31 coordinates): no call of its splits reaches
    OpenBLAS's threading threshold, so the threads are not touched."""
    outside, inside, _ = _threads_while_splitting(monkeypatch, fem_impact.load_scene("transverse-rigid"))
    assert inside == outside


@pytest.mark.timeout(60)
def test_a_step_form_is_rebuilt_on_one_blas_thread_as_the_run_built_it(monkeypatch):
    """A state inside a step of the 70-mode frame (histories, VTK frames) comes from that
    step's form rebuilt from its split (`relinearised.StepForms`): on one BLAS thread too,
    as the run built it, so that the rebuilt form is the run's."""
    result = fem_impact.simulate(fem_impact.load_scene("transverse-rigid", ["bodies.beam.modes.count=70"]))
    outside, inside, _ = _threads_while(monkeypatch, lambda: result.trajectory.sample([1e-6]))
    assert inside and set(inside.values()) == {1}


@pytest.mark.timeout(30)
def test_overlapping_pins_restore_the_threads_when_the_last_one_ends():
    """Two runs that overlap (two threads of the caller's) share the process's BLAS
    threads: the pin is held from the first one in to the last one out, whichever ends
    first, then the caller's threads are back. The overlap is played in this thread
    (OpenBLAS here ignores a worker thread's limit once the main thread has set one)."""
    blas.controller()
    with threadpool_limits(limits=2, user_api="blas"):
        outside = _blas_threads()
        if set(outside.values()) != {2}:
            pytest.skip("BLAS allows one thread only on this machine: nothing to pin")
        first, second = blas.one_thread(), blas.one_thread()
        first.__enter__()
        second.__enter__()
        first.__exit__(None, None, None)            # the first run in ends first
        # one pin per context would give the threads back here, in the middle of the
        # second run's splits, and leave the process on one thread after it
        assert set(_blas_threads().values()) == {1}
        second.__exit__(None, None, None)
        assert _blas_threads() == outside
        with blas.one_thread(), blas.one_thread():   # nested alike
            assert set(_blas_threads().values()) == {1}
        assert _blas_threads() == outside
