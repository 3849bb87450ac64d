"""Analytic mode families of uniform bars and Euler–Bernoulli beams.

Every shape is written as

    φ(x) = N · [a cos z + b sin z + c e^(z-β) + d e^(-z)],   z = β x / L,

with the hyperbolic parts expressed through decaying exponentials, so nothing overflows
and nothing cancels for hundreds of modes (the textbook cosh/sinh forms lose all digits
past η ≈ 20 and overflow past η ≈ 710; docs/model.md §5). N enforces the normalisation of
`modal.modeset`: (1/L)∫φ_iφ_j dx = δ_ij.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from fem_impact.modal.modeset import Invariants, ModeSet, check_length_family, family_kind

NEWTON_ITERATIONS = 60


def _roots(residual, slope, guesses, halfwidth):
    """Roots near each guess by Newton's method, vectorised over the modes; steps are kept
    within ±halfwidth of the guess (each root is isolated there: the residuals below are
    cos z ± sech z and sin z − cos z tanh z, whose roots lie within 1 of the guesses)."""
    z = np.array(guesses, dtype=float)
    for _ in range(NEWTON_ITERATIONS):
        step = residual(z) / slope(z)
        z = np.clip(z - step, guesses - halfwidth, guesses + halfwidth)
        if np.all(np.abs(step) <= 1e-15 * z):
            break
    return z


def _sech(z):
    return np.exp(-z) * 2.0 / (1.0 + np.exp(-2.0 * z))


def wavenumbers(family: str, count: int) -> np.ndarray:
    """Dimensionless roots β_i of the family's frequency equation (first `count`)."""
    i = np.arange(1, count + 1)
    if family == "bar-free-free":
        return i * np.pi
    if family == "bar-clamped-free":
        return (2 * i - 1) * np.pi / 2
    if family == "beam-cantilever":   # cos η cosh η = -1  as  cos η + sech η = 0
        return _roots(lambda z: np.cos(z) + _sech(z),
                      lambda z: -np.sin(z) - _sech(z) * np.tanh(z), (2 * i - 1) * np.pi / 2, 1.0)
    if family == "beam-free-free":    # cos η cosh η = 1  as  cos η - sech η = 0
        return _roots(lambda z: np.cos(z) - _sech(z),
                      lambda z: -np.sin(z) + _sech(z) * np.tanh(z), (2 * i + 1) * np.pi / 2, 1.0)
    if family == "beam-pinned-free":  # tan μ = tanh μ  as  sin μ - cos μ tanh μ = 0
        return _roots(lambda z: np.sin(z) - np.cos(z) * np.tanh(z),
                      lambda z: np.cos(z) + np.sin(z) * np.tanh(z) - np.cos(z) * _sech(z) ** 2,
                      (4 * i + 1) * np.pi / 4, 0.7)
    family_kind(family)  # raises the standard message
    raise AssertionError(family)


def _coefficients(family: str, beta: np.ndarray):
    """(a, b, c, d) of the stable representation, one entry per mode."""
    one = np.ones_like(beta)
    zero = np.zeros_like(beta)
    if family == "bar-free-free":
        return one, zero, zero, zero
    if family == "bar-clamped-free":
        return zero, one, zero, zero
    s, co, q = np.sin(beta), np.cos(beta), np.exp(-beta)
    if family == "beam-cantilever":
        # cosh z - cos z - σ(sinh z - sin z), σ = (cosh η + cos η)/(sinh η + sin η)
        den = 1.0 - q * q + 2.0 * s * q
        sigma = (1.0 + q * q + 2.0 * co * q) / den
        return -one, sigma, (s - co - q) / den, 0.5 * (1.0 + sigma)
    if family == "beam-free-free":
        # cosh z + cos z - σ(sinh z + sin z), σ = (cosh η - cos η)/(sinh η - sin η)
        den = 1.0 - q * q - 2.0 * s * q
        sigma = (1.0 + q * q - 2.0 * co * q) / den
        return one, -sigma, (co - s - q) / den, 0.5 * (1.0 + sigma)
    if family == "beam-pinned-free":
        # sin z + (sin μ / sinh μ) sinh z
        den = 1.0 - q * q
        return zero, one, s / den, -s * q / den
    raise AssertionError(family)


@dataclass(frozen=True, eq=False)      # compared and hashed by identity, as a closure was
class AnalyticShapes:
    """The modes' shapes φᵢ⁽ᵈ⁾(x) (count, len x) in the stable representation; a class, not
    a closure, so that a ModeSet (and a result holding one) pickles."""
    family: str
    length: float
    beta: np.ndarray
    scale: np.ndarray
    coefficients: tuple = field(init=False, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "coefficients", _coefficients(self.family, self.beta))

    def __call__(self, x, derivative=0):
        beta, length = self.beta, self.length
        a, b, c, d = self.coefficients
        z = np.outer(beta, np.asarray(x, dtype=float) / length)
        cz, sz = np.cos(z), np.sin(z)
        ep, em = np.exp(z - beta[:, None]), np.exp(-z)
        # d/dz: cos -> -sin, sin -> cos, e^(z-β) -> itself, e^(-z) -> -itself
        trig = [(a, b), (b, -a), (-a, -b)][derivative]
        sign = (-1.0) ** derivative
        val = (trig[0][:, None] * cz + trig[1][:, None] * sz
               + c[:, None] * ep + sign * d[:, None] * em)
        return (self.scale * (beta / length) ** derivative)[:, None] * val


def _integrals(family, beta):
    """Closed-form ∫₀^β g, ∫₀^β z g and ∫₀^β g² of g = a cos z + b sin z + c e^(z−β) + d e^(−z)
    (the raw shape in z = βx/L). Free families are orthogonal to the rigid translations, so
    their ∫g is exactly zero; free and articulated beams also to the rotation (∫z g = 0).
    (An axial mode's ∫z g is its axial first moment, not a rotation: it stays.)"""
    a, b, c, d = _coefficients(family, beta)
    s, co, q = np.sin(beta), np.cos(beta), np.exp(-beta)
    s2 = np.sin(2 * beta)
    j1 = a * s + b * (1 - co) + (c + d) * (1 - q)
    jx = a * (beta * s + co - 1) + b * (s - beta * co) + c * (beta - 1 + q) + d * (1 - (beta + 1) * q)
    j2 = (a * a * (beta / 2 + s2 / 4) + b * b * (beta / 2 - s2 / 4) + a * b * s * s
          + (c * c + d * d) * (1 - q * q) / 2 + 2 * c * d * beta * q
          + a * c * (co + s - q) + a * d * (q * (s - co) + 1)
          + b * c * (s - co + q) + b * d * (1 - q * (s + co)))
    if family in ("bar-free-free", "beam-free-free"):
        j1 = np.zeros_like(beta)
    if family in ("beam-free-free", "beam-pinned-free"):
        jx = np.zeros_like(beta)
    return j1, jx, j2


def analytic_invariants(family: str, beta: np.ndarray, length: float):
    """(Invariants, scale) in closed form, O(n): the shape scale N making (1/L)∫φ² = 1,
    ∫φ = N (L/β) ∫g, ∫xφ = N (L/β)² ∫zg, and, the modes being orthogonal eigenfunctions,
    ∫φᵢφⱼ = L δᵢⱼ and ∫φᵢ⁽ᵖ⁾φⱼ⁽ᵖ⁾ = L (βᵢ/L)^(2p) δᵢⱼ (p = 1 bars, 2 beams)."""
    j1, jx, j2 = _integrals(family, beta)
    scale = np.sqrt(beta / j2)
    p = 1 if family_kind(family) == "axial" else 2
    n = beta.shape[0]
    invariants = Invariants(
        integral=scale * (length / beta) * j1,
        first_moment=scale * (length / beta) ** 2 * jx,
        gram=length * np.eye(n),
        stiffness_gram=np.diag(length * (beta / length) ** (2 * p)),
    )
    return invariants, scale


def analytic_modes(family: str, count: int, length: float) -> ModeSet:
    """The first `count` elastic modes of `family` for a body of `length` m.

    Families: 'bar-free-free' (cos), 'bar-clamped-free' (sin), 'beam-pinned-free'
    (articulated–free), 'beam-cantilever' (clamped–free), 'beam-free-free'.
    The same arguments give the same (read-only) mode set: a sweep that varies anything but
    the body's modes builds them once.
    """
    check_length_family(family, "analytic_modes")
    if not isinstance(count, (int, np.integer)) or count < 1:
        raise ValueError(f"count must be a positive integer, got {count!r}")
    if not length > 0:
        raise ValueError(f"length must be positive (m), got {length!r}")
    return _analytic_modes(family, int(count), float(length))


@functools.lru_cache(maxsize=64)
def _analytic_modes(family: str, count: int, length: float) -> ModeSet:
    beta = wavenumbers(family, int(count))
    invariants, scale = analytic_invariants(family, beta, float(length))
    evaluate = AnalyticShapes(family, float(length), beta, scale)
    for array in (beta, *vars(invariants).values()):
        array.flags.writeable = False                 # shared by every caller of the cache
    return ModeSet(family, float(length), beta, invariants, evaluate, "analytic",
                   f"analytic {family}, {count} modes")
