"""Plane-stress bodies against the 1D theories and the rod's wave solution (docs/plane-stress.md).

The 2D strip differs from the 1D models by what their kinematics leave out, each with a
known leading term in the slenderness (r² = h²/12, k the mode's wavenumber):

* axial modes, Love's lateral inertia: 1 − ω/ω_bar = ½ ν² (k r)²   (k = π/L for mode 1)
* bending modes, shear and rotary inertia (Timoshenko): 1 − ω/ω_EB ≈ ½ (k r)² (1 + E/(κG)),
  κ = 5/6, k = β/L; exact for a simply supported beam, an estimate for other supports
  (the coefficient differs by O(10 %), measured below and in docs/plane-stress.md).
"""

from __future__ import annotations

import numpy as np
import pytest

import fem_impact
from fem_impact.compare.references.love_rod import love_rod_e
from fem_impact.compare.references.wave import wave_solution
from fem_impact.modal import plane_stress as ps

pytestmark = pytest.mark.validation

E, RHO, NU, T, L = 2e11, 7800.0, 0.3, 0.01, 1.0
R2 = lambda h: h * h / 12.0                            # noqa: E731  (squared radius of gyration)
SHEAR = 1.0 + E / (5.0 / 6.0 * E / (2.0 * (1.0 + NU)))  # 1 + E/(κG)
BETA = {"free-free": 4.7300407449, "pinned-free": 3.9266023120}


def strip(slenderness):
    h = slenderness * L
    return ps.assemble(ps.rectangle(L, h, max(40, int(2 / slenderness)), 2), RHO, T, E, NU), h


@pytest.mark.parametrize("slenderness", [0.1, 0.05, 0.025])
def test_first_axial_frequency_carries_loves_lateral_inertia(slenderness):
    body, h = strip(slenderness)
    modes = ps.frame_modes(body, 40 if slenderness > 0.03 else 80, "free-free")
    bar = np.pi / L * np.sqrt(E / RHO)
    deficit = 1.0 - modes.omega[np.argmin(np.abs(modes.omega - bar))] / bar
    love = 0.5 * NU**2 * (np.pi / L) ** 2 * R2(h)
    # next term of the dispersion relation is O((kr)⁴) relative, 1 % at h/L = 0.1; the
    # mesh error of the Q2 strip is ~1e-8 here (measured: ny = 4 changes d by < 1e-4 of d)
    assert deficit / love == pytest.approx(1.0, abs=15 * (slenderness / 0.1) ** 2 * 1e-3)


@pytest.mark.parametrize("attachment", ["free-free", "pinned-free"])
def test_first_bending_frequency_parts_from_euler_bernoulli_like_h_over_l_squared(attachment):
    deficits = []
    for slenderness in (0.05, 0.025):
        body, h = strip(slenderness)
        w = ps.frame_modes(body, 2, attachment).omega[0]
        euler = (BETA[attachment] / L) ** 2 * np.sqrt(E * R2(h) / RHO)
        deficit = 1.0 - w / euler
        timoshenko = 0.5 * (BETA[attachment] / L) ** 2 * R2(h) * SHEAR
        # the simply-supported estimate of the coefficient: measured 0.92-0.93 (free-free)
        # and 0.96-0.97 (pinned-free) of it
        assert 0.85 < deficit / timoshenko < 1.0
        deficits.append(deficit / slenderness**2)
    assert deficits[1] / deficits[0] == pytest.approx(1.0, abs=0.02)     # (h/L)² law


PLANE = ['bodies.rod.theory="plane-stress"', "bodies.rod.height=0.02", "bodies.rod.modes.symmetric=true"]
PAPER = ["bodies.rod.modes.count=30", "solver.rtol=1e-8"]         # the paper's 30 axial modes


@pytest.mark.timeout(60)
def test_axial_impact_under_plane_stress_is_the_bar_plus_loves_lateral_inertia():
    """The paper's rod (L/h = 75, h = 2 cm, contact spread over the end face) at its 30
    axial modes: e within 1e-2 of the bar's (measured −1.9e-5) and the difference is the
    Rayleigh–Love rod's (measured −1.5e-5; the strip minus the Love rod is −5.1e-6, the
    same on a 512 × 8 mesh: Love's first-order theory at k r ≤ 0.36, the 2D rest). The
    wave solution is 5e-3 above both: the truncation at 30 modes, the bar's too."""
    plane = fem_impact.simulate(fem_impact.load_scene(
        "axial-free", PAPER + PLANE + ["bodies.rod.modes.elements=[256, 8]"])).e
    bar = fem_impact.simulate(fem_impact.load_scene("axial-free", PAPER)).e
    love = love_rod_e("axial-free", PAPER, 0.02**2 / 12, 0.3)
    assert abs(plane - bar) < 1e-2
    assert abs(plane - love) < 1e-5 < abs(love - bar)
    assert abs(plane - wave_solution().e) < 1e-2


@pytest.mark.timeout(60)
def test_a_point_contact_on_the_strip_does_not_converge_in_the_modes():
    """A point force on a 2D continuum has a logarithmically infinite compliance: with the
    force at one node (contact_width = 0) e grows with the modes away from the face-spread
    contact's (measured 5.3e-4 at 60 modes, 1.8e-3 at 122, 4.5e-3 at 480)."""
    def e(count, width):
        return fem_impact.simulate(fem_impact.load_scene("axial-free", PLANE + [
            f"bodies.rod.modes.count={count}", f"bodies.rod.contact_width={width}", "solver.rtol=1e-8"])).e
    gaps = [e(n, 0.0) - e(n, 0.02) for n in (60, 122)]
    assert 0.0 < gaps[0] < gaps[1] / 2
