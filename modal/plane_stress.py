"""Plane-stress bodies from a 2D mesh: FE matrices, modes in the floating frame, invariants.

A body of in-plane extent 0 ≤ x ≤ L (x = 0 the clamp, the pin or the struck end, as in
`modal.modeset`) and constant out-of-plane thickness t (m) is meshed in the (x, y) plane
with its mid-line (the frame's x axis) through the centre of mass: a generated rectangle
[0, L] × [−h/2, h/2] (`rectangle`), or a meshio file (`read_plane_mesh`) shifted in y so
that its area centroid lies on y = 0 (then the first moment c₀ = (∫ρt x dA, 0), which
`fem_impact.model.equations` assumes).

Elements: biquadratic Lagrange quads (ElementQuad2, 9 nodes) on quad meshes, quadratic
triangles (ElementTriP2) on triangle meshes, both as vector elements; quadratic fields
bend without the shear locking of bilinear quads, and the consistent mass integrates
quadratic rigid fields exactly (so the rigid invariants are exact, docs/plane-stress.md).

Plane-stress law: σ = D ε with the 2D Lamé constants λ* = 2λμ/(λ + 2μ) = Eν/(1 − ν²) and μ.

Modes (`frame_modes`): the lowest elastic eigenpairs of K φ = ω² M φ with the attachment's
constraints, by `modal.fe_eigen.lowest_eigenpairs` (shift-invert ARPACK from a seeded v0
above 600 DOFs, so runs are deterministic), the rigid fields projected out and one
Rayleigh–Ritz step, so ΦᵀMΦ = m·I and ΦᵀKΦ = diag(m ω²) to round-off. Normalisation as
in `modal.modeset`: every mode's modal mass equals the body mass m (dimensionless modes).

Attachments (the frame conventions of the 1D families):
    "free-free"    no constraint; the 3 rigid fields (translations, rotation) removed, so
                   S̄ = m_θf = 0 (the free bar's convention: origin at x = 0, free–free modes)
    "pinned-free"  the mean displacement of the end face x = 0 held in x and y (a pin
                   bearing: the section turns and warps freely); the rotation about the
                   frame origin (0, 0) removed
    "cantilever"   the whole end face x = 0 held (a clamp; holding one point of a 2D
                   continuum leaves the rotation about it free)

Symmetric modes only (`assemble(..., mirrored=True)` on the half mesh y ≥ 0): the modes
symmetric about the mid-line, u_x(x, −y) = u_x(x, y), u_y(x, −y) = −u_y(x, y), are those of
the half body with u_y = 0 on y = 0 and twice its thickness. A load on the mid-line along x
(the axial impact) moves no other mode, so they are the whole response at a fraction of
the cost. On the full body their y-odd invariants vanish: c₀_y = S̄_y = m_θf = G = 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.linalg as sla
from skfem import Basis, BilinearForm, ElementQuad2, ElementTriP2, ElementVector, MeshQuad, asm
from skfem.helpers import dot
from skfem.models.elasticity import linear_elasticity

from fem_impact.modal.fe_eigen import lowest_eigenpairs
from fem_impact.modal.plane_mesh import TOL as _TOL
from fem_impact.modal.plane_mesh import read_plane_mesh, rectangle, vertex_cells  # noqa: F401 (the body's meshes)

ATTACHMENTS = ("free-free", "pinned-free", "cantilever")
RIGID_LEFT = {"free-free": 3, "pinned-free": 1, "cantilever": 0}
# The attachment each 1D family's frame stands for (so a scene keeps its family).
FAMILY_ATTACHMENT = {"bar-free-free": "free-free", "beam-free-free": "free-free",
                     "beam-pinned-free": "pinned-free", "beam-cantilever": "cantilever",
                     "bar-clamped-free": "cantilever"}


@BilinearForm
def _mass_form(u, v, w):
    return dot(u, v)


@dataclass(frozen=True)
class PlaneStressBody:
    """FE discretisation of a plane-stress body: sparse mass (kg) and stiffness (N/m) of
    the vector field, and the dof indices of its x and y components at each dof location."""
    mesh: object
    basis: object
    mass_matrix: object             # ρ t ∫ NᵀN dA
    stiffness_matrix: object        # t ∫ Bᵀ D B dA
    thickness: float                # m
    density: float                  # kg/m³
    youngs_modulus: float           # Pa
    poisson_ratio: float
    ix: np.ndarray                  # x-component dof of each dof location
    iy: np.ndarray                  # y-component dof of the same location
    mirrored: bool = False          # the half y ≥ 0 standing for the whole (symmetric modes)

    @property
    def locations(self) -> np.ndarray:
        """(2, nloc) positions of the dof locations in the frame (m)."""
        return self.basis.doflocs[:, self.ix]

    @property
    def length(self) -> float:
        return float(self.mesh.p[0].max())

    @cached_property
    def fields(self):
        """Dof vectors of e_x, e_y, the position x̄ = (x, y) and J x̄ = (−y, x)."""
        n = self.basis.N
        ex, ey, pos = np.zeros(n), np.zeros(n), np.zeros(n)
        ex[self.ix], ey[self.iy] = 1.0, 1.0
        x, y = self.locations
        pos[self.ix], pos[self.iy] = x, y
        return ex, ey, pos, self.turn(pos)

    def turn(self, v):
        """J v dof-wise (J the 90° rotation): exact, the field is nodal and J constant."""
        out = np.empty_like(v)
        out[self.ix], out[self.iy] = -v[self.iy], v[self.ix]
        return out

    @cached_property
    def boundary_locations(self) -> np.ndarray:
        """Indices (into `locations`) of the dof locations on the mesh boundary."""
        dofs = self.basis.get_dofs(self.mesh.boundary_facets()).flatten()
        return np.nonzero(np.isin(self.ix, dofs))[0]


def assemble(mesh, density: float, thickness: float, youngs_modulus: float,
             poisson_ratio: float, mirrored: bool = False) -> PlaneStressBody:
    """Mass and stiffness of the body on `mesh` (SI units); `mirrored`: `mesh` is the half
    y ≥ 0 of the body and M, K those of the whole body on symmetric fields (2t)."""
    if mirrored and mesh.p[1].min() < -_TOL * np.ptp(mesh.p[0]):
        raise ValueError("a mirrored body is meshed on its half y >= 0")
    thickness = 2.0 * thickness if mirrored else thickness
    quad = isinstance(mesh, MeshQuad)
    basis = Basis(mesh, ElementVector(ElementQuad2() if quad else ElementTriP2()))
    mu = youngs_modulus / (2.0 * (1.0 + poisson_ratio))
    lam_plane = youngs_modulus * poisson_ratio / (1.0 - poisson_ratio ** 2)   # 2λμ/(λ+2μ)
    K = thickness * asm(linear_elasticity(lam_plane, mu), basis)
    M = density * thickness * asm(_mass_form, basis)
    ix, iy = basis.split_indices()
    if not np.allclose(basis.doflocs[:, ix], basis.doflocs[:, iy]):
        raise RuntimeError("vector element's x and y dofs are not at the same locations")
    return PlaneStressBody(mesh, basis, M.tocsr(), K.tocsr(), float(thickness), float(density),
                           float(youngs_modulus), float(poisson_ratio), ix, iy, bool(mirrored))


@dataclass(frozen=True)
class PlaneStressModes:
    """The elastic modes of a plane-stress body in its frame."""
    body: PlaneStressBody
    attachment: str
    phi: np.ndarray                 # (ndof, n) dimensionless, ΦᵀMΦ = m I
    omega: np.ndarray               # (n,) rad/s, ascending
    held_dofs: np.ndarray           # constrained dofs

    @property
    def count(self) -> int:
        return self.phi.shape[1]

    def shape(self, location: int) -> np.ndarray:
        """S at dof location `location`: (2, n) displacement per modal coordinate."""
        return np.vstack([self.phi[self.body.ix[location]], self.phi[self.body.iy[location]]])

    def displacements(self, q) -> np.ndarray:
        """(2, nloc) displacement field of modal coordinates q at every dof location (m)."""
        u = self.phi @ q
        return np.vstack([u[self.body.ix], u[self.body.iy]])


def constraint_basis(body: PlaneStressBody, attachment: str):
    """Sparse T (ndof, nfree): the fields the attachment allows are u = T v (module docstring).

    Held dofs are dropped. The pin holds the mean displacement of the end face x = 0 (two
    linear constraints b·u = 0, `face_mean`), each solved for the dof of the face's
    mid-line point: a pinned single node of a 2D continuum would have a logarithmically
    infinite compliance, like a point force (docs/plane-stress.md)."""
    from scipy.sparse import csc_matrix
    if attachment not in ATTACHMENTS:
        raise ValueError(f"attachment must be one of {', '.join(ATTACHMENTS)}, got {attachment!r}")
    n = body.basis.N
    x, y = body.locations
    held = body.iy[np.abs(y) <= _TOL * body.length] if body.mirrored else np.zeros(0, np.int64)
    rows = np.zeros((0, n))
    if attachment == "cantilever":
        face = np.nonzero(np.abs(x) <= _TOL * body.length)[0]
        held = np.unique(np.concatenate([body.ix[face], body.iy[face], held]))
    elif attachment == "pinned-free":
        if body.mirrored:
            raise ValueError("a pinned body turns: its modes are not all symmetric; "
                             "give the whole body (no symmetric modes)")
        k = contact_location(body, 0.0, (-1.0, 0.0))
        rows = face_mean(body, k, (-1.0, 0.0), 2.0 * float(np.ptp(body.mesh.p[1])))
        held = np.array([body.ix[k], body.iy[k]])      # eliminated: solved from the means
    keep = np.setdiff1d(np.arange(n), held)
    i, j, v = list(keep), list(range(keep.size)), [1.0] * keep.size
    for r, dof in zip(rows, held[:rows.shape[0]]):
        cols = np.nonzero(r[keep])[0]
        i += [dof] * cols.size
        j += list(cols)
        v += list(-r[keep][cols] / r[dof])
    return csc_matrix((v, (i, j)), shape=(n, keep.size))


def held_dofs(T) -> np.ndarray:
    """Dofs a constraint basis T fixes at zero (the clamp's face, a mirror's symmetry plane)."""
    return np.nonzero(np.asarray(abs(T).sum(axis=1)).ravel() == 0)[0]


def nearest_location(body: PlaneStressBody, point, boundary: bool = False) -> int:
    """Index of the dof location nearest `point` (m), among the boundary ones if asked."""
    candidates = body.boundary_locations if boundary else np.arange(body.ix.shape[0])
    d = np.hypot(*(body.locations[:, candidates] - np.asarray(point, float)[:, None]))
    return int(candidates[np.argmin(d)])


def contact_location(body: PlaneStressBody, x: float, outward) -> int:
    """The boundary dof location where a contact at material x, facing `outward` (a unit
    vector in the frame), touches: the mid-line end point (x, 0) for a contact along the
    body's axis, else the face point at x on the side `outward` points to."""
    outward = np.asarray(outward, float)
    if abs(outward[0]) >= abs(outward[1]):
        return nearest_location(body, (x, 0.0), boundary=True)
    xs, ys = body.locations[:, body.boundary_locations]
    near = np.abs(xs - x) <= np.abs(xs - x).min() + _TOL * body.length
    side = ys[near].max() if outward[1] > 0 else ys[near].min()
    return nearest_location(body, (x, side), boundary=True)


def face_mean(body: PlaneStressBody, location: int, outward, width: float):
    """(2, ndof) rows b with b·u = the mean of u over the boundary around dof location
    `location`: the facets facing `outward` (unit vector) whose midpoints lie within
    width/2 of it (m). A contact force spread evenly over that patch does its work through
    this mean, so it is the contact's S = bΦ. None when no facet qualifies (width below
    the facets: the force acts at the node).

    Why: a point force on a 2D continuum has a logarithmically infinite compliance, so a
    modal point contact never converges in the mode count; the 1D theories spread it over
    the section (plane sections), which the end face's mean reproduces."""
    from skfem import FacetBasis, LinearForm
    facets = body.mesh.boundary_facets()
    ends = body.mesh.p[:, body.mesh.facets[:, facets]]           # (2, 2, nf)
    mid = ends.mean(axis=1)
    tangent = ends[:, 1] - ends[:, 0]
    normal = np.vstack([tangent[1], -tangent[0]]) / np.hypot(*tangent)
    centroid = body.mesh.p[:, body.mesh.t].mean(axis=1)          # (2, ncell)
    inward = centroid[:, body.mesh.f2t[0, facets]] - mid
    normal *= -np.sign(np.einsum("ij,ij->j", normal, inward))    # outward
    point = body.locations[:, location]
    patch = (np.hypot(*(mid - point[:, None])) <= 0.5 * width * (1 + 1e-9)) \
        & (np.asarray(outward, float) @ normal > 0.5)
    if not patch.any():
        return None
    fb = FacetBasis(body.mesh, body.basis.elem, facets=facets[patch])
    bx = asm(LinearForm(lambda v, w: v[0]), fb)
    by = asm(LinearForm(lambda v, w: v[1]), fb)
    return np.vstack([bx, by]) / float(np.hypot(*tangent[:, patch]).sum())


def rigid_fields(body: PlaneStressBody, attachment: str) -> np.ndarray:
    """M-orthonormal ((1/m) RᵀMR = I) rigid fields the attachment leaves free (ndof, r)."""
    ex, ey, pos, jpos = body.fields
    M = body.mass_matrix
    if attachment == "cantilever":
        return np.zeros((M.shape[0], 0))
    if attachment == "pinned-free":
        R = jpos[:, None]                    # rotation about the pin (0, 0)
    elif body.mirrored:
        R = ex[:, None]                      # the y translation and the rotation are odd
    else:
        R = np.column_stack([ex, ey, jpos])
    # Gram–Schmidt in the M inner product (the rotation loses its translation part)
    mass = float(ex @ M @ ex)
    out = []
    for v in R.T:
        for r in out:
            v = v - r * (r @ M @ v) / mass
        out.append(v * np.sqrt(mass / (v @ M @ v)))
    return np.column_stack(out)


def frame_modes(body: PlaneStressBody, count: int, attachment: str) -> PlaneStressModes:
    """The `count` lowest elastic modes in the attachment's frame (module docstring)."""
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
        raise ValueError(f"count must be a positive whole number, got {count!r}")
    T = constraint_basis(body, attachment)
    nr = 1 if body.mirrored and attachment == "free-free" else RIGID_LEFT[attachment]
    if count + nr > T.shape[1] - 1:
        raise ValueError(f"{count} modes need a finer mesh: it has {T.shape[1]} free DOFs")
    M, K = body.mass_matrix, body.stiffness_matrix
    Mf, Kf = (T.T @ M @ T).tocsr(), (T.T @ K @ T).tocsr()
    # shift-invert point well below the first elastic eigenvalue: a tenth of the slender
    # free beam's (4.73/L)⁴ E h²/(12 ρ), h the mesh's height
    L, h = body.length, float(np.ptp(body.mesh.p[1]))
    shift = 0.1 * (4.73 / L) ** 4 * body.youngs_modulus * h * h / (12.0 * body.density)
    _, vec = lowest_eigenpairs(Kf, Mf, count + nr, shift)
    V = T @ vec
    R = rigid_fields(body, attachment)
    mass = float(body.fields[0] @ M @ body.fields[0])
    W = V - R @ (R.T @ (M @ V)) / mass
    # keep the `count` directions with the most M-norm left (the rigid ones are gone)
    gram = W.T @ (M @ W)
    w, U = np.linalg.eigh(0.5 * (gram + gram.T))
    B = W @ (U[:, ::-1][:, :count] / np.sqrt(w[::-1][:count]))
    A, Mb = B.T @ (K @ B), B.T @ (M @ B)
    lam, Y = sla.eigh(0.5 * (A + A.T), 0.5 * (Mb + Mb.T))
    phi = B @ Y
    phi *= np.sqrt(mass / np.einsum("ij,ij->j", phi, M @ phi))
    big = np.argmax(np.abs(phi), axis=0)               # deterministic sign: largest entry > 0
    phi *= np.sign(phi[big, np.arange(count)])
    return PlaneStressModes(body, attachment, phi, np.sqrt(np.clip(lam, 0.0, None)),
                            held_dofs(T))


@dataclass(frozen=True)
class FrameInvariants:
    """What the floating-frame equations need of a plane-stress body (SI units):

    mass            m = ∫ρt dA                                  kg
    first_moment    c₀ = ∫ρt x̄ dA  (2,), c₀_y = 0 by centring    kg·m
    inertia_origin  I_O = ∫ρt x̄·x̄ dA about the frame origin     kg·m²
    sbar            S̄ = ∫ρt S dA  (2, n)                        kg
    s_x             ∫ρt x̄ᵀS dA  (n,)                            kg·m
    m_theta_f       ∫ρt (J x̄)ᵀS dA = ∫ρt (x S_y − y S_x) dA      kg·m
    m_diag, k_diag  diag ΦᵀMΦ (kg), diag ΦᵀKΦ (N/m)
    gyro            G = ∫ρt SᵀJS dA  (n, n), antisymmetric, (0, 0) unless asked
    """
    mass: float
    first_moment: np.ndarray
    inertia_origin: float
    sbar: np.ndarray
    s_x: np.ndarray
    m_theta_f: np.ndarray
    m_diag: np.ndarray
    k_diag: np.ndarray
    gyro: np.ndarray


def frame_invariants(modes: PlaneStressModes, gyroscopic: bool) -> FrameInvariants:
    """The invariants from the FE matrices; G only when `gyroscopic` (a turning body)."""
    body, phi = modes.body, modes.phi
    M = body.mass_matrix
    ex, ey, pos, jpos = body.fields
    Mphi = M @ phi
    mass = float(ex @ M @ ex)
    odd = 0.0 if body.mirrored else 1.0      # y-odd integrals of a mirrored body vanish
    gyro = odd * (phi.T @ (M @ body.turn(phi))) if gyroscopic else np.zeros((0, 0))
    return FrameInvariants(
        mass, np.array([ex @ M @ pos, odd * (ey @ M @ pos)]), float(pos @ M @ pos),
        np.vstack([ex @ Mphi, odd * (ey @ Mphi)]), pos @ Mphi, odd * (jpos @ Mphi),
        np.einsum("ij,ij->j", phi, Mphi), np.einsum("ij,ij->j", phi, body.stiffness_matrix @ phi),
        0.5 * (gyro - gyro.T) if gyroscopic else gyro)
