"""Contact laws (fem_impact.contact.laws): force, derivatives, clipping, memory, energy functions."""

import math

import numpy as np
import pytest

from fem_impact.contact import laws
from fem_impact.contact.hertz import effective_modulus, hertz_force, hertz_force_slope
from fem_impact.contact import thornton, viscous

K = 1.3e10                        # N/m^1.5, a steel sphere of R = 1 cm on steel
E_STAR = float(effective_modulus(2.1e11, 0.3, 2.1e11, 0.3))
TH = laws.thornton_parameters(0.01, E_STAR, 1.6e9)
ALPHA_Y = TH[thornton.YIELD_INDENTATION]


def viscous_params(damping):
    p = np.zeros(laws.PARAMS_SIZE)
    p[:2] = K, damping
    return p


def memory_after_max(alpha_max, state=thornton.UNLOADING):
    """Thornton memory once loaded to alpha_max and turned back."""
    mem = laws.initial_memory(laws.THORNTON, TH)
    mem = laws.update_memory(laws.THORNTON, TH, alpha_max, 0.0, mem)
    mem[thornton.STATE] = state
    return mem


def cases():
    """(law, params, memory, γ, γ̇) inside each branch, away from its kinks."""
    hc = viscous_params(0.4)
    virgin = laws.initial_memory(laws.THORNTON, TH)
    unloaded = memory_after_max(6 * ALPHA_Y)
    alpha_p = unloaded[thornton.PERMANENT_INDENTATION]
    zero = np.zeros(laws.MEMORY_SIZE)
    return [
        (laws.HERTZ, viscous_params(0.0), zero, 2e-6, 0.3),
        (laws.HUNT_CROSSLEY, hc, zero, 2e-6, 0.7),
        (laws.LANKARANI_NIKRAVESH, hc, zero, 2e-6, -1.2),
        (laws.THORNTON, TH, virgin, 0.4 * ALPHA_Y, 0.5),           # Hertz loading
        (laws.THORNTON, TH, virgin, 3.0 * ALPHA_Y, 0.5),           # plastic loading
        (laws.THORNTON, TH, unloaded, 0.5 * (alpha_p + 6 * ALPHA_Y), -0.5),   # unloading
    ]


def test_hertz_law_is_the_one_hertz_definition():
    f, f_g, f_gd = laws.contact_force(laws.HERTZ, viscous_params(0.0), 3e-6, -2.0, None)
    assert (f, f_g, f_gd) == (float(hertz_force(3e-6, K)), float(hertz_force_slope(3e-6, K)), 0.0)


@pytest.mark.parametrize("case", range(6))
def test_derivatives_match_central_differences(case):
    law, p, mem, g, gd = cases()[case]
    f, f_g, f_gd = laws.contact_force(law, p, g, gd, mem)
    hg, hv = 1e-6 * g, 1e-6 * abs(gd)
    num_g = (laws.contact_force(law, p, g + hg, gd, mem)[0]
             - laws.contact_force(law, p, g - hg, gd, mem)[0]) / (2 * hg)
    num_gd = (laws.contact_force(law, p, g, gd + hv, mem)[0]
              - laws.contact_force(law, p, g, gd - hv, mem)[0]) / (2 * hv)
    assert f > 0
    assert f_g == pytest.approx(num_g, rel=1e-7)          # O(h²) truncation ~1e-12
    assert f_gd == pytest.approx(num_gd, rel=1e-7, abs=1e-12 * f / abs(gd))


@pytest.mark.parametrize("case", range(6))
def test_power_split_sums_to_contact_power(case):
    law, p, mem, g, gd = cases()[case]
    f = laws.contact_force(law, p, g, gd, mem)[0]
    split = laws.power_split(law, p, g, gd, mem)
    assert sum(split) == pytest.approx(f * gd, rel=1e-13)
    assert split[1] >= 0 and split[2] >= 0


def test_viscous_force_is_clipped_never_pulls():
    p = viscous_params(0.5)
    for gd in (-2.0, -5.0):                               # 1 + D γ̇ ≤ 0
        assert laws.contact_force(laws.HUNT_CROSSLEY, p, 1e-6, gd, None) == (0.0, 0.0, 0.0)
        assert laws.power_split(laws.HUNT_CROSSLEY, p, 1e-6, gd, None)[2] > 0
    below = laws.contact_force(laws.HUNT_CROSSLEY, p, 1e-6, -2.0 + 1e-9, None)[0]
    assert 0 < below < 1e-9 * float(hertz_force(1e-6, K))     # continuous at the clip
    assert laws.contact_force(laws.HUNT_CROSSLEY, p, -1e-6, 1.0, None)[0] == 0.0


def test_viscous_clip_flag_and_switch():
    p, mem = viscous_params(0.5), np.zeros(laws.MEMORY_SIZE)
    assert laws.branch_switch(laws.HUNT_CROSSLEY, p, 1e-6, -1.0, mem) == pytest.approx(0.5)
    clipped = laws.update_memory(laws.HUNT_CROSSLEY, p, 1e-6, -2.0, mem, switched=True)
    assert clipped[0] == 1.0 and mem[0] == 0.0            # input untouched
    assert laws.branch_switch(laws.HUNT_CROSSLEY, p, 1e-6, -3.0, clipped) == pytest.approx(0.5)
    assert laws.update_memory(laws.HUNT_CROSSLEY, p, 1e-6, -1.0, clipped)[0] == 0.0


def test_thornton_force_is_continuous_at_its_kinks():
    virgin = laws.initial_memory(laws.THORNTON, TH)
    below, above = (laws.contact_force(laws.THORNTON, TH, ALPHA_Y * (1 + s), 1.0, virgin)
                    for s in (-1e-12, 1e-12))
    assert above[0] == pytest.approx(below[0], rel=1e-11)
    assert above[1] == pytest.approx(below[1], rel=1e-11)     # slope-continuous at yield
    top = 5 * ALPHA_Y
    mem = memory_after_max(top)
    f_virgin = laws.contact_force(laws.THORNTON, TH, top * (1 + 1e-12), 1.0, mem)
    f_unload = laws.contact_force(laws.THORNTON, TH, top * (1 - 1e-12), -1.0, mem)
    assert f_unload[0] == pytest.approx(f_virgin[0], rel=1e-10)
    assert f_unload[1] > 1.5 * f_virgin[1]                # unloading is stiffer (2E*a vs πp_yR)
    # Exactly at α* the sense of travel picks the slope a Newton step there needs.
    assert laws.contact_force(laws.THORNTON, TH, top, 1.0, mem)[1] == pytest.approx(f_virgin[1])
    assert laws.contact_force(laws.THORNTON, TH, top, -1.0, mem)[1] == pytest.approx(f_unload[1])
    alpha_p = laws.contact_zero(laws.THORNTON, TH, mem)
    assert 0 < alpha_p < top
    assert laws.contact_force(laws.THORNTON, TH, alpha_p, -1.0, mem)[0] == 0.0
    assert laws.contact_force(laws.THORNTON, TH, alpha_p * (1 + 1e-9), -1.0, mem)[0] < 1e-10 * f_virgin[0]


def test_thornton_yield_point_is_where_hertz_pressure_reaches_p_y():
    a = math.sqrt(TH[thornton.RADIUS] * ALPHA_Y)
    assert 2 * E_STAR * a / (math.pi * TH[thornton.RADIUS]) == pytest.approx(1.6e9, rel=1e-14)
    assert TH[thornton.YIELD_FORCE] == pytest.approx(
        math.pi**3 * 1.6e9**3 * 0.01**2 / (6 * E_STAR**2), rel=1e-13)


def quasi_static_path(points, n=4001):
    """γ along straight pieces through `points`, with γ̇ of the sense of travel."""
    g, gd = [], []
    for a, b in zip(points[:-1], points[1:]):
        g += list(np.linspace(a, b, n)[1:])
        gd += [math.copysign(1.0, b - a)] * (n - 1)
    return np.array(g), np.array(gd)


def test_thornton_cycle_follows_the_law_rules():
    """Load to 3α_y, unload part way, reload past the maximum to 5α_y, unload off contact,
    reload below 5α_y (elastic), unload: memory updated at every sample as at step ends."""
    curve3, curve5 = thornton.unloading_curve(TH, 3 * ALPHA_Y), thornton.unloading_curve(TH, 5 * ALPHA_Y)
    partial = 0.5 * (curve3[2] + 3 * ALPHA_Y)
    g, gd = quasi_static_path([0.0, 3 * ALPHA_Y, partial, 5 * ALPHA_Y, 0.0, 4 * ALPHA_Y, 0.0])
    mem, forces, works = laws.initial_memory(laws.THORNTON, TH), [], []
    for gi, gdi in zip(g, gd):
        forces.append(laws.contact_force(laws.THORNTON, TH, gi, gdi, mem)[0])
        mem = laws.update_memory(laws.THORNTON, TH, gi, gdi, mem)
        works.append(laws.plastic_work(laws.THORNTON, TH, mem))
    forces = np.array(forces)

    def expected(gi, gdi, top):                # the curve of the law for this part
        if gi >= top:
            return thornton.virgin_force(TH, gi)[0]
        f_max, k_u, a_p = thornton.unloading_curve(TH, top)
        return float(hertz_force(gi - a_p, k_u))

    tops = np.maximum.accumulate(np.concatenate([[0.0], g]))[:-1]   # α* before each sample
    ref = np.array([expected(gi, gdi, t) for gi, gdi, t in zip(g, gd, tops)])
    assert np.allclose(forces, ref, rtol=1e-12, atol=1e-12 * forces.max())
    assert mem[thornton.MAX_INDENTATION] == pytest.approx(5 * ALPHA_Y, rel=1e-12)
    assert mem[thornton.PERMANENT_INDENTATION] == pytest.approx(curve5[2], rel=1e-12)
    assert works[-1] == pytest.approx(
        thornton.virgin_work(TH, 5 * ALPHA_Y) - 0.4 * curve5[0] * (5 * ALPHA_Y - curve5[2]), rel=1e-12)
    # The plastic work only grows on the virgin curve; the closed cycle's ∮F dγ equals it.
    assert np.all(np.diff(works) >= 0)
    loop = np.sum(0.5 * (forces[1:] + forces[:-1]) * np.diff(g))
    assert loop == pytest.approx(works[-1], rel=1e-5)      # trapezoid error ~ (Δγ/γ)² at the kinks


def test_thornton_branch_switch_signs_along_a_cycle():
    mem = laws.initial_memory(laws.THORNTON, TH)
    sw = lambda g, gd, m: laws.branch_switch(laws.THORNTON, TH, g, gd, m)
    assert sw(0.5 * ALPHA_Y, 1.0, mem) > 0 and sw(1.01 * ALPHA_Y, 1.0, mem) < 0   # yield ahead
    assert sw(0.5 * ALPHA_Y, -1.0, mem) < 0            # or turning back before it
    mem = laws.update_memory(laws.THORNTON, TH, ALPHA_Y, 1.0, mem, switched=True)
    assert mem[thornton.STATE] == thornton.LOADING and sw(2 * ALPHA_Y, 1.0, mem) > 0
    assert sw(2 * ALPHA_Y, -1e-3, mem) < 0                                        # the maximum
    mem = laws.update_memory(laws.THORNTON, TH, 2 * ALPHA_Y, 0.0, mem, switched=True)
    assert mem[thornton.STATE] == thornton.UNLOADING and sw(1.5 * ALPHA_Y, -1.0, mem) > 0
    mem = laws.update_memory(laws.THORNTON, TH, 1.5 * ALPHA_Y, 0.0, mem, switched=True)
    assert mem[thornton.STATE] == thornton.RELOADING
    assert sw(1.9 * ALPHA_Y, 1.0, mem) > 0 and sw(2.1 * ALPHA_Y, 1.0, mem) < 0    # α* regained
    assert sw(1.9 * ALPHA_Y, -1.0, mem) < 0            # or turning back below it
    turned = laws.update_memory(laws.THORNTON, TH, 1.9 * ALPHA_Y, 0.0, mem, switched=True)
    assert turned[thornton.STATE] == thornton.UNLOADING
    mem = laws.update_memory(laws.THORNTON, TH, 2 * ALPHA_Y, 1.0, mem, switched=True)
    assert mem[thornton.STATE] == thornton.LOADING
    # A root found a hair below α_y on the way up still counts as the yield point.
    fresh = laws.initial_memory(laws.THORNTON, TH)
    near = laws.update_memory(laws.THORNTON, TH, ALPHA_Y * (1 - 1e-12), 1.0, fresh, switched=True)
    assert near[thornton.MAX_INDENTATION] == ALPHA_Y and near[thornton.STATE] == thornton.LOADING


def test_elastic_energy_and_plastic_work_before_and_after_yield():
    virgin = laws.initial_memory(laws.THORNTON, TH)
    g = 0.7 * ALPHA_Y
    assert laws.elastic_energy(laws.THORNTON, TH, g, virgin) == pytest.approx(0.4 * K_of(TH) * g**2.5)
    assert laws.plastic_work(laws.THORNTON, TH, memory_after_max(0.9 * ALPHA_Y)) == 0.0
    top = 4 * ALPHA_Y
    mem = memory_after_max(top)
    stored = laws.elastic_energy(laws.THORNTON, TH, top, mem)
    assert stored + laws.plastic_work(laws.THORNTON, TH, mem) == pytest.approx(
        thornton.virgin_work(TH, top), rel=1e-13)
    # Loading on the virgin curve: the energy function sees the new maximum at once.
    assert laws.elastic_energy(laws.THORNTON, TH, top, virgin) == pytest.approx(stored, rel=1e-13)


def K_of(p):
    return p[thornton.K]


def test_thornton_closed_form_is_the_energy_balance_of_the_law():
    """The published e(v/v_y) equals, to round-off, e² = unloading energy / impact energy
    with the maximum from the work balance along the virgin curve (so it is exact)."""
    mass = 0.05
    v_y = laws.yield_velocity(laws.THORNTON, TH, mass)
    for ratio in (1.0, 1.3, 2.0, 7.0, 30.0, 100.0):
        energy = 0.5 * mass * (ratio * v_y) ** 2
        kp = math.pi * TH[thornton.YIELD_PRESSURE] * TH[thornton.RADIUS]
        f_y, w_y = TH[thornton.YIELD_FORCE], thornton.virgin_work(TH, ALPHA_Y)
        d = (-f_y + math.sqrt(f_y**2 + 2 * kp * (energy - w_y))) / kp
        f_max, _, a_p = thornton.unloading_curve(TH, ALPHA_Y + d)
        e = math.sqrt(0.4 * f_max * (ALPHA_Y + d - a_p) / energy)
        assert thornton.closed_form_restitution(ratio) == pytest.approx(e, rel=1e-13)


def test_yield_velocity_is_thorntons_for_a_sphere_of_given_density():
    density, radius = 7800.0, TH[thornton.RADIUS]
    mass = 4 / 3 * math.pi * radius**3 * density
    v_y = laws.yield_velocity(laws.THORNTON, TH, mass)
    assert v_y == pytest.approx(1.56 * math.sqrt(1.6e9**5 / (E_STAR**4 * density)), rel=5e-4)
    assert laws.yield_velocity(laws.HERTZ, viscous_params(0.0), mass) == math.inf


def test_viscous_exact_relation_limits():
    assert viscous.exact_restitution(0.0) == 1.0
    for x in (1e-9, 1e-4):
        assert 1 - viscous.exact_restitution(x) == pytest.approx(2 * x / 3, rel=2 * x)
    assert viscous.exact_restitution(50.0) == pytest.approx(1 / 50, rel=1e-12)   # y → 1
    with pytest.raises(ValueError):
        viscous.exact_restitution(-1.0)


def test_damping_from_restitution_relations():
    assert viscous.hunt_crossley_damping(0.8, 2.0) == pytest.approx(3 * 0.2 / 4)
    assert viscous.lankarani_nikravesh_damping(0.8, 2.0) == pytest.approx(3 * 0.36 / 8)
    assert laws.rigid_restitution(laws.HERTZ, viscous_params(0.0), 1.0, 3.0) == 1.0


def test_kernel_functions_compile_with_numba_unchanged():
    """tools/check_laws_numba.py jits the dispatcher and all it calls and compares bit for
    bit with Python (runs where numba is installed; the kernel will need it)."""
    pytest.importorskip("numba")
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).resolve().parents[2] / "tools" / "check_laws_numba.py"
    run = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
