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
ω_c; about one root per unit phase), refined locally where |det| dips without a sign change,
then by brentq. Free–free modes are solved on the half beam (guided or pinned at the
midpoint) and mirrored: their symmetric and antisymmetric spectra cross, and a crossing is
a double zero with no sign change (docs/timoshenko.md §3).

Wavenumbers β are defined as for Euler–Bernoulli beams, ω = (β/L)²√(EI/ρA), so
`ModeSet.natural_frequencies(EI, ρA)` holds unchanged. Normalisation: the Timoshenko mass,
(1/L)∫(w_i w_j + r² ψ_i ψ_j) dx = δ_ij, i.e. the modal mass of each mode is the body mass.
Sign: w(L) > 0 at the free end.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
from scipy.optimize import brentq

from fem_impact.modal.modeset import TIMOSHENKO_FAMILIES, Invariants, ModeSet, gauss_rule


EULER_BERNOULLI_TWIN = {"timoshenko-pinned-free": "beam-pinned-free",
                        "timoshenko-cantilever": "beam-cantilever",
                        "timoshenko-free-free": "beam-free-free"}
EXPONENTIAL_FROM = 2.0       # αL above which the s₊ pair is written with exponentials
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


def check_parameters(family, radius_of_gyration, shear_ratio, length):
    """ValueError unless family is a Timoshenko family and r, e, L are positive."""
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
    if kind == "guided":                # the midpoint of a symmetric mode: ψ = 0, no shear
        return [psi, dw - psi]
    return [dpsi, dw - psi]             # free: no moment EIψ', no shear κGA(w' − ψ)


def boundary_matrix(left, beta, rho, e):
    """The 4×4 boundary matrix of a beam with end `left` ('clamped', 'pinned', 'guided',
    'free') at x = 0 and free at x = L = 1, rows scaled to unit max, and the sign factor."""
    w, dw, psi, dpsi, sign = _basis(np.array([0.0, 1.0]), beta, rho, e)
    rows = (_end_rows(left, w[:, 0], dw[:, 0], psi[:, 0], dpsi[:, 0])
            + _end_rows("free", w[:, 1], dw[:, 1], psi[:, 1], dpsi[:, 1]))
    A = np.array(rows)
    return A / np.abs(A).max(axis=1, keepdims=True), sign


def determinant(left, beta, rho, e) -> float:
    """Scaled frequency determinant, continuous in β with a sign change at every root."""
    A, sign = boundary_matrix(left, beta, rho, e)
    return sign * np.linalg.det(A)


def phase(beta, rho, e):
    """L(b + a)/π at wavenumber β (rho = r/L): about the number of modes below it."""
    sp, sm, _ = _roots_s(beta, rho, e)
    return (np.sqrt(-sm) + np.sqrt(np.maximum(-sp, 0.0))) / np.pi


def _sign_changes(left, grid, rho, e, depth=2):
    """Brackets of the determinant's sign changes on `grid`; where |det| has a local
    minimum without one (two roots closer than the grid step), the grid is refined there."""
    det = np.array([determinant(left, bi, rho, e) for bi in grid])
    sign = np.sign(det)
    out = [(grid[i], grid[i + 1]) for i in np.nonzero(sign[:-1] * sign[1:] < 0)[0]]
    if depth:
        mag = np.abs(det)
        dip = np.nonzero((mag[1:-1] < mag[:-2]) & (mag[1:-1] < mag[2:])
                         & (sign[:-2] == sign[1:-1]) & (sign[1:-1] == sign[2:]))[0] + 1
        for i in dip:
            out += _sign_changes(left, np.linspace(grid[i - 1], grid[i + 1], 65), rho, e, depth - 1)
    return out


def _roots(left, count, rho, e):
    """First `count` roots β (L = 1) of the frequency determinant with end `left`."""
    top = float(count) + 4.0
    while True:
        table = np.geomspace(1e-2, np.pi * top + 10.0, 200_000)   # β; phase >= β/π
        phase_ = phase(table, rho, e)
        grid = np.interp(np.arange(phase_[0], min(phase_[-1], top), PHASE_STEP), phase_, table)
        roots = sorted(brentq(lambda z: determinant(left, z, rho, e), lo, hi,
                              xtol=1e-300, rtol=1e-15, maxiter=200)
                       for lo, hi in _sign_changes(left, grid, rho, e))
        roots = [z for z in roots if _is_root(left, z, rho, e)]
        if len(roots) >= count:
            return np.array(roots[:count])
        top *= 2.0                      # about one root per unit phase: rarely needed


def _is_root(left, beta, rho, e):
    """A true root (not a jump of the determinant): the smallest singular value is round-off."""
    A, _ = boundary_matrix(left, beta, rho, e)
    sv = np.linalg.svd(A, compute_uv=False)
    return sv[-1] <= 1e-8 * sv[0]


def _coefficients(left, beta, rho, e):
    A, _ = boundary_matrix(left, beta, rho, e)
    v = np.linalg.svd(A)[2][-1]
    w_end = _basis(np.array([1.0]), beta, rho, e)[0][:, 0] @ v
    return v if w_end >= 0 else -v


@dataclass(frozen=True)
class _Mode:
    """One mode as a solution of a (half-)beam problem: with `symmetry` ±1 the free–free
    beam's symmetric (+1) or antisymmetric (−1) mode, built from its half x ≥ L/2 (a beam of
    length L/2, guided or pinned at the midpoint); None: the whole beam."""
    left: str
    beta: float                         # of the (half-)beam problem, its own length = 1
    rho: float
    coef: np.ndarray
    symmetry: Optional[int] = None


def modes_of(family, count, rho, e) -> list:
    """The first `count` modes (L = 1), ascending. Free–free modes are split by symmetry
    about the midpoint (their spectra cross, and a crossing is no sign change)."""
    if family != "timoshenko-free-free":
        left = LEFT_END[family]
        return [_Mode(left, b, rho, _coefficients(left, b, rho, e))
                for b in _roots(left, count, rho, e)]
    half = [(b, left, sym) for left, sym in (("guided", 1), ("pinned", -1))
            for b in _roots(left, count, 2.0 * rho, e)]
    return [_Mode(left, b, 2.0 * rho, _coefficients(left, b, 2.0 * rho, e), sym)
            for b, left, sym in sorted(half)[:count]]


def full_wavenumber(mode) -> float:
    """β of the whole beam (a half beam's β is half of it: λ is the same, the length half)."""
    return mode.beta if mode.symmetry is None else 2.0 * mode.beta


def _fields(mode, xi, e):
    """w, w', ψ, ψ' of one mode at xi (L = 1), unnormalised."""
    if mode.symmetry is None:
        w, dw, psi, dpsi, _ = _basis(xi, mode.beta, mode.rho, e)
        c = mode.coef
        return c @ w, c @ dw, c @ psi, c @ dpsi
    # x >= L/2 is the half beam's x' = 2x − 1 (its own unit length); the left half is its
    # mirror image: w and ψ' even (odd) for symmetric (antisymmetric) modes, w' and ψ odd (even)
    right = xi >= 0.5
    even = np.where(right, 1.0, float(mode.symmetry))
    odd = np.where(right, 1.0, -float(mode.symmetry))
    w, dw, psi, dpsi, _ = _basis(np.abs(2.0 * xi - 1.0), mode.beta, mode.rho, e)
    c = mode.coef
    return even * (c @ w), odd * 2.0 * (c @ dw), odd * 2.0 * (c @ psi), even * 4.0 * (c @ dpsi)


@dataclass(frozen=True, eq=False)      # compared and hashed by identity, as a closure was
class TimoshenkoFields:
    """(x, derivative) -> w⁽ᵈ⁾(x) (part 0) or ψ⁽ᵈ⁾(x) (part 1), (count, len x); a class,
    not a closure, so that a ModeSet (and a result holding one) pickles."""
    length: float
    modes: tuple
    rho: float
    e: float
    scale: np.ndarray
    part: int

    def __call__(self, x, derivative=0):
        return _fields_at(self.length, self.modes, self.rho, self.e, self.scale, x, derivative)[self.part]


def _fields_at(length, modes, rho, e, scale, x, derivative):
    """(w^(d)(x), ψ^(d)(x)) of the modes, each (count, len x)."""
    xi = np.asarray(x, dtype=float) / length
    out_w = np.empty((len(modes), xi.size))
    out_p = np.empty((len(modes), xi.size))
    for i, mode in enumerate(modes):
        w, dw, psi, dpsi = _fields(mode, xi, e)
        if derivative == 0:
            out_w[i], out_p[i] = w, psi / length
        elif derivative == 1:
            out_w[i], out_p[i] = dw / length, dpsi / length ** 2
        else:   # w'' = ψ' − (ρAω²/κGA) w and ψ'' = −(κGA/EI)(w' − ψ) − ρIω²/EI ψ
            lam = full_wavenumber(mode) ** 4
            wpp = dpsi - lam * e * rho ** 2 * w
            ppp = -(dw - psi) / (e * rho ** 2) - rho ** 2 * lam * psi
            out_w[i], out_p[i] = wpp / length ** 2, ppp / length ** 3
    return scale[:, None] * out_w, scale[:, None] * out_p


def _evaluator(length, modes, rho, e, scale):
    """(w, ψ) evaluators of the modes: (x, derivative) -> (count, len x) each."""
    modes = tuple(modes)
    return tuple(TimoshenkoFields(length, modes, rho, e, scale, part) for part in (0, 1))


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
    check_parameters(family, radius_of_gyration, shear_ratio, length)
    if not isinstance(count, (int, np.integer)) or count < 1:
        raise ValueError(f"count must be a positive integer, got {count!r}")
    rho, e = radius_of_gyration / length, float(shear_ratio)
    modes = modes_of(family, int(count), rho, e)
    beta = np.array([full_wavenumber(m) for m in modes])
    w_raw, psi_raw = _evaluator(length, modes, rho, e, np.ones(len(beta)))
    x, wq = gauss_rule(length, max_wavenumber(beta, rho, e))
    w, psi = w_raw(x), psi_raw(x)
    r2 = radius_of_gyration ** 2
    scale = np.sqrt(length / ((w * w + r2 * psi * psi) @ wq))
    w, psi = scale[:, None] * w, scale[:, None] * psi
    w_eval, psi_eval = _evaluator(length, modes, rho, e, scale)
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
