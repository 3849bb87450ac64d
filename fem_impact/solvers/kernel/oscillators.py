"""Exact propagation of modal oscillators over one step (docs/kernel.md §2).

Every mode obeys η̈ + 2ζω η̇ + ω² η = f(t), with ω = 0 for rigid-body modes and 0 ≤ ζ < 1.
Over a step of length h the forcing is a polynomial in s = τ/h, so the solution is exact:
the free motion from (η₀, η̇₀) plus the responses to the monomials s^p, which depend on the
mode only through ω̂ = ωh and ζ. In units of h the response x(s) (τ = sh, η = h² x) solves

    x'' + 2ζω̂ x' + ω̂² x = s^p,   x(0) = x'(0) = 0.

Two exact forms keep full precision: for ω̂ ≤ 1 (and rigid modes) the Taylor series in s,
whose terms fall like ω̂ᵏ/k!; above, the polynomial particular solution plus the free
oscillation that cancels its initial values (no cancellation once ω̂s ≳ 1).

Numba-shaped: one mode at a time in scalar loops, results written into arrays the caller
owns (`*_into`), so the compiled core allocates nothing per step and compiles in seconds;
the allocating forms (`free_motion`, `monomial_responses`, `velocity_squares`) wrap them for
callers outside the time loop. The same source runs interpreted where numba is absent.
"""

from __future__ import annotations

import cmath
import math

import numpy as np

TAYLOR_LIMIT = 1.0          # ω̂ = ωh at or below which the Taylor form is used
TAYLOR_TERMS = 20           # the most terms: 1/20! < 1e-18, round-off for ω̂ ≤ 1
TAYLOR_TAIL = 1e-18         # the first omitted term, relative to the leading one
MAX_DEGREE = 4              # monomials s^0..s^4 (the quartic of the midpoint check)
OSCILLATION = MAX_DEGREE + 5    # `mode_responses`' work rows from here: the free oscillation at the points
POINT_SLOTS = MAX_DEGREE + 1    # the points whose free oscillation those rows hold (the kernel's five)
RATES = MAX_DEGREE + 1      # its work columns from here: the Taylor coefficients of the rates
# 1/((k + 2)(k + 1)) of the Taylor recurrence: a product, not a division, in its serial chain
RECIPROCAL_PAIRS = 1.0 / ((np.arange(TAYLOR_TERMS + 1) + 2.0) * (np.arange(TAYLOR_TERMS + 1) + 1.0))


def free_mode(w, z, eta, vel, tau):
    """(η, η̇) at time τ (s) of one unforced mode (ω rad/s, ζ) starting from (η, η̇)."""
    wd = w * math.sqrt(1.0 - z * z)
    decay = math.exp(-z * w * tau)
    c, s = math.cos(wd * tau), math.sin(wd * tau)
    sinc = s / wd if wd > 0.0 else tau                 # sin(ω_d τ)/ω_d → τ for rigid modes
    return (decay * (eta * c + (vel + z * w * eta) * sinc),
            decay * (vel * c - (w * w * eta + z * w * vel) * sinc))


def free_motion_into(w, z, eta, vel, tau, out_eta, out_vel):
    """Free motion of every mode over τ (s), written into out_eta, out_vel (may alias)."""
    for j in range(w.shape[0]):
        out_eta[j], out_vel[j] = free_mode(w[j], z[j], eta[j], vel[j], tau)


def free_motion(w, z, eta, vel, tau):
    """(η, η̇) at time τ (s) of unforced modes starting from (η, η̇); arrays over modes."""
    out_eta, out_vel = np.empty(w.shape[0]), np.empty(w.shape[0])
    free_motion_into(w, z, eta, vel, tau, out_eta, out_vel)
    return out_eta, out_vel


def taylor_terms(wh):
    """The recurrence's last index K (coefficients up to s^(K+2)) for ω̂ = wh ≤ 1: the
    coefficients of the response to s^p fall from the leading one, at s^(p+2), like
    (rω̂)^m (p+2)!/(p+2+m)! with r = ζ + √(ζ² + 1) < 2.5 (the recurrence's growth), so the
    first omitted one is below TAYLOR_TAIL of it for every p ≤ MAX_DEGREE; at most
    TAYLOR_TERMS (low modes of short steps need about half as many)."""
    K = MAX_DEGREE
    tail = 2.5 * wh * 720.0 / 5040.0          # (2.5ω̂)^(K+1-4) 6!/(K+3)! at K = 4
    while K < TAYLOR_TERMS and tail > TAYLOR_TAIL:
        K += 1
        tail *= 2.5 * wh / (K + 3)
    return K


def taylor_coefficients(wh, zeta, P, a):
    """a[k, p]: Taylor coefficients in s of the response to s^p, p < P, of one mode with
    ω̂ = wh ≤ 1 (the recurrence of the ODE; a has TAYLOR_TERMS + 3 rows), up to
    k = `taylor_terms(wh)` + 2, which it returns; a[k, RATES + p] = k a[k, p], those of its
    rate (in s^(k−1))."""
    damping, stiffness = 2.0 * zeta * wh, wh * wh
    for p in range(P):
        a[0, p], a[1, p] = 0.0, 0.0
        a[0, RATES + p], a[1, RATES + p] = 0.0, 0.0
    terms = taylor_terms(wh)
    for k in range(terms + 1):
        for p in range(P):
            rhs = -(damping * (k + 1)) * a[k + 1, p] - stiffness * a[k, p]
            if k == p:
                rhs += 1.0
            a[k + 2, p] = rhs * RECIPROCAL_PAIRS[k]
            a[k + 2, RATES + p] = (k + 2) * a[k + 2, p]
    return terms


def particular_coefficients(wh, zeta, P, c, AB):
    """Per monomial p < P of one mode with ω̂ = wh > 0: the particular polynomial
    π_p(s) = Σ_q c[q, p] s^q (c[q, p] = 0 for q > p; c has at least P + 2 rows) and the coefficients AB[0, p], AB[1, p] of the free oscillation
    that cancels π_p(0), π_p'(0) (back-substituted from the highest degree: exact)."""
    wd = wh * math.sqrt(1.0 - zeta * zeta)
    damping, stiffness = 2.0 * zeta * wh, wh * wh
    for p in range(P):
        for q in range(c.shape[0]):
            c[q, p] = 0.0
        for q in range(p, -1, -1):
            rhs = -damping * (q + 1) * c[q + 1, p] - (q + 2) * (q + 1) * c[q + 2, p]
            if q == p:
                rhs += 1.0
            c[q, p] = rhs / stiffness
        AB[0, p] = -c[0, p]
        AB[1, p] = (-c[1, p] + zeta * wh * AB[0, p]) / wd


def point_oscillations(wh, zeta, s_points, work):
    """The free oscillation of one mode (ω̂ = wh, ζ) at the points s_points (s = τ/h):
    e^(−ζω̂s), cos ω̂_d s and sin ω̂_d s into work[OSCILLATION + 0, 1, 2][i] for the first
    POINT_SLOTS points (the kernel's five, `basis.POINTS`), read by `point_oscillation`.
    A point at 0 or 1, or the mirror 1 − s of an earlier point (the collocation nodes), costs
    no cos or sin: the angle's difference from s = 1; only the others call cos and sin."""
    alpha = zeta * wh
    wd = wh * math.sqrt(1.0 - zeta * zeta)
    c1, n1 = math.cos(wd), math.sin(wd)
    for i in range(min(s_points.shape[0], POINT_SLOTS)):
        s = s_points[i]
        mirror = -1
        for m in range(i):
            if s_points[m] == 1.0 - s:
                mirror = m
        if s == 0.0:
            co, si = 1.0, 0.0
        elif s == 1.0:
            co, si = c1, n1
        elif mirror >= 0:
            cm, nm = work[OSCILLATION + 1, mirror], work[OSCILLATION + 2, mirror]
            co, si = c1 * cm + n1 * nm, n1 * cm - c1 * nm
        else:
            co, si = math.cos(wd * s), math.sin(wd * s)
        work[OSCILLATION, i] = math.exp(-alpha * s) if alpha > 0.0 else 1.0
        work[OSCILLATION + 1, i], work[OSCILLATION + 2, i] = co, si


def point_oscillation(s_points, i, wh, zeta, work):
    """(e^(−ζω̂s), cos ω̂_d s, sin ω̂_d s) at point i: from `point_oscillations` where it
    holds them, else computed."""
    if i < POINT_SLOTS:
        return work[OSCILLATION, i], work[OSCILLATION + 1, i], work[OSCILLATION + 2, i]
    s = s_points[i]
    wd = wh * math.sqrt(1.0 - zeta * zeta)
    return math.exp(-zeta * wh * s), math.cos(wd * s), math.sin(wd * s)


def mode_responses(w, z, h, s_points, P, D, V, j, work):
    """Responses of mode j (ω rad/s, ζ) to unit forcing (τ/h)^p, p < P, at s = τ/h in
    s_points, written into D[p, i, j] (m per unit forcing) and V[p, i, j] (m/s); `work` is
    scratch (`new_work`). Above TAYLOR_LIMIT it leaves the
    free oscillation at the points in `work` (`point_oscillations`) and returns True."""
    wh = w * h
    if wh <= TAYLOR_LIMIT:
        K = taylor_coefficients(wh, z, P, work)
        for p in range(P):
            for i in range(s_points.shape[0]):
                s = s_points[i]
                if s == 0.0:                                # the step start: at rest
                    D[p, i, j], V[p, i, j] = 0.0, 0.0
                    continue
                x = work[K + 2, p]
                dx = work[K + 2, RATES + p]
                for k in range(K + 1, 0, -1):              # Horner, highest term first
                    x = x * s + work[k, p]
                    dx = dx * s + work[k, RATES + p]
                x = x * s + work[0, p]
                D[p, i, j] = x * h * h
                V[p, i, j] = dx * h
        return False
    c = work[:MAX_DEGREE + 3]
    AB = work[MAX_DEGREE + 3:MAX_DEGREE + 5]
    particular_coefficients(wh, z, P, c, AB)
    wd = wh * math.sqrt(1.0 - z * z)
    # the free oscillation at a point is the same for every monomial: computed once per
    # point, not per (point, monomial), and the nodes' mirror pairs share their cos and sin
    point_oscillations(wh, z, s_points, work)
    for i in range(s_points.shape[0]):
        s = s_points[i]
        decay, co, si = point_oscillation(s_points, i, wh, z, work)
        for p in range(P):
            A, B = AB[0, p], AB[1, p]
            x, dx = 0.0, 0.0
            for q in range(p, -1, -1):
                x = x * s + c[q, p]
            for q in range(p, 0, -1):
                dx = dx * s + q * c[q, p]
            D[p, i, j] = (x + decay * (A * co + B * si)) * h * h
            V[p, i, j] = (dx + decay * ((wd * B - z * wh * A) * co - (wd * A + z * wh * B) * si)) * h
    return True


def new_work():
    """Scratch for `mode_responses`."""
    return np.empty((TAYLOR_TERMS + 3, RATES + MAX_DEGREE + 1))


def monomial_responses_into(w, z, h, s_points, P, D, V, work):
    """`mode_responses` of every mode into D, V (P, len(s_points), modes)."""
    for j in range(w.shape[0]):
        mode_responses(w[j], z[j], h, s_points, P, D, V, j, work)


def monomial_responses(w, z, h, s_points, degree):
    """Responses to unit forcing (τ/h)^p, p = 0..degree, at s = τ/h in `s_points`.

    Returns (D, V) of shape (degree + 1, len(s_points), modes): displacement (m per unit
    forcing, m/s² per m) and velocity. Exact for every ω ≥ 0 and 0 ≤ ζ < 1.
    """
    D = np.empty((degree + 1, s_points.shape[0], w.shape[0]))
    V = np.empty_like(D)
    monomial_responses_into(w, z, h, s_points, degree + 1, D, V, new_work())
    return D, V


GAUSS_S, GAUSS_W = np.polynomial.legendre.leggauss(8)
GAUSS_S, GAUSS_W = 0.5 * (GAUSS_S + 1.0), 0.5 * GAUSS_W          # on [0, 1]


def mode_velocity_square(w, z, h, eta0, vel0, coef, j, D, V, work):
    """∫₀ʰ η̇ⱼ² dτ of mode j (m²/s) over a step whose forcing is Σ_p coef[p, j] (τ/h)^p.

    Exact: for ω̂ = ωh ≤ 1 the motion is a rapidly converging series in s, integrated by
    8-point Gauss–Legendre (error ~ω̂¹⁶/16!); above, η = Π(s) + e^{−αs}(X cos ω̂_d s +
    Y sin ω̂_d s) with Π the particular cubic, and the square of its derivative is
    integrated in closed form. D, V: scratch (4, 8, ·) for the Gauss points' responses."""
    wh = w * h
    if wh <= TAYLOR_LIMIT:
        mode_responses(w, z, h, GAUSS_S, 4, D, V, 0, work)
        total = 0.0
        for g in range(GAUSS_S.shape[0]):
            v = free_mode(w, z, eta0, vel0, GAUSS_S[g] * h)[1]
            for p in range(4):
                v += coef[p, j] * V[p, g, 0]
            total += GAUSS_W[g] * h * v * v
        return total
    c = work[:MAX_DEGREE + 3]
    AB = work[MAX_DEGREE + 3:MAX_DEGREE + 5]
    particular_coefficients(wh, z, 4, c, AB)
    alpha = z * wh
    wd = wh * math.sqrt(1.0 - z * z)
    X = eta0
    Y = (vel0 + alpha / h * eta0) * h / wd
    d0, d1, d2 = 0.0, 0.0, 0.0                      # Π'(s) = d0 + d1 s + d2 s²
    for p in range(4):
        load = h * h * coef[p, j]
        d0 += load * c[1, p]
        d1 += 2.0 * load * c[2, p]
        d2 += 3.0 * load * c[3, p]
        X += load * AB[0, p]
        Y += load * AB[1, p]
    Pc, Qs = -alpha * X + wd * Y, -alpha * Y - wd * X        # dη/ds oscillating part
    square_poly = d0 * d0 + d0 * d1 + (d1 * d1 + 2.0 * d0 * d2) / 3.0 + 0.5 * d1 * d2 + d2 * d2 / 5.0
    lam = complex(-alpha, wd)
    el = cmath.exp(lam)
    m0 = (el - 1.0) / lam
    m1 = (el - m0) / lam
    m2 = (el - 2.0 * m1) / lam
    cross = 2.0 * (complex(Pc, -Qs) * (d0 * m0 + d1 * m1 + d2 * m2)).real
    mu = 2.0 * lam
    decay2 = (1.0 - math.exp(-2.0 * alpha)) / (2.0 * alpha) if alpha > 0.0 else 1.0
    osc = (0.5 * (Pc * Pc + Qs * Qs) * decay2
           + (complex(0.5 * (Pc * Pc - Qs * Qs), -Pc * Qs) * (cmath.exp(mu) - 1.0) / mu).real)
    return (square_poly + cross + osc) / h


def damping_work(w, z, h, eta0, vel0, coef, D, V, work):
    """Σⱼ 2ζⱼωⱼ ∫₀ʰ η̇ⱼ² dτ per unit modal mass (J): the energy modal damping takes over a
    step with forcing coefficients coef (4, modes); modes without damping cost nothing."""
    total = 0.0
    for j in range(w.shape[0]):
        if z[j] > 0.0 and w[j] > 0.0:
            total += 2.0 * z[j] * w[j] * mode_velocity_square(w[j], z[j], h, eta0[j], vel0[j], coef,
                                                              j, D, V, work)
    return total


def velocity_squares(w, z, h, eta0, vel0, coef):
    """∫₀ʰ η̇ⱼ² dτ of every mode over a step whose forcing is Σ_p coef[p] (τ/h)^p (m²/s)."""
    D, V, work = np.empty((4, GAUSS_S.shape[0], 1)), np.empty((4, GAUSS_S.shape[0], 1)), new_work()
    out = np.empty(w.shape[0])
    for j in range(w.shape[0]):
        out[j] = mode_velocity_square(w[j], z[j], h, eta0[j], vel0[j], coef, j, D, V, work)
    return out
