"""Analytic modes of the uniform Timoshenko beam (shear and rotary inertia), docs/timoshenko.md.

Fields: deflection w(x) (dimensionless shape, m per modal coordinate m) and section rotation
ψ(x) (1/m). With ρA, ρI = ρA r², EI and κGA = EI/(e r²), e = E/(κG), the free vibration

    ρA ω² w + κGA (w'' − ψ') = 0,    ρI ω² ψ + EI ψ'' + κGA (w' − ψ) = 0

has solutions e^(kx) whose k² = s solves s² + λr²(1 + e) s − λ(1 − e r⁴ λ) = 0,
λ = ρAω²/EI (1/m⁴), with ψ = (k² + c)/k · w, c = λ e r². One root s₋ = −b² < 0 always gives
trigonometric waves; the other, s₊, is positive (hyperbolic) below the critical frequency
ω_c = √(κGA/ρI) (λ_c = 1/(e r⁴)) and negative above it (the second spectrum).

The s₊ pair is written on the ψ side as the entire functions of s

    ψ = cosh(αx), w = s·(sinh(αx)/α)/(s + c);   ψ = sinh(αx)/α, w = cosh(αx)/(s + c)   (α = √s)

which pass through ω_c without any singularity (at s = 0: ψ = 1, w = 0 and ψ = x, w = 1/c);
for αL > EXPONENTIAL_FROM they are replaced by the decaying exponentials e^(α(x−L)), e^(−αx),
which changes the boundary determinant by the negative factor −e^(αL)/(2α) only (its sign
is flipped back), so nothing overflows for hundreds of modes. Roots: sign changes of the
row-scaled 4×4 boundary determinant on a grid fine in the phase L(b + a)/π (a = √(−s₊) above
ω_c; about one root per unit phase), refined by brentq.

Wavenumbers β are defined as for Euler–Bernoulli beams, ω = (β/L)²√(EI/ρA), so
`ModeSet.natural_frequencies(EI, ρA)` holds unchanged. Normalisation: the Timoshenko mass,
(1/L)∫(w_i w_j + r² ψ_i ψ_j) dx = δ_ij, i.e. the modal mass of each mode is the body mass.
Sign: w(L) > 0 at the free end.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from fem_impact.modal.modeset import TIMOSHENKO_FAMILIES, Invariants, ModeSet, gauss_rule


EULER_BERNOULLI_TWIN = {"timoshenko-pinned-free": "beam-pinned-free",
                        "timoshenko-cantilever": "beam-cantilever",
                        "timoshenko-free-free": "beam-free-free"}
EXPONENTIAL_FROM = 20.0      # αL above which the s₊ pair is written with exponentials
PHASE_STEP = 1.0 / 64.0      # grid step in the phase L(b + a)/π, ~1/64 of a root spacing
LEFT_END = {"timoshenko-pinned-free": "pinned", "timoshenko-cantilever": "clamped",
            "timoshenko-free-free": "free"}


def shear_coefficient(section: str, poisson_ratio: float) -> float:
    """Cowper's κ: rectangle 10(1+ν)/(12+11ν), circle 6(1+ν)/(7+6ν) (dimensionless)."""
    nu = poisson_ratio
    if section == "rectangle":
        return 10.0 * (1.0 + nu) / (12.0 + 11.0 * nu)
    if section == "circle":
        return 6.0 * (1.0 + nu) / (7.0 + 6.0 * nu)
    raise ValueError(f"unknown section {section!r}: use 'rectangle' or 'circle'")


def _check(family, radius_of_gyration, shear_ratio, length):
    if family not in TIMOSHENKO_FAMILIES:
        raise ValueError(f"unknown Timoshenko family {family!r}: use one of "
                         f"{', '.join(TIMOSHENKO_FAMILIES)}")
    if not length > 0 or not radius_of_gyration > 0:
        raise ValueError("length and radius_of_gyration must be positive (m)")
    if not shear_ratio > 0:
        raise ValueError(f"shear_ratio E/(κG) must be positive, got {shear_ratio!r}")


def _roots_s(beta, rho, e):
    """(s₊, s₋, c) per unit length L = 1: rho = r/L, beta⁴ = λL⁴, no cancellation."""
    lam = beta ** 4
    B = lam * rho ** 2 * (1.0 + e)
    C = lam * (1.0 - e * rho ** 4 * lam)
    root = np.sqrt(lam ** 2 * rho ** 4 * (1.0 - e) ** 2 + 4.0 * lam)   # √(B² + 4C) > 0
    return 2.0 * C / (B + root), -0.5 * (B + root), lam * e * rho ** 2


def _basis(x, beta, rho, e):
    """Values at x (L = 1) of the four solutions: arrays (4, len x) of w, w', ψ, ψ', and
    the sign factor of the boundary determinant (−1 where the exponentials are used)."""
    x = np.asarray(x, dtype=float)
    sp, sm, c = _roots_s(beta, rho, e)
    b = np.sqrt(-sm)
    g = b - c / b
    cb, sb = np.cos(b * x), np.sin(b * x)
    w = [cb, sb]
    dw = [-b * sb, b * cb]
    psi = [-g * sb, g * cb]
    dpsi = [-g * b * cb, -g * b * sb]
    d = sp + c
    sign = 1.0
    if sp < 0.0:                       # second spectrum: both waves trigonometric
        a = np.sqrt(-sp)
        ca, sa = np.cos(a * x), np.sin(a * x)
        w += [-a * sa / d, ca / d]
        dw += [sp * ca / d, -a * sa / d]
        psi += [ca, sa / a]
        dpsi += [-a * sa, ca]
    elif np.sqrt(sp) <= EXPONENTIAL_FROM:
        a = np.sqrt(sp)
        ch, sh = np.cosh(a * x), np.sinh(a * x)
        shx = sh / a if a > 0 else x
        w += [sp * shx / d, ch / d]
        dw += [sp * ch / d, a * sh / d]
        psi += [ch, shx]
        dpsi += [a * sh, ch]
    else:
        a = np.sqrt(sp)
        ep, em = np.exp(a * (x - 1.0)), np.exp(-a * x)
        w += [a * ep / d, -a * em / d]
        dw += [a * a * ep / d, a * a * em / d]
        psi += [ep, em]
        dpsi += [a * ep, -a * em]
        sign = -1.0
    return np.array(w), np.array(dw), np.array(psi), np.array(dpsi), sign


def _end_rows(kind, w, dw, psi, dpsi):
    if kind == "clamped":
        return [w, psi]
    if kind == "pinned":
        return [w, dpsi]
    return [dpsi, dw - psi]             # free: no moment EIψ', no shear κGA(w' − ψ)


def boundary_matrix(family, beta, rho, e):
    """The 4×4 boundary matrix (rows scaled to unit max) and the determinant's sign factor."""
    w, dw, psi, dpsi, sign = _basis(np.array([0.0, 1.0]), beta, rho, e)
    rows = (_end_rows(LEFT_END[family], w[:, 0], dw[:, 0], psi[:, 0], dpsi[:, 0])
            + _end_rows("free", w[:, 1], dw[:, 1], psi[:, 1], dpsi[:, 1]))
    A = np.array(rows)
    return A / np.abs(A).max(axis=1, keepdims=True), sign


def determinant(family, beta, rho, e) -> float:
    """Scaled frequency determinant, continuous in β with a sign change at every root."""
    A, sign = boundary_matrix(family, beta, rho, e)
    return sign * np.linalg.det(A)


def phase(beta, rho, e):
    """L(b + a)/π at wavenumber β (rho = r/L): about the number of modes below it."""
    sp, sm, _ = _roots_s(beta, rho, e)
    return (np.sqrt(-sm) + np.sqrt(np.maximum(-sp, 0.0))) / np.pi


def wavenumbers(family, count, rho, e):
    """First `count` roots β (L = 1) of the frequency determinant."""
    top = float(count) + 4.0
    while True:
        table = np.geomspace(1e-2, np.pi * top + 10.0, 200_000)   # β; phase >= β/π
        phase_ = phase(table, rho, e)
        grid = np.interp(np.arange(phase_[0], min(phase_[-1], top), PHASE_STEP), phase_, table)
        det = np.array([determinant(family, bi, rho, e) for bi in grid])
        change = np.nonzero(np.sign(det[:-1]) * np.sign(det[1:]) < 0)[0]
        roots = [brentq(lambda z: determinant(family, z, rho, e), grid[i], grid[i + 1],
                        xtol=1e-300, rtol=1e-15, maxiter=200) for i in change]
        roots = [z for z in roots if _is_root(family, z, rho, e)]
        if len(roots) >= count or phase_[-1] < top:
            if len(roots) < count:
                raise RuntimeError(f"found {len(roots)} of {count} Timoshenko roots")
            return np.array(roots[:count])
        top *= 2.0


def _is_root(family, beta, rho, e):
    """A true root (not a jump of the determinant): the smallest singular value is round-off."""
    A, _ = boundary_matrix(family, beta, rho, e)
    sv = np.linalg.svd(A, compute_uv=False)
    return sv[-1] <= 1e-8 * sv[0]


def _coefficients(family, beta, rho, e):
    A, _ = boundary_matrix(family, beta, rho, e)
    v = np.linalg.svd(A)[2][-1]
    w_end = _basis(np.array([1.0]), beta, rho, e)[0][:, 0] @ v
    return v if w_end >= 0 else -v


def _evaluator(family, length, beta, rho, e, coef, scale):
    """(x, derivative) -> w^(d)(x) (count, len x), and the same for ψ^(d)."""

    def fields(x, derivative):
        xi = np.asarray(x, dtype=float) / length
        out_w = np.empty((len(beta), xi.size))
        out_p = np.empty((len(beta), xi.size))
        for i, (bi, ci) in enumerate(zip(beta, coef)):
            w, dw, psi, dpsi, _ = _basis(xi, bi, rho, e)
            if derivative == 0:
                out_w[i], out_p[i] = ci @ w, ci @ psi / length
            elif derivative == 1:
                out_w[i], out_p[i] = ci @ dw / length, ci @ dpsi / length ** 2
            else:   # w'' = ψ' − (ρAω²/κGA) w and ψ'' = −(κGA/EI)(w' − ψ) − ρIω²/EI ψ
                lam = bi ** 4
                wpp = ci @ dpsi - lam * e * rho ** 2 * (ci @ w)
                ppp = -(ci @ dw - ci @ psi) / (e * rho ** 2) - rho ** 2 * lam * (ci @ psi)
                out_w[i], out_p[i] = wpp / length ** 2, ppp / length ** 3
        return scale[:, None] * out_w, scale[:, None] * out_p

    return (lambda x, d=0: fields(x, d)[0]), (lambda x, d=0: fields(x, d)[1])


def max_wavenumber(beta, rho, e) -> float:
    """Largest dimensionless physical wavenumber L·max(b, |α|) of the modes, for quadrature."""
    sp, sm, _ = _roots_s(np.asarray(beta), rho, e)
    return float(np.max(np.sqrt(np.maximum(-sm, np.abs(sp)))))


def timoshenko_modes(family: str, count: int, length: float, radius_of_gyration: float,
                     shear_ratio: float) -> ModeSet:
    """The first `count` analytic modes of a uniform Timoshenko beam.

    radius_of_gyration r = √(I/A) (m); shear_ratio e = E/(κG) (dimensionless). The
    ModeSet's `shape` is the deflection w, `section_rotation` the rotation ψ (1/m).
    Invariants (per unit ρA): integral ∫w, first_moment ∫x w + r²∫ψ (the rotation
    coupling m_θf/ρA, rotary part included), gram ∫(w w + r² ψ ψ) = L·I, stiffness_gram
    ∫ψ'ψ' + ∫(w'−ψ)(w'−ψ)/(e r²) = L (β/L)⁴ I (per unit EI).
    """
    _check(family, radius_of_gyration, shear_ratio, length)
    if not isinstance(count, (int, np.integer)) or count < 1:
        raise ValueError(f"count must be a positive integer, got {count!r}")
    rho, e = radius_of_gyration / length, float(shear_ratio)
    beta = wavenumbers(family, int(count), rho, e)
    coef = np.array([_coefficients(family, bi, rho, e) for bi in beta])
    w_raw, psi_raw = _evaluator(family, length, beta, rho, e, coef, np.ones(len(beta)))
    x, wq = gauss_rule(length, max_wavenumber(beta, rho, e))
    w, psi = w_raw(x), psi_raw(x)
    r2 = radius_of_gyration ** 2
    scale = np.sqrt(length / ((w * w + r2 * psi * psi) @ wq))
    w, psi = scale[:, None] * w, scale[:, None] * psi
    w_eval, psi_eval = _evaluator(family, length, beta, rho, e, coef, scale)
    integral = w @ wq
    first = (w * x + r2 * psi) @ wq
    if family == "timoshenko-free-free":       # orthogonal to the rigid translation (w = 1)
        integral = np.zeros_like(integral)
    if family != "timoshenko-cantilever":      # and to the rotation (w = x, ψ = 1) exactly
        first = np.zeros_like(first)
    invariants = Invariants(integral, first, length * np.eye(len(beta)),
                            np.diag(length * (beta / length) ** 4))
    return ModeSet(family, float(length), beta, invariants, w_eval, "analytic",
                   f"analytic {family}, {count} modes, L/r = {length / radius_of_gyration:.4g}, "
                   f"E/(kappa G) = {e:.4g}", rotation=psi_eval,
                   radius_of_gyration=float(radius_of_gyration), shear_ratio=e)
