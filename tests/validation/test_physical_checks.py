"""Physical checks that energy and momentum conservation cannot make: mirror symmetry,
the damping a scene asks for, centrifugal stretch, and the least-energy property of the
rigid-body-equivalent motion. Each names the mutation of the model it was written to
catch (tools/mutation_test.py)."""

import math

import numpy as np
import pytest
from scipy.optimize import curve_fit

from fem_impact.results.history import history
from fem_impact.modal import analytic_modes

pytestmark = pytest.mark.validation

FAR_END = ("bodies.striker.position=[1.5, 0.0]", "bodies.striker.velocity=[-2.0, 0.0]",
           "contacts.impact.position=1.5", "contacts.impact.normal=[-1.0, 0.0]")


def test_far_end_impact_mirrors_the_near_end(run_scene):
    """The rod struck at x = L from the other side is the same impact mirrored.

    Free attachment: free–free modes are symmetric or antisymmetric, so the 30-mode model
    itself is mirror-symmetric: equal e up to the integrator (rtol 1e-9; measured 3.5e-9).
    Clamped attachment: the free end of clamped–free modes is struck, so the frame's
    coupling to the modes (m_Rf = ρA∫φ) carries the impact; it converges to the same e∞
    as the free attachment like n⁻² (differences 8.8e-5, 2.2e-5, 5.3e-6 at 30, 60, 120
    modes): bound 5e-4 at 30 modes (a sign slip in m_Rf gives 0.798)."""
    near = run_scene("axial-free").e
    assert run_scene("axial-free", FAR_END).e == pytest.approx(near, abs=1e-7)
    assert run_scene("axial-rigid", FAR_END).e == pytest.approx(near, abs=5e-4)


DECAY = ("bodies.rod.modes.count=1", "bodies.rod.modes.damping_ratio=0.05",
         # the rod flies 0.8 mm into a wall: a free decay of ~5 periods in between
         'contacts.wall={bodies=["rod", "ground"], normal=[1.0, 0.0], position=1.5, '
         'ground_point=[1.5008, 0.0], stiffness=6.4875e9}')


def test_modal_damping_ratio_is_realised_in_a_free_decay(run_scene):
    """Between leaving the striker and reaching the wall the rod's one mode vibrates
    freely; its coordinate must follow e^(−ζωt)(a cos ω_d t + b sin ω_d t), ω_d = ω√(1−ζ²),
    with the scene's ζ = 0.05 and ω = πc/L. Fitted ζ within 1e-6 relative (the modal
    kernel's free flight is the exact damped motion: measured at round-off; 2ζω → ζω
    halves it)."""
    result = run_scene("axial-free", DECAY)
    rod = result.system.scene.bodies["rod"]
    omega = math.pi * math.sqrt(rod.youngs_modulus / rod.density) / rod.length
    start = result.contacts["impact"]["intervals"][-1][1]
    end = result.contacts["wall"]["intervals"][0][0]
    t = np.linspace(start, end, 600)
    q = history(result, t).modal["rod"][:, 0]
    assert (end - start) * omega / (2 * math.pi) > 4          # periods observed

    def decay(t, a, b, zeta):
        s, w_d = t - start, omega * math.sqrt(1 - zeta**2)
        return np.exp(-zeta * omega * s) * (a * np.cos(w_d * s) + b * np.sin(w_d * s))

    (_, _, zeta), _ = curve_fit(decay, t, q, p0=[q[0], 0.0, 0.03])
    assert zeta == pytest.approx(0.05, rel=1e-6)


SPIN, ARM, STOP = 500.0, 0.01, 1.5       # rad/s; contact 1 cm from the pin; stop at 1.5 rad
SPINNING = (f"bodies.beam.angular_velocity={SPIN}", "bodies.beam.modes.count=6",
            "bodies.beam.modes.damping_ratio=0.2",
            'bodies.beam.axial_modes={family="bar-clamped-free", count=8, damping_ratio=0.2}',
            f"contacts.impact.position={ARM}",
            f"contacts.impact.normal=[{-math.sin(STOP)}, {math.cos(STOP)}]",
            f"contacts.impact.ground_point=[{ARM * math.cos(STOP)}, {ARM * math.sin(STOP)}]")


@pytest.fixture(scope="module")
def spinning(run_scene):
    """The pendulum beam with axial modes spun at 500 rad/s (tip 125 m/s) about its pin
    for 3 ms (1.5 rad) before it meets a stop: damped (ζ = 0.2, e^(−ζω₁t) ≈ 5e-9 by then),
    it settles to its centrifugal stretch. History up to the first contact."""
    result = run_scene("transverse-free", SPINNING)
    t = np.linspace(0.0, result.contacts["impact"]["intervals"][0][0], 400)
    return result, history(result, t)


def test_spinning_beam_stretches_like_the_closed_form(spinning):
    """Steady spin Ω: E u'' + ρΩ²(x + u) = 0, u(0) = 0, u'(L) = 0 give the tip stretch
    u(L) = tan(kL)/k − L, k = Ω/c (the centrifugal load on the stretched beam included).
    The 8 clamped–free modes' static truncation is ∝ n⁻³ (measured −3.1e-4, −4.0e-5,
    −5e-6 relative at 4, 8, 16 modes): bound 1e-4 over the last 10 % before contact.
    Without the softening u-term, the error would be (2/5)(kL)² ≈ 2.4e-4."""
    result, h = spinning
    beam = result.system.scene.bodies["beam"]
    bending = beam.modes.count
    tip = analytic_modes("bar-clamped-free", beam.axial_modes.count, beam.length).shape([beam.length])[:, 0]
    stretch = h.modal["beam"][:, bending:] @ tip
    k = h.reference_velocity["beam"][:, 2] / math.sqrt(beam.youngs_modulus / beam.density)
    closed = np.tan(k * beam.length) / k - beam.length
    last = slice(int(0.9 * len(h.t)), None)
    assert np.abs(stretch[last] / closed[last] - 1).max() < 1e-4
    assert closed[-1] > 1e-4 * beam.length                    # a stretch worth measuring


def test_rigid_equivalent_motion_has_the_least_kinetic_energy(spinning):
    """Among motions with the body's momenta, the rigid rotation with ω = H/I(q) has the
    least kinetic energy, H²/(2I(q)) (Cauchy–Schwarz on H = ∫ρA r×v): the vibration
    kinetic energy T − T_RB is never negative. With the stretched beam's I(q) − I_O ≈ 5e-4
    I_O, taking I_O instead makes it −0.1 J of T ≈ 520 J; round-off of T − T_RB is
    ~ε·T ≈ 1e-13 J: bound −1e-9 T."""
    _, h = spinning
    total = h.energy["rigid_kinetic"] + h.energy["vibration_kinetic"]
    assert h.energy["vibration_kinetic"].min() >= -1e-9 * total.max()
    assert h.energy["vibration_kinetic"][-1] < 1e-6 * total[-1]     # settled: nearly rigid


def test_post_impact_velocities_are_read_at_the_last_separation(spinning):
    """The rigid model needs the velocities right after the impact. After separation the
    spinning beam's ω_RB = H/I(q) still drifts while the stretch settles at the new spin
    (here by 1.4e-8 by the end of the run, which the modal kernel certifies soon after the
    separation), so reading later would mix the vibration into e: velocity_after must be
    the rigid-equivalent velocity at the last separation (to round-off, 1e-12), and in this
    scene the end of the run differs by far more than that (bound 1e-10)."""
    result, _ = spinning
    separation = result.contacts["impact"]["intervals"][-1][1]
    at = history(result, [separation, result.trajectory.times[-1]]).rigid_velocity["beam"]
    after = np.array(result.bodies["beam"]["velocity_after"])
    np.testing.assert_allclose(after, at[0], rtol=1e-12, atol=1e-12 * np.abs(after).max())
    assert abs(at[1][2] / at[0][2] - 1) > 1e-10


def test_impulse_on_the_striker_is_normal_to_the_turning_face(run_scene):
    """Frictionless contact on the free beam's flat face (surface = "flat"): the force on
    the striker is −F n(t), n(t) the face normal turned with the beam by θ(t) − θ(0).
    The beam turns by ~2.4e-4 rad during contact, so the striker's tangential velocity
    change is ∫F sin(θ − θ₀) dt / m, 2.8e-5 m/s of its 1.1 m/s. The trapezoid sum of that
    integrand (the small quantity itself) on 2000 samples per interval is accurate to
    ~1e-7 of it (measured 5e-9): bound 1e-4. A normal turning the wrong way flips it."""
    result = run_scene("free-beam")
    contact = result.system.scene.contacts["impact"]
    striker = result.system.scene.bodies["striker"]
    n0 = np.array(contact.normal)
    tangential = 0.0
    for start, end in result.contacts["impact"]["intervals"]:
        t = np.linspace(start, end, 2001)
        h = history(result, t)
        turn = h.reference["beam"][:, 2] - result.system.scene.bodies["beam"].angle
        n_x = np.cos(turn) * n0[0] - np.sin(turn) * n0[1]
        integrand = h.force["impact"] * n_x
        tangential += float(np.sum(np.diff(t) * 0.5 * (integrand[1:] + integrand[:-1])))
    change = result.bodies["striker"]["velocity_after"][0] - result.bodies["striker"]["velocity_before"][0]
    assert change == pytest.approx(-tangential / striker.mass, rel=1e-4)
    assert abs(change) > 1e-5                     # the face did turn measurably
