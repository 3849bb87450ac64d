"""Contact laws against closed forms, with a rigid mass on a rigid flat (compare.references.sdof).

The reference integrates each branch with DOP853 at rtol 1e-13, ending on the law's
branch roots; its e then carries an integration error of a few 1e-11 (measured over the
cases below: 4e-11 worst, Thornton at v/v_y = 50; 1e-12..1e-11 for the others; at rtol
1e-12 the same cases reach 1.2e-9). Tolerances of 1e-9 relative (1e-10 absolute for e
near 1) leave a factor ≥ 10 over that, and any slip in a law moves e far more (a 1 %
change of the plastic slope moves e by ~1e-3).
"""

import math

import numpy as np
import pytest
from scipy.special import beta

from fem_impact.contact import laws
from fem_impact.compare.references import sdof
from fem_impact.contact.hertz import effective_modulus, hertz_stiffness
from fem_impact.contact import thornton, viscous

pytestmark = pytest.mark.validation

E_STAR = float(effective_modulus(2.1e11, 0.3, math.inf, 0.3))     # steel on a rigid flat
TH = laws.thornton_parameters(0.01, E_STAR, 1.6e9)                 # R = 1 cm, p_y = 1.6 GPa
MASS = 0.1
RATIOS = (1.0, 1.05, 1.3, 1.5, 2.0, 3.0, 5.0, 10.0, 20.0, 50.0, 100.0)


def viscous_params(stiffness, damping):
    p = np.zeros(laws.PARAMS_SIZE)
    p[:2] = stiffness, damping
    return p


def test_thornton_restitution_matches_closed_form_from_1_to_100_vy():
    """Tolerance 1e-9 relative: the closed form is exact for the law (unit test
    test_thornton_closed_form_is_the_energy_balance_of_the_law), so only the reference's
    integration error (≤ 4e-11 measured) separates them."""
    for ratio, e_sdof, e_closed in sdof.thornton_sweep(TH, MASS, RATIOS):
        assert e_sdof == pytest.approx(e_closed, rel=1e-9), ratio
    # Below v_y the impact stays elastic.
    below = sdof.rigid_impact(laws.THORNTON, TH, MASS, 0.9 * laws.yield_velocity(laws.THORNTON, TH, MASS))
    assert below.e == pytest.approx(1.0, abs=1e-10) and below.plastic_work == 0.0


def test_thornton_e_depends_on_v_over_vy_only():
    """Same v/v_y with another mass, radius and p_y: same e (to 1e-9, the integrator's)."""
    other = laws.thornton_parameters(0.002, 0.5 * E_STAR, 0.6e9)
    for ratio in (2.0, 30.0):
        a = sdof.rigid_impact(laws.THORNTON, TH, MASS, ratio * laws.yield_velocity(laws.THORNTON, TH, MASS))
        b = sdof.rigid_impact(laws.THORNTON, other, 3.0, ratio * laws.yield_velocity(laws.THORNTON, other, 3.0))
        assert a.e == pytest.approx(b.e, rel=1e-9)


@pytest.mark.parametrize("law", [laws.HUNT_CROSSLEY, laws.LANKARANI_NIKRAVESH])
def test_viscous_restitution_matches_the_exact_relation(law):
    """e of the integrated law against viscous.exact_restitution(D v⁻), to 1e-10 absolute
    (the integrator's share: < 5e-12 measured), for the damping each published relation
    builds from a target e; K, m and v vary and must not matter."""
    build = {laws.HUNT_CROSSLEY: viscous.hunt_crossley_damping,
             laws.LANKARANI_NIKRAVESH: viscous.lankarani_nikravesh_damping}[law]
    for target in (0.5, 0.8, 0.95, 0.99):
        for stiffness, mass, v in ((1.3e10, 0.1, 1.0), (6.5e9, 2.0, 0.05)):
            damping = build(target, v)
            r = sdof.rigid_impact(law, viscous_params(stiffness, damping), mass, v)
            assert r.e == pytest.approx(viscous.exact_restitution(damping * v), abs=1e-10)
            assert r.peak_force > 0 and r.segments == 1       # a rigid mass never clips


def test_published_viscous_relations_are_first_order_in_1_minus_e():
    """Both relations give e above their target, by an error that falls like (1 − e)²:
    they are the first term of the exact relation's expansion. The slope of
    log(error) against log(1 − e) over e = 0.9..0.999 must lie in 1.9..2.1."""
    targets = np.array([0.9, 0.95, 0.98, 0.99, 0.995, 0.999])
    for law in (laws.HUNT_CROSSLEY, laws.LANKARANI_NIKRAVESH):
        errors = np.array([sdof.viscous_relation_error(law, e) for e in targets])
        assert np.all(errors > 0)
        slope = np.polyfit(np.log(1 - targets), np.log(errors), 1)[0]
        assert 1.9 < slope < 2.1, (law, slope)
    # Hunt–Crossley's relation is the closer of the two at every e (0.5..0.99).
    for e in (0.5, 0.7, 0.9, 0.99):
        assert (sdof.viscous_relation_error(laws.HUNT_CROSSLEY, e)
                < sdof.viscous_relation_error(laws.LANKARANI_NIKRAVESH, e))


def test_hertz_with_a_rigid_target_restitutes_fully():
    """|e − 1| < 1e-10: Hertz stores and returns all the energy; what is left is the
    integrator's (1e-11 measured)."""
    k = float(hertz_stiffness(0.01, 2.1e11, 0.3, math.inf, 0.3))
    for mass, v in ((0.1, 0.01), (0.2, 2.0), (4.0, 10.0)):
        r = sdof.rigid_impact(laws.HERTZ, viscous_params(k, 0.0), mass, v)
        assert r.e == pytest.approx(1.0, abs=1e-10)
        assert r.plastic_work == 0.0 and r.viscous_dissipation == 0.0
        # Duration 2 (γ_max/v) ∫₀¹ (1 − x^2.5)^-½ dx = 2 (γ_max/v) (2/5) B(2/5, 1/2), γ_max
        # = (5 m v² / 4K)^(2/5): 3.2181 (m²/(K² v))^(1/5), to the event location's 1e-9.
        gamma_max = (1.25 * mass * v**2 / k) ** 0.4
        assert r.peak_indentation == pytest.approx(gamma_max, rel=1e-10)
        assert r.contact_duration == pytest.approx(0.8 * beta(0.4, 0.5) * gamma_max / v, rel=1e-10)


@pytest.mark.parametrize("law, params, v", [
    (laws.THORNTON, TH, 0.6),
    (laws.HUNT_CROSSLEY, viscous_params(1.3e10, 0.3), 1.0),
])
def test_energy_ledger_balances(law, params, v):
    """T⁻ = T⁺ + W_plastic + W_viscous (+ E_elastic, 0 at separation) to 1e-9 of T⁻
    (rtol 1e-13: 6e-11 measured); the plastic work integrated from the power split agrees
    with the memory's state function to 1e-9 of T⁻ (9e-11 measured)."""
    r = sdof.rigid_impact(law, params, MASS, v)
    assert abs(r.balance_error) < 1e-9
    assert abs(r.plastic_work_integrated - r.plastic_work) < 1e-9 * r.kinetic_before
    lost = r.kinetic_before * (1 - r.e**2)
    assert r.plastic_work + r.viscous_dissipation == pytest.approx(lost, rel=1e-9)
    assert (r.plastic_work > 0.1 * lost) == (law == laws.THORNTON)


def test_reimpacts_follow_the_unloading_curve():
    """Impact 1 at 10 v_y yields; impact 2 at half its rebound stays on the unloading curve
    (e = 1, no new plastic work, same permanent indentation); impact 3 at 20 v_y regains
    the maximum on that curve, then loads plastically: its e follows from the work balance
    W_virgin(α**) = T₃ + W_plastic(impact 1), to 1e-9."""
    v_y = laws.yield_velocity(laws.THORNTON, TH, MASS)
    first = sdof.rigid_impact(laws.THORNTON, TH, MASS, 10 * v_y)
    second, third = sdof.rigid_impacts(laws.THORNTON, TH, MASS, [0.5 * first.e * 10 * v_y, 20 * v_y],
                                       memory=first.memory)
    assert second.e == pytest.approx(1.0, abs=1e-10)
    assert second.plastic_work == 0.0
    assert second.permanent_indentation == first.permanent_indentation
    assert second.peak_indentation < first.memory[thornton.MAX_INDENTATION]
    energy = 0.5 * MASS * (20 * v_y) ** 2
    from scipy.optimize import brentq
    top = brentq(lambda a: thornton.virgin_work(TH, a) - energy - first.plastic_work,
                 first.memory[thornton.MAX_INDENTATION], 1e3 * TH[thornton.YIELD_INDENTATION],
                 xtol=1e-18, rtol=1e-15)
    f_max, _, a_p = thornton.unloading_curve(TH, top)
    assert third.e == pytest.approx(math.sqrt(0.4 * f_max * (top - a_p) / energy), rel=1e-9)
    assert third.permanent_indentation == pytest.approx(a_p, rel=1e-9)
    # The history shows: a virgin contact struck at 20 v_y stops short of α** and returns less.
    assert third.e > laws.rigid_restitution(laws.THORNTON, TH, MASS, 20 * v_y) + 1e-3


def test_proposed_paper_spheres_table_is_the_integrated_law():
    """The proposal table's closed-form e (rod row, 2 m/s) is the rigid impact's, to 1e-9."""
    name, k, v_y, es, v_cross = sdof.paper_sphere_table(velocities=(2.0,))[0]
    _, radius, e1, nu1, e2, nu2, mass, sigma_y = sdof.PAPER_SPHERES[0]
    params = laws.thornton_parameters(radius, float(effective_modulus(e1, nu1, e2, nu2)), 1.6 * sigma_y)
    assert k == pytest.approx(float(hertz_stiffness(radius, e1, nu1, e2, nu2)), rel=1e-14)
    assert sdof.rigid_impact(laws.THORNTON, params, mass, 2.0).e == pytest.approx(es[0], rel=1e-9)
    assert thornton.closed_form_restitution(v_cross / v_y) == pytest.approx(0.58, rel=1e-12)
