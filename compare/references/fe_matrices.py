"""Full finite-element matrices of the two reference problems (scikit-fem), no modal truncation.

Each builder returns an `FEModel`: sparse mass and stiffness, the contact load vector b
(generalised force per newton of contact force, so the contact contributes F·b and the
indentation is γ = −bᵀu), the rigid-body mode r of the free (or pinned) body and its mass
rᵀMr, and the initial velocity. Meshes always carry a node at the contact point.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve
from skfem import Basis, BilinearForm, ElementLineHermite, ElementLineP1, ElementLineP2, MeshLine
from skfem.helpers import dot, grad

from fem_impact.compare.references.problems import AxialImpact, PendulumImpact
from fem_impact.modal.fe_assembly import axial_stiffness as _bar_stiffness
from fem_impact.modal.fe_assembly import bending_stiffness as _beam_stiffness
from fem_impact.modal.fe_assembly import mass as _mass

BAR_ELEMENTS = {1: ElementLineP1, 2: ElementLineP2}


@BilinearForm
def _centrifugal(u, v, w):
    return 0.5 * (w.length**2 - w.x[0] ** 2) * dot(grad(u), grad(v))


@dataclass(frozen=True)
class FEModel:
    """Semi-discrete system M ü + K u = F(γ) b,  γ = −bᵀu  (SI units).

    mass, stiffness    sparse (n × n), kg / N/m (kg·m² etc. for rotational DOFs)
    load               b, contact force direction on the DOFs
    rigid_mode         r, the unforced motion of the body (rod translation, beam rotation);
                       zero on the striker DOF
    rigid_mass         rᵀ M r (m₂ in kg, or I_O in kg·m²)
    body_dofs          indices of the elastic body's DOFs (all but the striker)
    contact_dof        the body DOF carrying the contact force
    velocity0          initial velocity (m/s per DOF)
    compliance         inertia-relief compliance of the contact DOF, Σ φ_i(c)²/ω_i²
                       over the elastic modes (m/N): bounds the vibration there by
                       |u_vib(c)| ≤ √(2 E_vib · compliance)
    """

    mass: sp.csr_matrix
    stiffness: sp.csr_matrix
    load: np.ndarray
    rigid_mode: np.ndarray
    rigid_mass: float
    body_dofs: np.ndarray
    contact_dof: int
    velocity0: np.ndarray
    compliance: float

    @cached_property
    def rigid_momentum(self) -> np.ndarray:
        """M r: the rigid coordinate's momentum row, rᵀ M u = (M r) · u (M symmetric), so
        the integrator's checks take a dot product a step, not a sparse product."""
        return self.mass @ self.rigid_mode


def _inertia_relief_compliance(mass, stiffness, rigid, dof):
    """e_cᵀ K⁺ e_c restricted to the elastic modes (those M-orthogonal to `rigid`)."""
    e = np.zeros(mass.shape[0])
    e[dof] = 1.0
    mr = mass @ rigid
    rhs = e - mr * (rigid[dof] / (rigid @ mr))          # self-equilibrated load
    fixed = int(np.argmax(np.abs(rigid)))                # remove the null space
    keep = np.setdiff1d(np.arange(mass.shape[0]), [fixed])
    z = np.zeros_like(e)
    z[keep] = spsolve(stiffness[keep][:, keep].tocsc(), rhs[keep])
    z -= rigid * ((mr @ z) / (rigid @ mr))
    return float(z[dof])


def rod_model(problem: AxialImpact, elements: int, degree: int = 2) -> FEModel:
    """Free–free Lagrange bar (P1 or P2, consistent mass) plus the striker as the last DOF."""
    if degree not in BAR_ELEMENTS:
        raise ValueError(f"degree must be 1 or 2 (Lagrange P1/P2 bar), got {degree}")
    if elements < 1:
        raise ValueError(f"elements must be a positive integer, got {elements}")
    basis = Basis(MeshLine(np.linspace(0.0, problem.length, elements + 1)), BAR_ELEMENTS[degree]())
    rho_a = problem.density * problem.area
    m_rod = rho_a * _mass.assemble(basis)
    k_rod = problem.youngs_modulus * problem.area * _bar_stiffness.assemble(basis)
    n = basis.N
    mass = sp.block_diag([m_rod, sp.csr_matrix([[problem.striker_mass]])], format="csr")
    stiffness = sp.block_diag([k_rod, sp.csr_matrix((1, 1))], format="csr")
    end = int(basis.nodal_dofs[0, np.argmin(basis.mesh.p[0])])
    load = np.zeros(n + 1)
    load[end], load[n] = 1.0, -1.0                       # pushes the rod end, brakes the striker
    rigid = np.zeros(n + 1)
    rigid[:n] = 1.0
    velocity0 = np.zeros(n + 1)
    velocity0[n] = problem.striker_speed
    compliance = _inertia_relief_compliance(m_rod, k_rod, np.ones(n), end)
    return FEModel(mass, stiffness, load, rigid, float(rigid @ (mass @ rigid)),
                   np.arange(n), end, velocity0, compliance)


def beam_model(problem: PendulumImpact, elements: int, spin: float = 0.0) -> FEModel:
    """Pinned Euler–Bernoulli beam (ElementLineHermite), 'u' held at x = 0, slope free.

    The mesh is uniform on [0, L1] and on [L1, L] with element sizes as equal as possible,
    so the contact point is a node; `elements` is the total count.
    spin Ω (rad/s): adds the stiffness of a beam turning steadily at Ω about the pin,
    Ω² [∫ ρA (L² − x²)/2 w'δw' dx − ∫ ρA w δw dx] (centrifugal tension stiffening minus
    transverse centrifugal softening). Zero for the linear reference; a non-zero value
    only probes the size of the geometric terms that linear theory neglects.
    """
    length, l1 = problem.length, problem.contact_position
    if elements < 2:
        raise ValueError(f"elements must be an integer >= 2, got {elements}")
    if l1 == length:                                     # stop at the tip
        inner, nodes = elements, np.linspace(0.0, length, elements + 1)
    else:
        inner = min(max(1, int(round(elements * l1 / length))), elements - 1)
        nodes = np.concatenate([np.linspace(0.0, l1, inner + 1),
                                np.linspace(l1, length, elements - inner + 1)[1:]])
    basis = Basis(MeshLine(nodes), ElementLineHermite())
    m_all = problem.mass_per_length * _mass.assemble(basis)
    k_all = problem.youngs_modulus * problem.second_moment * _beam_stiffness.assemble(basis)
    if spin:
        tension = problem.mass_per_length * _centrifugal.assemble(basis, length=length)
        k_all = k_all + spin**2 * (tension - m_all)
    pin = basis.get_dofs(lambda x: np.isclose(x[0], 0.0)).all(["u"])
    free = np.setdiff1d(np.arange(basis.N), pin)
    index = -np.ones(basis.N, dtype=int)
    index[free] = np.arange(free.size)
    mass = m_all[free][:, free].tocsr()
    stiffness = k_all[free][:, free].tocsr()
    contact = int(index[basis.nodal_dofs[0, inner]])
    load = np.zeros(free.size)
    load[contact] = -1.0                                 # the stop pushes the beam back
    rotation = np.zeros(basis.N)                         # w = x: u dofs = x, u_x dofs = 1
    rotation[basis.nodal_dofs[0]] = nodes
    rotation[basis.nodal_dofs[1]] = 1.0
    rigid = rotation[free]
    compliance = _inertia_relief_compliance(mass, stiffness, rigid, contact)
    return FEModel(mass, stiffness, load, rigid, float(rigid @ (mass @ rigid)),
                   np.arange(free.size), contact, problem.angular_speed * rigid, compliance)
