"""The experiment of benchmarks/clamped_relinearised.py (docs/kernel.md §5): the clamped
pendulum with the split re-linearised every step, against DOP853."""

import sys
from pathlib import Path

import pytest

import fem_impact

pytestmark = pytest.mark.example
ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.timeout(120)
def test_relinearised_split_is_exact_and_its_steps_do_not_follow_the_frame_mode():
    """10 and 40 cantilever modes (ω_c 1.2e6 → 2.0e7 rad/s, 16×): e within 2e-8 of DOP853 at
    rtol 1e-10 (the kernel's bound at the default rtol, tests/validation/test_kernel.py;
    measured 8e-10 and 1.5e-9), and the steps to the contact's end grow by less than 30 %
    (measured 92 → 109), where the kernel's cap h ≤ 6.7/ω_c would take 16× more."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from clamped_frame import frame_figures
    from clamped_relinearised import SCENE, run
    steps, frames = [], []
    for modes in (10, 40):
        e, count, _, _ = run(modes, 1e-6)
        ref = fem_impact.simulate(fem_impact.load_scene(SCENE, [
            f"bodies.beam.modes.count={modes}", 'solver.method="DOP853"', "solver.rtol=1e-10"]))
        assert e == pytest.approx(ref.e, abs=2e-8)
        steps.append(count)
        frames.append(frame_figures(modes)[0])
    assert frames[1] > 10 * frames[0]
    assert steps[1] < 1.3 * steps[0]
