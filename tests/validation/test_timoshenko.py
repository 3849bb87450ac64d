"""Timoshenko beams validated: FE twins against the analytic modes, the Euler–Bernoulli limit,
freedom from shear locking, and the pendulum's e against a direct FE time integration
(docs/timoshenko.md)."""

import numpy as np
import pytest

from fem_impact.compare.crossval_timoshenko import timoshenko_report
from fem_impact.compare.references.direct_timoshenko import direct_fe_timoshenko
from fem_impact.compare.theories import eb_limit_exponent, theory_run, theory_study
from fem_impact.modal import analytic_modes
from fem_impact.modal.fe_timoshenko import fe_timoshenko_modes
from fem_impact.modal.modeset import TIMOSHENKO_FAMILIES
from fem_impact.modal.timoshenko import EULER_BERNOULLI_TWIN, shear_coefficient, timoshenko_modes

pytestmark = pytest.mark.validation

L = 1.0
NU = 0.3
E_KG = 2 * (1 + NU) / shear_coefficient("rectangle", NU)


def _frequency_errors(fe, an):
    return np.abs((fe.wavenumbers / an.wavenumbers) ** 2 - 1)


@pytest.mark.parametrize("family", TIMOSHENKO_FAMILIES)
@pytest.mark.parametrize("slenderness", [10.0, 30.0, 100.0])
def test_fe_matches_analytic_to_1e8(family, slenderness):
    # P4/P3, h⁶: 10 modes on 120 elements; measured at most 2e-9 (mode 10, L/r = 100),
    # so 1e-8 leaves a factor 5 for the discretisation error alone
    r = L / slenderness
    an = timoshenko_modes(family, 10, L, r, E_KG)
    fe = fe_timoshenko_modes(family, 10, L, r, E_KG, elements=120)
    assert _frequency_errors(fe, an).max() < 1e-8
    diff = fe.invariants.first_moment - an.invariants.first_moment
    assert np.abs(diff).max() < 1e-8 * L ** 2


@pytest.mark.parametrize("family", TIMOSHENKO_FAMILIES)
def test_two_hundred_modes_no_root_missed(family):
    # at L/r = 10 most of these modes lie in the second spectrum, where the two wave
    # families' roots interleave and (free–free) cross; a missed or spurious root would
    # shift every later mode by one, an O(1) error. Top mode's FE error: measured 1.7e-7.
    an = timoshenko_modes(family, 200, L, L / 10, E_KG)
    fe = fe_timoshenko_modes(family, 200, L, L / 10, E_KG, elements=400)
    err = _frequency_errors(fe, an)
    assert err.max() < 1e-6
    assert err[:50].max() < 1e-9


@pytest.mark.parametrize("family", TIMOSHENKO_FAMILIES)
def test_euler_bernoulli_limit_like_r_over_l_squared(family):
    # |ω_T/ω_EB − 1| ∝ (r/L)² for slender beams: fitted exponent 2 within 0.02 over
    # L/r = 300..10⁴ (the next term, (r/L)⁴, is 1e-3 of the first at L/r = 300)
    eb = analytic_modes(EULER_BERNOULLI_TWIN[family], 5, L).wavenumbers
    ratios = np.array([100.0, 300.0, 1000.0, 3000.0, 10000.0])[1:]
    diff = np.array([np.abs((timoshenko_modes(family, 5, L, L / s, E_KG).wavenumbers / eb) ** 2 - 1)
                     for s in ratios])
    for mode in range(5):
        slope = np.polyfit(np.log(1 / ratios), np.log(diff[:, mode]), 1)[0]
        assert abs(slope - 2.0) < 0.02, (mode, slope)


@pytest.mark.parametrize("family", TIMOSHENKO_FAMILIES)
def test_no_shear_locking(family):
    # one coarse mesh (16 elements), L/r from 10 to 1000: a locking element's error grows
    # with L/r (equal-order P3/P3 fully integrated, the same code with w in P3: 10.6-10.8x
    # from L/r = 100 to 1000, 3.6e-5 on mode 3 at 1000); here it is the same at L/r = 100
    # and 1000 (measured ratio 1.02-1.29).
    # (Past L/r ~ 3000 the FE's round-off, not locking, sets a floor ~1e-8..1e-7 on mode 1.)
    errors = {}
    for slenderness in (10.0, 100.0, 1000.0):
        r = L / slenderness
        an = timoshenko_modes(family, 3, L, r, E_KG)
        errors[slenderness] = _frequency_errors(
            fe_timoshenko_modes(family, 3, L, r, E_KG, elements=16), an)
    assert np.all(errors[1000.0] < 1.5 * errors[100.0])
    assert max(e.max() for e in errors.values()) < 1e-6


@pytest.mark.parametrize("family", TIMOSHENKO_FAMILIES)
def test_crossval_report_rates_and_mac(family):
    report = timoshenko_report(family, 6, L, L / 30, E_KG)
    for mode, rate in report["rates"]["rates"].items():
        assert 5.9 < rate < 6.1, (mode, rate)       # h⁶ (ψ in P3, w in P4)
    assert report["mac"]["diag_min"] > 1 - 1e-9      # 1 − O(shape error²), shape error ~1e-5
    assert report["mac"]["offdiag_max"] < 1e-10
    # the default mesh, 6 elements per mode (36 here): measured 3e-8..9e-8 on mode 6
    assert report["frequency_error_max"] < 2e-7


def test_pendulum_e_converges_to_the_direct_fe_timoshenko_reference():
    # The modal e under Timoshenko converges like 1/n (the shear-dominated modes add
    # point compliance φ(L1)²/ω² ∝ 1/n²): Richardson on n = 80, 160 against the direct FE
    # time integration (40 P4/P3 elements, Δt = 5e-8 s: mesh and step errors ~1e-7).
    # Measured difference 3.4e-5, the next term of the 1/n expansion; tolerance 1e-4.
    e80 = theory_run("transverse-free", "timoshenko", 80, rtol=1e-8).e
    e160 = theory_run("transverse-free", "timoshenko", 160, rtol=1e-8).e
    direct = direct_fe_timoshenko(40, E_KG).e
    assert abs(2 * e160 - e80 - direct) < 1e-4
    assert e80 < e160 < direct                    # from below, monotone


def test_pendulum_e_tends_to_euler_bernoulli_like_r_over_l_squared():
    # ρA and EI fixed, r scaled by 1/10, 1/30, 1/100 (L/r = 239..2390): the EB e is one
    # number, the Timoshenko e approaches it with an exponent 2 (fitted, within 0.15: the
    # contact's own time scale shifts with the frequencies, second order in (r/L)²)
    runs = theory_study("transverse-free", counts=(10,), scales=(0.1, 1 / 30, 0.01))
    assert abs(eb_limit_exponent(runs) - 2.0) < 0.15
    eb = next(r.e for r in runs if r.theory == "euler-bernoulli")
    thinnest = min((r for r in runs if r.theory == "timoshenko"), key=lambda r: r.scale)
    assert abs(thinnest.e - eb) < 1e-5
