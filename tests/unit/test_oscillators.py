"""Exact modal propagation (fem_impact.solvers.kernel.oscillators) against independent quadrature."""

import numpy as np
import pytest

from fem_impact.solvers.kernel import oscillators as osc

# a rigid mode, slow modes (Taylor form, ωh ≤ 1) and fast ones (closed form), damped or not:
# one call mixes both forms, so scratch left by one mode must not leak into the next
W = np.array([0.0, 10.0, 1e3, 2e5, 1e6, 3e5, 5e4])
Z = np.array([0.0, 0.02, 0.1, 0.0, 0.05, 0.3, 0.02])
H = 1e-5


def _motion(s, eta0, vel0, coef):
    """(η, η̇) at s = τ/h from the free motion plus the monomial responses."""
    D, V = osc.monomial_responses(W, Z, H, np.atleast_1d(s), 3)
    eta, vel = osc.free_motion(W, Z, eta0, vel0, s * H)
    return eta + np.einsum("pj,pj->j", coef, D[:, 0]), vel + np.einsum("pj,pj->j", coef, V[:, 0])


def test_responses_solve_the_oscillator_equation():
    """x'' + 2ζω x' + ω² x = Σ c_p s^p: the second derivative by central differences of the
    exact velocity (step 1e-4 h: truncation ~1e-8 of the forcing's scale)."""
    rng = np.random.default_rng(3)
    eta0, vel0, coef = rng.normal(size=7), rng.normal(size=7), rng.normal(size=(4, 7))
    s, ds = 0.37, 1e-4
    _, v_minus = _motion(s - ds, eta0, vel0, coef)
    _, v_plus = _motion(s + ds, eta0, vel0, coef)
    eta, vel = _motion(s, eta0, vel0, coef)
    acc = (v_plus - v_minus) / (2 * ds * H)
    forcing = coef[0] + coef[1] * s + coef[2] * s**2 + coef[3] * s**3
    residual = acc + 2 * Z * W * vel + W**2 * eta - forcing
    scale = np.abs(forcing) + np.abs(W**2 * eta) + np.abs(acc)
    assert np.all(np.abs(residual) <= 1e-6 * scale)


def test_velocity_squares_match_quadrature_of_the_exact_motion():
    """∫η̇² over the step against composite Simpson on 4001 points of the exact velocity
    (error ~ (ω h/4000)⁴ relative: ≤ 1e-9 for ωh ≤ 10)."""
    rng = np.random.default_rng(5)
    # forcing of a size that moves the modes as much as their initial velocity (~1 m/s)
    eta0, vel0, coef = 1e-6 * rng.normal(size=7), rng.normal(size=7), rng.normal(size=(4, 7)) / H
    s = np.linspace(0.0, 1.0, 4001)
    v = np.array([_motion(si, eta0, vel0, coef)[1] for si in s])
    weights = np.ones(s.size)
    weights[1:-1:2], weights[2:-1:2] = 4.0, 2.0
    reference = (weights @ (v * v)) * (s[1] - s[0]) / 3.0 * H
    assert osc.velocity_squares(W, Z, H, eta0, vel0, coef) == pytest.approx(reference, rel=1e-9)


@pytest.mark.timeout(30)
def test_taylor_terms_as_needed_give_the_responses_of_all_terms(monkeypatch):
    """A slow mode's series stops once the first omitted term falls below TAYLOR_TAIL of the
    leading one (`taylor_terms`): its responses equal those of all TAYLOR_TERMS terms to
    round-off (1e-15 relative: the omitted terms are below 1e-18) for every ω̂ ≤ 1, ζ < 1,
    monomial and point, and it takes fewer terms for the low modes of short steps."""
    points = np.array([0.0, 0.2763932, 0.7236068, 1.0, 0.5])
    h = 1e-6
    for wh in (1e-6, 1e-3, 0.04, 0.3, 0.7, 1.0):
        for zeta in (0.0, 0.3, 0.99):
            got = osc.monomial_responses(np.array([wh / h]), np.array([zeta]), h, points, 4)
            with monkeypatch.context() as m:
                m.setattr(osc, "taylor_terms", lambda _: osc.TAYLOR_TERMS)
                full = osc.monomial_responses(np.array([wh / h]), np.array([zeta]), h, points, 4)
            for a, b in zip(got, full):
                assert np.abs(a - b).max() <= 1e-15 * np.abs(b).max(), (wh, zeta)
    assert osc.taylor_terms(0.04) <= 12 < osc.TAYLOR_TERMS == osc.taylor_terms(1.0)
