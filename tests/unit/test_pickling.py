"""A result, and every mode set a body can hold, pickles: a user's own process pool
(`concurrent.futures`, joblib, dask) sends scenes out and results back by pickle."""

import concurrent.futures
import multiprocessing
import pickle

import numpy as np
import pytest

import fem_impact
from fem_impact.modal.analytic import analytic_modes
from fem_impact.modal.fe import fe_modes
from fem_impact.modal.timoshenko import timoshenko_modes

pytestmark = pytest.mark.timeout(60)

X = np.linspace(0.0, 1.5, 7)


def _round_trip(obj):
    return pickle.loads(pickle.dumps(obj))


@pytest.mark.parametrize("modes", [
    lambda: analytic_modes("beam-cantilever", 4, 1.5),
    lambda: analytic_modes("bar-free-free", 3, 1.5).truncated(2),
    lambda: timoshenko_modes("timoshenko-free-free", 3, 1.5, 0.02, 3.0),
    lambda: fe_modes("beam-pinned-free", 3, 1.5, elements=12),
], ids=["analytic", "truncated", "timoshenko", "fe"])
def test_a_mode_set_pickles_and_evaluates_as_before(modes):
    """Each evaluator is a class, not a closure: the shapes (and a Timoshenko set's section
    rotations) of the copy are the original's, bit for bit."""
    original = modes()
    copy = _round_trip(original)
    for d in (0, 1, 2):
        assert np.array_equal(copy.shape(X, d), original.shape(X, d))
    if original.rotation is not None:
        assert np.array_equal(copy.section_rotation(X, 1), original.section_rotation(X, 1))


@pytest.mark.parametrize("overrides", [[], ["solver.method=DOP853", "bodies.rod.modes.count=4"]],
                         ids=["kernel", "scipy"])
def test_a_result_pickles_with_everything_it_can_read(overrides):
    """The copy's figures, those evaluated at its first reading included, and its history
    are the original's (the kernel's trajectory, and a SciPy run's step interpolants)."""
    result = fem_impact.simulate(fem_impact.load_scene("axial-free", overrides))
    copy = _round_trip(result)
    assert copy.e == result.e
    assert repr(copy.to_dict()) == repr(result.to_dict())
    times = np.linspace(0.0, 2.0 * result.main_contact["duration_s"], 50)
    a, b = fem_impact.history(result, times), fem_impact.history(copy, times)
    for name in ("rod", "striker"):
        assert np.array_equal(a.reference[name], b.reference[name])
        assert np.array_equal(a.rigid_velocity[name], b.rigid_velocity[name])
    assert np.array_equal(a.force["impact"], b.force["impact"])


def test_a_process_pool_returns_results():
    """What a user's own pool does: scenes out, results back (fork: no re-import)."""
    scenes = [fem_impact.load_scene("axial-free", [f"bodies.striker.velocity.0={v}"]) for v in (1.0, 2.0)]
    context = multiprocessing.get_context("fork")
    with concurrent.futures.ProcessPoolExecutor(max_workers=1, mp_context=context) as pool:
        results = list(pool.map(fem_impact.simulate, scenes))
    assert [r.e for r in results] == [fem_impact.simulate(s).e for s in scenes]
