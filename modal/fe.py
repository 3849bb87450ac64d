"""Finite-element mode sets (scikit-fem), twins of the analytic families.

`fe_modes(family, count, length, element=None, elements=None, mesh=None)` returns a
`ModeSet` (source 'fe') with the interface of `analytic_modes`: shapes and their first
two derivatives at any 0 <= x <= L, dimensionless wavenumbers (bar β = L·√λ for unit EA
and ρA, beam β = L·λ^(1/4) for unit EI and ρA), and invariants from the FE matrices:

    integral = Φᵀ M 1,  first_moment = Φᵀ M x,  gram = Φᵀ M Φ,  stiffness_gram = Φᵀ K Φ

with "1", "x" the FE interpolants and K = GᵀG used in factored form (`modal.fe_assembly`).
Elastic modes are normalised exactly like the analytic ones, (1/L) ΦᵀMΦ = I, and
sign-aligned to them (∫ φ_fe φ_an dx > 0). Rigid-body modes (bar free-free: 1; beam
free-free: 2; beam pinned-free: 1, the rotation about the pin) are separated by
projecting out the known rigid fields and are returned by `fe_rigid_modes`.

Defaults: element P2 for bars, hermite for beams; a uniform mesh of
`default_elements` = max(64, 24·count) elements. The asymptotic relative frequency
error of both elements is (βh/L)⁴/1440 (measured/estimate 0.99-1.00 from mode 3 up), so
the highest of `count` modes stays near 2e-7 whatever the count. Measured with 30 modes
(720 elements): max relative frequency error 2.04e-7 / 1.90e-7 (bar free-free /
clamped-free), 2.10e-7 / 1.90e-7 / 2.17e-7 (beam pinned-free / cantilever / free-free);
~0.3-0.4 s each. For reference, 480 P2 elements give 1.03e-6 on bar mode 30 and 160
Hermite elements 8.4e-7..1.25e-6 on beam mode 10 (frequency; wavenumbers half that).
With `mass='blended'` (a higher-order mass matrix, `modal.fe_assembly`) the same meshes
give at most 7.6e-10 (bars, 30 modes) and 2.4e-9 (beams, 10 modes), rates h⁶.

Eigen solver by size (`modal.fe_eigen`): dense `scipy.linalg.eigh` up to 600 free DOFs,
sparse `eigsh` shift-invert above. Round-off floor: plain eigh/eigsh eigenvalues carry an
absolute error ~ε·λ_max, λ_max ∝ N⁴ for beams; on the Hermite cantilever that is a
relative frequency error on mode 1 of ~1e-5 (dense) / 6e-8 (sparse) at 160 elements,
1e-3 / 1e-5 at 640 and 1e-2 / 2e-4 at 1280. After the Rayleigh–Ritz step with the
factored stiffness (`modal.fe_eigen.refine`) the observed floor of the relative frequency
error is ~1e-14 for P2 bars (to 2048 elements) and ~1e-11 for Hermite beams (scatter
1e-12..2e-10, to 2048 elements). Dense eigenvectors degrade past ~1000 elements (refined
error 4e-9 at 1280), one more reason 'auto' switches to the sparse solver at 600 DOFs.

Rigid-body fields are interpolated exactly (Hermite: nodal u = f, u_x = f'): an L2
projection would put ~ε·N² noise on the DOFs and give the rotation field x a spurious
curvature energy 1e-4 of the first elastic one at 2048 elements.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fem_impact.modal.analytic import analytic_modes
from fem_impact.modal.fe_assembly import (assemble, constant, element_degree, held_dofs, interpolant,
                               linear, make_basis, make_element, normalise_element,
                               normalise_mass, rigid_count, rigid_fields, strain_factor,
                               strain_order)
from fem_impact.modal.fe_eigen import lowest_eigenpairs, refine, split_rigid
from fem_impact.modal.fe_eval import PiecewisePolynomial
from fem_impact.modal.fe_mesh import graded_line, read_line_mesh, uniform_line  # noqa: F401 (re-export)
from fem_impact.modal.modeset import Invariants, ModeSet, check_length_family, gauss_rule

ELEMENTS_PER_MODE = 24
MIN_ELEMENTS = 64
# CPU seconds of `fe_solution` (one BLAS thread, this project's 2-core machine), default
# meshes: bar-free-free 60/120/240/480 modes 0.17/0.73/4.5/36 s, beam-cantilever 60/120/240
# 0.13/0.67/4.9 s: the sparse eigen-solve and the dense Rayleigh–Ritz step grow as
# DOFs·k² (ARPACK's basis of ~2k vectors of length DOFs, k = count + rigid modes); and
# 10 modes on 200 000 P2 elements 7.9 s, assembly growing as the elements.
SECONDS_PER_DOF_MODE2 = 6.8e-9
SECONDS_PER_ELEMENT = 4e-5


def default_elements(element: str, count: int) -> int:
    """Default number of uniform elements for `count` modes (see module docstring); the
    same for every element type."""
    return max(MIN_ELEMENTS, ELEMENTS_PER_MODE * int(count))


def estimated_seconds(family: str, count: int, element=None, elements=None, mesh=None) -> float:
    """CPU seconds `fe_solution` will take, from the counts alone (calibration above;
    within a factor ~1.3 of the measured times from 120 modes up). With a mesh file the
    element count is unknown until it is read: the estimate then counts the fewest DOFs
    that support `count` modes, a lower bound."""
    name = normalise_element(element, family)
    k = _check_count(count) + rigid_count(family)
    if mesh is not None:
        return SECONDS_PER_DOF_MODE2 * k ** 3
    ne = default_elements(name, count) if elements is None else int(elements)
    dofs = ne * (2 if name == "hermite" else element_degree(name))
    return SECONDS_PER_ELEMENT * ne + SECONDS_PER_DOF_MODE2 * dofs * k * k


@dataclass(frozen=True)
class FESolution:
    """Everything an FE mode computation produced; `elastic` is what `fe_modes` returns."""

    elastic: ModeSet
    rigid: ModeSet
    element: str
    mass: str                        # mass matrix, one of modal.fe_assembly.MASS_MATRICES
    elements: int
    dofs: int
    eigenvalues: np.ndarray          # refined elastic λ (unit coefficients), 1/m^(2p)
    raw_eigenvalues: np.ndarray      # λ straight from eigh/eigsh, rigid ones included
    rigid_residual: float            # rigid fields outside the lowest eigenvectors (M-norm)
    rigid_eigenvalue_ratio: float    # max (1/L)∫(r^(p))² / λ_1: rigid fields' Rayleigh quotients


def _check_count(count) -> int:
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
        raise ValueError(f"count must be a positive integer (number of elastic modes), "
                         f"got {count!r}")
    return int(count)


def _mesh_for(length, element, count, elements, mesh):
    if mesh is not None and elements is not None:
        raise ValueError("give either elements (a uniform mesh) or mesh (a file or a "
                         "MeshLine), not both")
    if mesh is None:
        return uniform_line(length, default_elements(element, count) if elements is None
                            else elements)
    if hasattr(mesh, "p") and hasattr(mesh, "t"):
        if mesh.p.shape[0] != 1:
            raise ValueError("mesh must be a 1D line mesh (skfem MeshLine); got a "
                             f"{mesh.p.shape[0]}-D mesh")
        x = mesh.p[0]
        if abs(x.min()) > 1e-9 * length or abs(x.max() - length) > 1e-9 * length:
            raise ValueError(f"mesh spans {x.min():g}..{x.max():g} m but the body length is "
                             f"{length:g} m: mesh the body on 0 <= x <= length")
        return mesh
    return read_line_mesh(mesh, length)


def _aligned(evaluator, family, count, length):
    """Signs making ∫ φ_fe φ_an dx > 0 for each mode."""
    reference = analytic_modes(family, count, length)
    x, w = gauss_rule(length, reference.wavenumbers[-1])
    overlap = (evaluator(x, 0) * w) @ reference.shape(x).T
    return np.where(np.diag(overlap) < 0.0, -1.0, 1.0)


def _mode_set(family, length, beta, phi, basis, name, M, G, source, description):
    degree = element_degree(name)
    one = interpolant(basis, *constant)
    xs = interpolant(basis, *linear)
    strain = G @ phi
    invariants = Invariants(
        integral=phi.T @ (M @ one),
        first_moment=phi.T @ (M @ xs),
        gram=phi.T @ (M @ phi),
        stiffness_gram=strain.T @ strain,
    )
    evaluator = PiecewisePolynomial(basis, phi, degree, make_element(name))
    return ModeSet(family, float(length), np.asarray(beta, dtype=float), invariants,
                   evaluator, source, description)


def fe_solution(family: str, count: int, length: float, element=None, elements=None,
                mesh=None, *, mass=None, solver: str = "auto") -> FESolution:
    """Solve the FE eigenproblem of `family`; see `fe_modes` for the arguments.

    solver: 'auto' (dense up to modal.fe_eigen.DENSE_MAX_DOFS free DOFs), 'dense', 'sparse'.
    """
    check_length_family(family, "fe_modes")
    count = _check_count(count)
    if isinstance(length, bool) or not np.isscalar(length) or not float(length) > 0:
        raise ValueError(f"length must be a positive number (m), got {length!r}")
    length = float(length)
    name = normalise_element(element, family)
    mass = normalise_mass(mass)
    line = _mesh_for(length, name, count, elements, mesh)
    basis = make_basis(line, name)
    M, K = assemble(basis, family, mass)
    p = strain_order(family)
    G = strain_factor(basis, p)
    free = basis.complement_dofs(held_dofs(basis, family))
    nr = rigid_count(family)
    supported = len(free) - nr
    if count > supported:
        raise ValueError(
            f"count = {count} modes asked but the mesh supports at most {supported} elastic "
            f"modes of {family!r} with element {name!r} on {line.t.shape[1]} elements: raise "
            f"elements (or use a finer mesh), or lower count")
    lam_raw, vec = lowest_eigenpairs(K[free][:, free], M[free][:, free], count + nr,
                                     shift=length ** (-2 * p), solver=solver)
    full = np.zeros((basis.N, vec.shape[1]))
    full[free] = vec
    R = rigid_fields(basis, family, length, M)
    elastic, residual = split_rigid(full, R, M, length)
    lam, phi = refine(elastic, G, M, length)
    beta = length * np.abs(lam) ** (1.0 / (2 * p))
    degree = element_degree(name)
    signs = _aligned(PiecewisePolynomial(basis, phi, degree, make_element(name)), family,
                     count, length)
    phi = phi * signs
    ne = line.t.shape[1]
    space = (f"{name} x {ne} elements" + ("" if mass == "consistent" else f", {mass} mass")
             + (f" ({mesh})" if isinstance(mesh, str) else ""))
    modes = _mode_set(family, length, beta, phi, basis, name, M, G, "fe",
                      f"FE {family}, {count} modes, {space}")
    rigid = _mode_set(family, length, np.zeros(nr), R, basis, name, M, G, "fe-rigid",
                      f"FE rigid-body modes of {family}, {space}")
    strain_r = G @ R
    ratio = (float(np.max(np.sum(strain_r ** 2, axis=0)) / length / lam[0]) if nr else 0.0)
    return FESolution(modes, rigid, name, mass, ne, basis.N, lam, lam_raw, residual, ratio)


def fe_modes(family: str, count: int, length: float, element=None, elements=None,
             mesh=None, *, mass=None, solver: str = "auto") -> ModeSet:
    """The first `count` elastic FE modes of `family` for a body of `length` m.

    family   'bar-free-free', 'bar-clamped-free', 'beam-pinned-free', 'beam-cantilever',
             'beam-free-free' (clamp/pin at x = 0).
    element  bars: 'P1', 'P2' (default), 'P3'..'P8'; beams: 'hermite' (default).
    elements number of uniform elements (default: see `default_elements`).
    mesh     instead of elements: a meshio-readable 1-D line mesh file (path, or a name
             under meshes/), or a skfem MeshLine (e.g. from `graded_line`).
    mass     'consistent' (default) or 'blended', a higher-order mass matrix
             (`modal.fe_assembly`).
    """
    return fe_solution(family, count, length, element, elements, mesh, mass=mass,
                       solver=solver).elastic


def fe_rigid_modes(family: str, length: float, element=None, elements=None,
                   mesh=None, *, mass=None) -> ModeSet:
    """Rigid-body modes of `family` (possibly none) on the same FE space, as a ModeSet
    normalised like the elastic ones, wavenumbers 0."""
    return fe_solution(family, 1, length, element, elements, mesh, mass=mass).rigid
