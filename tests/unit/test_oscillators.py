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


@pytest.mark.timeout(30)
def test_responses_at_the_nodes_equal_those_at_each_point_alone():
    """At the kernel's points (`basis.POINTS`: 0, 1, ½ and the mirror pair s, 1 − s) the
    free oscillation's cos and sin come from s = 1 and the mirror point (angle subtraction,
    `point_oscillations`) instead of their own calls: the responses equal those computed
    one point at a time, to round-off (1e-13 of each monomial's largest response: a few
    ulp of cos and sin, times the particular solution's size 1/ω̂², against responses of
    size 1/ω̂² too), over both forms, damped or not."""
    from fem_impact.solvers.kernel.basis import POINTS
    for h in (1e-7, 1e-6, 1e-5, 1e-4):
        together = osc.monomial_responses(W, Z, h, POINTS, 4)
        for i, s in enumerate(POINTS):
            alone = osc.monomial_responses(W, Z, h, np.array([s]), 4)
            for a, b in zip(together, alone):
                scale = np.abs(a).max(axis=1, keepdims=True)         # per monomial and mode
                assert np.all(np.abs(a[:, i:i + 1] - b) <= 1e-13 * scale), (h, s)


@pytest.mark.timeout(30)
def test_basis_free_motion_coefficients_are_the_oscillators_own():
    """`basis.fill_slot`'s free-motion coefficients at the points after the first (A, B:
    η(τ) = A η₀ + B (η̇₀ + ζωη₀) for the undamped part) read the responses' cos and sin:
    they equal e^(−ζωτ) cos ω_d τ and e^(−ζωτ) sin(ω_d τ)/ω_d (τ for a rigid mode) to 1e-14
    (round-off of an angle up to ω̂ ≈ 10 rad), in both forms and with the midpoint."""
    from fem_impact.solvers.kernel import basis
    N, K = W.size, 1
    beta, rigid, g = np.ones((K, N)), W == 0.0, np.zeros(N)
    for h in (1e-7, 1e-5):
        for midpoint in (False, True):
            A, B = np.full((4, N), np.nan), np.full((4, N), np.nan)
            slots = [np.empty(shape) for shape in ((4, 5, N), (4, 5, N))]
            RE, REV, RQ, RQV = (np.empty(N) for _ in range(4))
            H_, HV = np.empty((3 * K, 3 * K)), np.empty((3 * K, 3 * K))
            H0, HV0 = np.empty((3 * K, K)), np.empty((3 * K, K))
            G, GV = np.empty((K, 3)), np.empty((K, 3))
            HE, HEV, HER = np.empty((K, K)), np.empty((K, K)), np.empty((K, K))
            basis.fill_slot(W, Z, rigid, beta, g, h, *slots, A, B, RE, REV, RQ, RQV, H_, HV, H0, HV0,
                            G, GV, HE, HEV, HER, np.empty(N), np.empty(N), np.empty((5, 5, N)),
                            np.empty((5, 5, N)), osc.new_work(), midpoint)
            points = (basis.POINTS if midpoint else basis.NODES)[1:]
            tau = points[:, None] * h
            wd = W * np.sqrt(1.0 - Z * Z)
            decay = np.exp(-Z * W * tau)
            sinc = np.where(wd > 0.0, np.sin(wd * tau) / np.where(wd > 0.0, wd, 1.0), tau)
            n = points.size
            np.testing.assert_allclose(A[:n], decay * np.cos(wd * tau), rtol=0, atol=1e-14)
            np.testing.assert_allclose(B[:n] / h, decay * sinc / h, rtol=0, atol=1e-14)
