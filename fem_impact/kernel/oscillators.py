"""Exact propagation of modal oscillators over one step (docs/kernel.md §2).

Every mode obeys η̈ + 2ζω η̇ + ω² η = f(t), with ω = 0 for rigid-body modes and 0 ≤ ζ < 1.
Over a step of length h the forcing is a polynomial in s = τ/h, so the solution is exact:
the free motion from (η₀, η̇₀) plus the responses to the monomials s^p, which depend on the
mode only through ω̂ = ωh and ζ. In units of h the response x(s) (τ = sh, η = h² x) solves

    x'' + 2ζω̂ x' + ω̂² x = s^p,   x(0) = x'(0) = 0.

Two exact forms keep full precision: for ω̂ ≤ 1 (and rigid modes) the Taylor series in s,
whose terms fall like ω̂ᵏ/k!; above, the polynomial particular solution plus the free
oscillation that cancels its initial values (no cancellation once ω̂s ≳ 1). Arrays have the
modes last, so each line is a vector operation over the modes (numpy, or numba compiled).
"""

from __future__ import annotations

import numpy as np

TAYLOR_LIMIT = 1.0          # ω̂ = ωh at or below which the Taylor form is used
TAYLOR_TERMS = 20           # 1/20! < 1e-18: round-off for ω̂ ≤ 1


def free_motion(w, z, eta, vel, tau):
    """(η, η̇) at time τ (s) of unforced modes starting from (η, η̇); arrays over modes."""
    wd = w * np.sqrt(1.0 - z * z)
    decay = np.exp(-z * w * tau)
    c, s = np.cos(wd * tau), np.sin(wd * tau)
    safe = np.where(wd > 0.0, wd, 1.0)
    sinc = np.where(wd > 0.0, s / safe, tau)              # sin(ω_d τ)/ω_d → τ for rigid modes
    return (decay * (eta * c + (vel + z * w * eta) * sinc),
            decay * (vel * c - (w * w * eta + z * w * vel) * sinc))


def monomial_responses(w, z, h, s_points, degree):
    """Responses to unit forcing (τ/h)^p, p = 0..degree, at s = τ/h in `s_points`.

    Returns (D, V) of shape (degree + 1, len(s_points), modes): displacement (m per unit
    forcing, m/s² per m) and velocity. Exact for every ω ≥ 0 and 0 ≤ ζ < 1.
    """
    n = w.shape[0]
    P, T = degree + 1, s_points.shape[0]
    D = np.zeros((P, T, n))
    V = np.zeros((P, T, n))
    w_hat = w * h
    small = np.nonzero(w_hat <= TAYLOR_LIMIT)[0]
    large = np.nonzero(w_hat > TAYLOR_LIMIT)[0]
    if small.shape[0] > 0:
        _taylor(w_hat[small], z[small], s_points, P, D, V, small)
    if large.shape[0] > 0:
        _particular(w_hat[large], z[large], s_points, P, D, V, large)
    return D * (h * h), V * h


def _taylor(wh, zeta, s_points, P, D, V, idx):
    """x(s) = Σ a_k s^k from the recurrence of the ODE (ω̂ ≤ 1: all terms decay), for all
    monomials p at once: a has shape (term, p, mode)."""
    damping = 2.0 * zeta * wh
    stiffness = wh * wh
    K = TAYLOR_TERMS
    n = wh.shape[0]
    a = np.zeros((K + 3, P, n))
    for k in range(K + 1):
        rhs = -(damping * (k + 1)) * a[k + 1] - stiffness * a[k]
        if k < P:
            rhs[k] += 1.0
        a[k + 2] = rhs / ((k + 2) * (k + 1))
    for i in range(s_points.shape[0]):
        s = s_points[i]
        x = a[K + 2].copy()
        dx = (K + 2) * a[K + 2]
        for k in range(K + 1, 0, -1):                      # Horner, highest term first
            x *= s
            x += a[k]
            dx *= s
            dx += k * a[k]
        x *= s
        x += a[0]
        D[:, i, idx] = x
        V[:, i, idx] = dx


def particular_parts(wh, zeta, P):
    """Per monomial p < P: the particular polynomial π_p(s) = Σ_q c[q, p] s^q and the
    coefficients A_p, B_p of the free oscillation that cancels π_p(0), π_p'(0)
    (back-substituted from the highest degree: exact for ω̂ > 0)."""
    wd = wh * np.sqrt(1.0 - zeta * zeta)
    damping = 2.0 * zeta * wh
    stiffness = wh * wh
    c = np.zeros((P + 2, P, wh.shape[0]))
    A = np.zeros((P, wh.shape[0]))
    B = np.zeros((P, wh.shape[0]))
    for p in range(P):
        for q in range(p, -1, -1):
            rhs = -damping * (q + 1) * c[q + 1, p] - (q + 2) * (q + 1) * c[q + 2, p]
            if q == p:
                rhs = rhs + 1.0
            c[q, p] = rhs / stiffness
        A[p] = -c[0, p]
        B[p] = (-c[1, p] + zeta * wh * A[p]) / wd
    return c, A, B


def _particular(wh, zeta, s_points, P, D, V, idx):
    """x = π(s) + e^{−ζω̂s}(A cos ω̂_d s + B sin ω̂_d s), π the polynomial particular
    solution, A, B cancelling π(0), π'(0)."""
    wd = wh * np.sqrt(1.0 - zeta * zeta)
    c, A, B = particular_parts(wh, zeta, P)
    for p in range(P):
        for i in range(s_points.shape[0]):
            s = s_points[i]
            x = np.zeros(wh.shape[0])
            dx = np.zeros(wh.shape[0])
            for q in range(p, -1, -1):
                x = x * s + c[q, p]
            for q in range(p, 0, -1):
                dx = dx * s + q * c[q, p]
            decay = np.exp(-zeta * wh * s)
            co, si = np.cos(wd * s), np.sin(wd * s)
            D[p, i, idx] = x + decay * (A[p] * co + B[p] * si)
            V[p, i, idx] = dx + decay * ((wd * B[p] - zeta * wh * A[p]) * co - (wd * A[p] + zeta * wh * B[p]) * si)


GAUSS_S, GAUSS_W = np.polynomial.legendre.leggauss(8)
GAUSS_S, GAUSS_W = 0.5 * (GAUSS_S + 1.0), 0.5 * GAUSS_W          # on [0, 1]


def velocity_squares(w, z, h, eta0, vel0, coef):
    """∫₀ʰ η̇ⱼ² dτ of every mode over a step whose forcing is Σ_p coef[p] (τ/h)^p (m²/s).

    Exact: for ω̂ = ωh ≤ 1 the motion is a rapidly converging series in s, integrated by
    8-point Gauss–Legendre (error ~ω̂¹⁶/16!); above, η = Π(s) + e^{−αs}(X cos ω̂_d s +
    Y sin ω̂_d s) with Π the particular cubic, and the square of its derivative is
    integrated in closed form. Used for the energy modal damping takes (2ζω ∫η̇²)."""
    n = w.shape[0]
    out = np.zeros(n)
    wh = w * h
    small = np.nonzero(wh <= TAYLOR_LIMIT)[0]
    large = np.nonzero(wh > TAYLOR_LIMIT)[0]
    if small.shape[0] > 0:
        D, V = monomial_responses(w[small], z[small], h, GAUSS_S, 3)
        for g in range(GAUSS_S.shape[0]):
            _, v = free_motion(w[small], z[small], eta0[small], vel0[small], GAUSS_S[g] * h)
            for p in range(4):
                v = v + coef[p, small] * V[p, g]
            out[small] += GAUSS_W[g] * h * v * v
    if large.shape[0] > 0:
        out[large] = _closed_velocity_squares(wh[large], z[large], h, eta0[large], vel0[large],
                                              coef[:, large])
    return out


def _closed_velocity_squares(wh, zeta, h, eta0, vel0, coef):
    alpha = zeta * wh
    wd = wh * np.sqrt(1.0 - zeta * zeta)
    c, A, B = particular_parts(wh, zeta, 4)
    poly = np.zeros((4, wh.shape[0]))                     # Π(s) = Σ_q poly[q] s^q (m)
    X = eta0.copy()
    Y = (vel0 + alpha / h * eta0) * h / wd
    for p in range(4):
        for q in range(4):
            poly[q] += h * h * coef[p] * c[q, p]
        X += h * h * coef[p] * A[p]
        Y += h * h * coef[p] * B[p]
    d = np.empty((3, wh.shape[0]))                         # Π'(s) = Σ_q d[q] s^q
    d[0], d[1], d[2] = poly[1], 2.0 * poly[2], 3.0 * poly[3]
    Pc, Qs = -alpha * X + wd * Y, -alpha * Y - wd * X        # dη/ds oscillating part
    square_poly = np.zeros(wh.shape[0])                     # ∫₀¹ Π'² ds
    for i in range(3):
        for j in range(3):
            square_poly += d[i] * d[j] / (i + j + 1)
    lam = -alpha + 1j * wd
    el = np.exp(lam)
    m0 = (el - 1.0) / lam
    m1 = (el - m0) / lam
    m2 = (el - 2.0 * m1) / lam
    cross = 2.0 * ((Pc - 1j * Qs) * (d[0] * m0 + d[1] * m1 + d[2] * m2)).real
    mu = 2.0 * lam
    decay2 = np.where(alpha > 0.0, (1.0 - np.exp(-2.0 * alpha)) / np.where(alpha > 0.0, 2.0 * alpha, 1.0), 1.0)
    osc = (0.5 * (Pc * Pc + Qs * Qs) * decay2
           + ((0.5 * (Pc * Pc - Qs * Qs) - 1j * Pc * Qs) * (np.exp(mu) - 1.0) / mu).real)
    return (square_poly + cross + osc) / h
