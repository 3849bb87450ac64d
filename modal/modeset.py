"""The mode-set type shared by analytic and finite-element families.

Normalisation (every family, analytic or FE): each elastic mode φ_i is dimensionless and
scaled so that

    (1/L) ∫₀ᴸ φ_i(x) φ_j(x) dx = δ_ij ,

i.e. the modal mass of every mode equals the body mass, ρA ∫ φ_i² dx = m. Signs follow
each analytic family's closed form; FE modes are sign-aligned to it.

Coordinates: x is the material coordinate along the body axis, 0 ≤ x ≤ L (m), measured
from the end where the floating frame has its origin (the clamp, the pin, or the struck
end of a free body).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

AXIAL_FAMILIES = ("bar-free-free", "bar-clamped-free")
BENDING_FAMILIES = ("beam-pinned-free", "beam-cantilever", "beam-free-free")
FAMILIES = AXIAL_FAMILIES + BENDING_FAMILIES                 # set by the length alone
# Timoshenko beams (modal.timoshenko, modal.fe_timoshenko) also need r = √(I/A) and E/(κG)
TIMOSHENKO_FAMILIES = ("timoshenko-pinned-free", "timoshenko-cantilever", "timoshenko-free-free")
ALL_FAMILIES = FAMILIES + TIMOSHENKO_FAMILIES
MASS_MATRICES = ("consistent", "blended")       # FE mass matrices (fe_assembly)


def family_kind(family: str) -> str:
    """'axial' for bar families, 'bending' for beam families; ValueError otherwise."""
    if family in AXIAL_FAMILIES:
        return "axial"
    if family in BENDING_FAMILIES or family in TIMOSHENKO_FAMILIES:
        return "bending"
    raise ValueError(f"unknown mode family {family!r}: use one of {', '.join(ALL_FAMILIES)}")


def check_length_family(family: str, function: str) -> None:
    """ValueError unless `family` is set by the length alone (not a Timoshenko family)."""
    if family in TIMOSHENKO_FAMILIES:
        raise ValueError(f"{family!r} needs the radius of gyration and E/(κG): use "
                         f"modal.timoshenko.timoshenko_modes or modal.fe_timoshenko."
                         f"fe_timoshenko_modes, not {function}")
    family_kind(family)


@dataclass(frozen=True)
class Invariants:
    """Geometric inertia and stiffness invariants of a mode set, per unit ρA and EA/EI.

    Multiply by the mass per length ρA (kg/m) for inertia, by EA or EI for stiffness.

    integral        ∫ φ_i dx                 (m)      -> m_Rf = ρA · integral
    first_moment    ∫ x φ_i dx               (m²)     -> m_θf = ρA · first_moment
    gram            ∫ φ_i φ_j dx             (m)      -> M_ff = ρA · gram
    stiffness_gram  ∫ φ_i^(p) φ_j^(p) dx     (m^(1-2p)), p = 1 axial, 2 bending
                                                      -> K_ff = EA or EI · stiffness_gram
    """

    integral: np.ndarray
    first_moment: np.ndarray
    gram: np.ndarray
    stiffness_gram: np.ndarray


@dataclass(frozen=True)
class ModeSet:
    """Elastic modes of one slender body (axial or bending), analytic or FE.

    wavenumbers: dimensionless roots β_i. Natural frequencies follow from
    ω_i = (β_i/L)·√(EA/ρA) for bars and ω_i = (β_i/L)²·√(EI/ρA) for beams (Euler–Bernoulli
    and Timoshenko alike).

    Timoshenko families (`modal.timoshenko`) also carry the section rotation ψ (`rotation`,
    1/m), the radius of gyration r = √(I/A) (m) and e = E/(κG); their normalisation is that
    of the Timoshenko mass, (1/L)∫(φ_iφ_j + r²ψ_iψ_j) dx = δ_ij.
    """

    family: str
    length: float
    wavenumbers: np.ndarray
    invariants: Invariants
    evaluator: Callable[[np.ndarray, int], np.ndarray] = field(repr=False)
    source: str = "analytic"
    description: str = ""
    rotation: Optional[Callable[[np.ndarray, int], np.ndarray]] = field(default=None, repr=False)
    radius_of_gyration: Optional[float] = None     # m, Timoshenko families only
    shear_ratio: Optional[float] = None            # E/(κG), Timoshenko families only

    @property
    def count(self) -> int:
        return len(self.wavenumbers)

    @property
    def kind(self) -> str:
        return family_kind(self.family)

    @property
    def stiffness_order(self) -> int:
        """Derivative order p of the strain energy: 1 for bars (EA u'²), 2 for beams."""
        return 1 if self.kind == "axial" else 2

    def shape(self, x, derivative: int = 0) -> np.ndarray:
        """φ_i^(derivative)(x), array of shape (count, len(x)); units m^-derivative."""
        x = np.atleast_1d(np.asarray(x, dtype=float))
        if derivative not in (0, 1, 2):
            raise ValueError(f"derivative must be 0, 1 or 2, got {derivative}")
        tol = 1e-12 * self.length
        if np.any(x < -tol) or np.any(x > self.length + tol):
            raise ValueError(
                f"x must lie on the body, 0 <= x <= {self.length} m; got {x.min()}..{x.max()}"
            )
        return self.evaluator(np.clip(x, 0.0, self.length), derivative)

    @property
    def theory(self) -> str:
        """'bar', 'euler-bernoulli' or 'timoshenko': the beam theory of the family."""
        if self.family in TIMOSHENKO_FAMILIES:
            return "timoshenko"
        return "bar" if self.kind == "axial" else "euler-bernoulli"

    def section_rotation(self, x, derivative: int = 0) -> np.ndarray:
        """ψ_i^(derivative)(x) of a Timoshenko set, (count, len(x)), 1/m^(1+derivative)."""
        if self.rotation is None:
            raise ValueError(f"{self.family!r} has no independent section rotation "
                             "(only Timoshenko families do)")
        x = np.atleast_1d(np.asarray(x, dtype=float))
        self.shape(x[:1])                           # the same range check as the shape
        return self.rotation(np.clip(x, 0.0, self.length), derivative)

    def natural_frequencies(self, rigidity: float, mass_per_length: float) -> np.ndarray:
        """ω_i in rad/s, with rigidity EA (N) for bars or EI (N·m²) for beams, ρA in kg/m."""
        k = self.wavenumbers / self.length
        return k ** self.stiffness_order * np.sqrt(rigidity / mass_per_length)

    def truncated(self, count: int) -> "ModeSet":
        """The first `count` modes of this set."""
        if not 1 <= count <= self.count:
            raise ValueError(f"count must be between 1 and {self.count}, got {count}")
        inv = self.invariants
        sub = Invariants(
            inv.integral[:count],
            inv.first_moment[:count],
            inv.gram[:count, :count],
            inv.stiffness_gram[:count, :count],
        )
        rot = self.rotation
        return ModeSet(
            self.family, self.length, self.wavenumbers[:count], sub,
            FirstFields(self.evaluator, count), self.source, self.description,
            None if rot is None else FirstFields(rot, count),
            self.radius_of_gyration, self.shear_ratio,
        )


@dataclass(frozen=True, eq=False)      # compared and hashed by identity, as a closure was
class FirstFields:
    """The first `count` fields of an evaluator (a truncated ModeSet's); a class, not a
    closure, so that the ModeSet pickles."""
    parent: Callable
    count: int

    def __call__(self, x, derivative=0):
        return self.parent(x, derivative)[:self.count]


def gauss_rule(length: float, max_wavenumber: float, points_per_panel: int = 12):
    """Composite Gauss–Legendre points and weights on [0, L].

    Panels are half of the shortest half-wavelength π/β, so products of two modes
    (and their boundary layers e^(-βx/L)) are integrated to round-off.
    """
    panels = max(16, int(np.ceil(2.0 * max_wavenumber / np.pi)))
    xi, wi = np.polynomial.legendre.leggauss(points_per_panel)
    edges = np.linspace(0.0, length, panels + 1)
    half = 0.5 * np.diff(edges)
    mid = 0.5 * (edges[1:] + edges[:-1])
    x = (mid[:, None] + half[:, None] * xi[None, :]).ravel()
    w = (half[:, None] * wi[None, :]).ravel()
    return x, w


def invariants_by_quadrature(evaluator, length: float, max_wavenumber: float, order: int):
    """Invariants from a shape evaluator by composite Gauss quadrature (see gauss_rule)."""
    x, w = gauss_rule(length, max_wavenumber)
    phi = evaluator(x, 0)
    dphi = evaluator(x, order) if order else phi
    gram, stiff = (phi * w) @ phi.T, (dphi * w) @ dphi.T
    return Invariants(
        integral=phi @ w,
        first_moment=phi @ (w * x),
        gram=0.5 * (gram + gram.T),          # exactly symmetric, as a mass matrix must be
        stiffness_gram=0.5 * (stiff + stiff.T),
    )
