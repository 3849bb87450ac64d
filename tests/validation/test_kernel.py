"""The modal kernel (the default method) against SciPy's DOP853, its reference.

Tolerances, from measurements on this machine (docs/kernel.md §3):
* DOP853 at rtol 1e-12 is itself within 3e-11 of rtol 1e-13 in e on every built-in scene;
* the kernel at its default rtol 1e-6 is within 8.0e-9 of it (free-beam the largest), at
  rtol 1e-8 within 2.7e-11: bounds 2e-8 and 2e-10, which a wrong force representation,
  a mislocated contact end or a dropped inertia term exceed by orders of magnitude.
"""

import math

import numpy as np
import pytest

import fem_impact

pytestmark = pytest.mark.validation
SCENES = ("axial-free", "axial-rigid", "transverse-free", "transverse-rigid", "free-beam")
DOP853 = 'solver.method="DOP853"'


def _run(scene, overrides=()):
    return fem_impact.simulate(fem_impact.load_scene(scene, list(overrides)))


@pytest.fixture(scope="module")
def references():
    return {s: _run(s, (DOP853, "solver.rtol=1e-12")) for s in SCENES}


@pytest.mark.parametrize("scene", SCENES)
def test_default_agrees_with_dop853(run_scene, references, scene):
    ref, default = references[scene], run_scene(scene)
    assert default.solver["method"] == "modal-collocation"
    assert default.e == pytest.approx(ref.e, abs=2e-8)
    assert default.contacts["impact"]["intervals_count"] == ref.contacts["impact"]["intervals_count"]
    # the peak force: the kernel's force cubic, DOP853's refined dense output (~1e-7 apart)
    assert default.to_dict()["peak_force_N"] == pytest.approx(ref.to_dict()["peak_force_N"], rel=1e-6)


@pytest.mark.parametrize("scene", SCENES)
def test_tight_kernel_agrees_with_dop853(references, scene):
    ref, tight = references[scene], _run(scene, ("solver.rtol=1e-8",))
    assert tight.e == pytest.approx(ref.e, abs=2e-10)
    # contact start and end located to round-off by both: the durations agree to ~1e-10
    assert tight.to_dict()["contact_duration_s"] == pytest.approx(
        ref.to_dict()["contact_duration_s"], rel=1e-8)


def _random_scene(rng, kind):
    """A valid scene of one of the three built-in kinds with random physical parameters."""
    if kind == "axial":
        family = rng.choice(["bar-free-free", "bar-clamped-free"])
        mass, speed = rng.uniform(0.05, 1.0), rng.uniform(0.5, 5.0)
        return "axial-free", [
            f"bodies.striker.mass={mass}", f"bodies.striker.velocity=[{speed}, 0.0]",
            f'bodies.rod.modes={{family="{family}", count={int(rng.integers(5, 20))}, '
            f'damping_ratio={rng.choice([0.0, rng.uniform(0.005, 0.05)])}}}',
            f"contacts.impact.stiffness={10 ** rng.uniform(9, 10.5)}",
            f"gravity=[{rng.uniform(-10, 10)}, {rng.uniform(-10, 10)}]"]
    if kind == "pendulum":
        family = rng.choice(["beam-pinned-free", "beam-cantilever"])
        return "transverse-free", [
            f'bodies.beam.modes={{family="{family}", count={int(rng.integers(4, 10))}, '
            f'damping_ratio={rng.choice([0.0, rng.uniform(0.005, 0.05)])}}}',
            f"bodies.beam.angular_velocity={rng.uniform(2.0, 20.0)}",
            f"contacts.impact.position={rng.uniform(0.05, 0.24)}",
            f"contacts.impact.stiffness={10 ** rng.uniform(9.5, 10.8)}"]
    return "free-beam", [
        f"bodies.beam.modes.count={int(rng.integers(4, 10))}",
        f"bodies.striker.mass={rng.uniform(0.01, 0.2)}",
        f"bodies.striker.velocity=[0.0, {-rng.uniform(0.3, 3.0)}]",
        f"bodies.striker.position=[{(x := rng.uniform(0.02, 0.23))}, 0.0]",
        f"contacts.impact.position={x}"]


CASES = [(seed, kind) for seed, kind in enumerate(["axial", "axial", "axial", "pendulum",
                                                      "pendulum", "pendulum", "free", "free"])]


@pytest.mark.parametrize("seed, kind", CASES)
def test_random_scenes_agree_with_dop853(seed, kind):
    """Random masses, speeds, K_h, mode families and counts, damping, gravity, contact
    positions: the kernel at rtol 1e-8 against DOP853 at 1e-11, both far below the bound
    1e-8 (their errors are ~1e-10); impacts counted alike; the energy balance closes; an
    elastic contact never returns more than it took (e ≤ 1)."""
    scene, overrides = _random_scene(np.random.default_rng(1000 + seed), kind)
    kernel = _run(scene, overrides + ["solver.rtol=1e-8"])
    dop = _run(scene, overrides + [DOP853, "solver.rtol=1e-11"])
    assert kernel.e == pytest.approx(dop.e, abs=1e-8)
    assert kernel.contacts["impact"]["intervals_count"] == dop.contacts["impact"]["intervals_count"]
    assert kernel.energy_error < 1e-6
    assert 0.0 <= kernel.e <= 1.0 + 1e-9
    for name, value in kernel.conservation.items():
        assert value < 1e-8, name


def _rotated(angle):
    """The free-beam scene turned as a whole by `angle` about the origin."""
    c, s = math.cos(angle), math.sin(angle)
    turn = lambda x, y: f"[{c * x - s * y}, {s * x + c * y}]"
    return [f"bodies.beam.angle={angle}", f"bodies.striker.position={turn(0.19, 0.0)}",
            f"bodies.striker.velocity={turn(0.0, -1.0)}", f"contacts.impact.normal={turn(0.0, -1.0)}"]


def test_e_does_not_depend_on_a_rigid_rotation_of_the_scene(run_scene):
    """Turning the whole free-beam scene changes the coordinates, not the physics: e within
    the integrator's share (rtol 1e-8 both: ~1e-11), bound 1e-9."""
    straight = run_scene("free-beam", ("solver.rtol=1e-8",)).e
    for angle in (0.3, 2.0):
        assert _run("free-beam", _rotated(angle) + ["solver.rtol=1e-8"]).e == pytest.approx(straight, abs=1e-9)


def test_runs_are_reproducible():
    first, second = _run("transverse-rigid"), _run("transverse-rigid")
    assert first.e == second.e and first.to_dict()["solver"] == second.to_dict()["solver"]


def test_a_gap_is_crossed_in_closed_form():
    """A 1 mm gap closed at the paper's 2 m/s, and at 1 mm/s (1 s of flight, 2000 contact
    times): free flight of a linear scene takes no steps, so the step count is that of the
    touching run, and e is the touching run's (the rod was at rest: same impact)."""
    touching = _run("axial-free")
    for speed in (2.0, 1e-3):
        gap = _run("axial-free", ["bodies.striker.position=[-0.001, 0.0]",
                                  f"bodies.striker.velocity=[{speed}, 0.0]", "solver.time_limit=5.0"])
        if speed == 2.0:
            assert gap.e == pytest.approx(touching.e, abs=1e-12)
        assert gap.solver["steps"] <= touching.solver["steps"] + 2
        assert gap.contacts["impact"]["intervals"][0][0] == pytest.approx(0.001 / speed, rel=1e-12)


def test_gravity_acts_through_the_contact_steps():
    """Uniform gravity along the rod moves both bodies alike, so e cannot show it; the
    post-impact velocities can: over the contact (~0.2 ms) gravity adds g·t ≈ 2e-3 m/s to
    each body. Default kernel against DOP853 at rtol 1e-11, to 1e-8 m/s (their errors in V⁺
    are ~1e-10 m/s on this 2 m/s impact)."""
    overrides = ["gravity=[-9.81, 0.0]"]
    kernel = _run("axial-free", overrides)
    dop = _run("axial-free", overrides + [DOP853, "solver.rtol=1e-11"])
    for body in ("striker", "rod"):
        assert kernel.bodies[body]["velocity_after"] == pytest.approx(dop.bodies[body]["velocity_after"],
                                                                      abs=1e-8), body
    assert kernel.e == pytest.approx(dop.e, abs=1e-8)
