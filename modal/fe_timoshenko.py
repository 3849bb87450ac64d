"""Finite-element Timoshenko beams (scikit-fem), twins of `modal.timoshenko`.

Element: deflection w in continuous P_(p+1), section rotation ψ in continuous P_p
(ElementLinePp, default p = DEFAULT_DEGREE = 3, i.e. P4/P3), every integral exact
(Gauss order 2(p+1)). Why it does not lock: as r/L → 0 the shear energy
κGA∫(w' − ψ)² forces w' = ψ; here w' (discontinuous P_p) and ψ (continuous P_p) can
match exactly, on the space of C¹ splines of degree p + 1, which approximates every
Euler–Bernoulli shape at the optimal rate. Equal-order P_p/P_p with full integration
cannot (w' is one degree short of ψ) and locks; the reduced-integration cure trades that
for a consistency error. The shear strain is not under-integrated here, so there are no
spurious zero-energy modes. Measured (tests/validation/test_timoshenko.py): the error on a
fixed mesh stays bounded as L/r grows to 10⁴. Frequencies converge at h^(2p) (h⁶ for P4/P3).

Matrices (per unit ρA and EI; a = κGA/EI = 1/(e r²)):

    M = [[∫w w, 0], [0, r² ∫ψ ψ]]                  (consistent, rotary inertia included)
    K = [[a∫w'w', −a∫w'ψ], [−a∫ψ w', ∫ψ'ψ' + a∫ψψ]] = GᵀG,  G = √dx·[ψ'; √a (w' − ψ)]

solved like `modal.fe` (dense/sparse eigensolver, rigid fields projected out, Rayleigh–Ritz
refinement with the factored stiffness).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from skfem import BilinearForm, CellBasis, ElementLinePp
from skfem.helpers import grad

from fem_impact.modal.fe_eigen import lowest_eigenpairs, refine, split_rigid
from fem_impact.modal.fe_eval import PiecewisePolynomial
from fem_impact.modal.fe_mesh import uniform_line
from fem_impact.modal.modeset import Invariants, ModeSet, gauss_rule

DEFAULT_DEGREE = 3            # ψ in P3, w in P4
ELEMENTS_PER_MODE = 6


@BilinearForm
def _product(u, v, w):
    return u * v


@BilinearForm
def _slope_product(u, v, w):
    return grad(u)[0] * grad(v)[0]


@BilinearForm
def _slope_value(u, v, w):
    """∫ u' v (u the deflection basis, v the rotation basis)."""
    return grad(u)[0] * v


def line_bases(mesh, degree):
    """(w basis P_(degree+1), ψ basis P_degree) on a line mesh, quadrature exact for M, K."""
    order = 2 * (degree + 1)
    return (CellBasis(mesh, ElementLinePp(degree + 1), intorder=order),
            CellBasis(mesh, ElementLinePp(degree), intorder=order))


def _factor(bw, bp, a):
    """G (rows: (element, point) for ψ' then for √a(w' − ψ); columns: w DOFs then ψ DOFs)."""
    ne, nq = bw.dx.shape
    root = np.sqrt(bw.dx)
    rows_pts = np.arange(ne * nq).reshape(ne, nq)
    blocks = []
    for basis, shift, values in (
            (bp, bw.N, lambda b: b[0].grad[0] * root),                      # ψ'
            (bw, 0, lambda b: np.sqrt(a) * b[0].grad[0] * root),            # √a w'
            (bp, bw.N, lambda b: -np.sqrt(a) * np.asarray(b[0]) * root)):         # −√a ψ
        r = np.broadcast_to(rows_pts, (basis.Nbfun, ne, nq))
        c = np.broadcast_to(basis.element_dofs[:, :, None], (basis.Nbfun, ne, nq)) + shift
        blocks.append((np.array([values(b) for b in basis.basis]).ravel(), r.ravel(), c.ravel()))
    strain_rows = (blocks[0][1], blocks[1][1] + ne * nq, blocks[2][1] + ne * nq)
    data = np.concatenate([b[0] for b in blocks])
    rows = np.concatenate(strain_rows)
    cols = np.concatenate([b[2] for b in blocks])
    return sp.csr_matrix((data, (rows, cols)), shape=(2 * ne * nq, bw.N + bp.N))


def assemble(bw, bp, r2, a):
    """(M, K) per unit ρA, EI; r2 = r² (m²), a = κGA/EI (1/m²)."""
    mw, mp = _product.assemble(bw), _product.assemble(bp)
    kw, kp = _slope_product.assemble(bw), _slope_product.assemble(bp)
    c = _slope_value.assemble(bw, bp)          # (ψ DOFs, w DOFs): ∫ w_j' ψ_i
    M = sp.bmat([[mw, None], [None, r2 * mp]]).tocsr()
    K = sp.bmat([[a * kw, -a * c.T], [-a * c, kp + a * mp]]).tocsr()
    return M, K


def _held(bw, bp, family):
    if family == "timoshenko-free-free":
        return np.array([], dtype=np.int64)
    at0 = lambda x: np.isclose(x[0], 0.0)
    w0 = np.asarray(bw.get_dofs(at0).all())
    if family == "timoshenko-pinned-free":
        return w0
    return np.concatenate([w0, bw.N + np.asarray(bp.get_dofs(at0).all())])


def rigid_field(bw, bp, w, psi):
    """DOF vector of the field (w(x), ψ = psi constant); L2 projection, exact for the
    polynomials used here (1, x)."""
    return np.concatenate([bw.project(lambda x: w(x[0])), bp.project(lambda x: psi + 0.0 * x[0])])


TRANSLATION = (lambda x: 1.0 + 0.0 * x, 0.0)
ROTATION = (lambda x: x, 1.0)                  # about x = 0: no shear strain


def _rigid(bw, bp, family, length, M):
    """Rigid fields (w, ψ): translation (1, 0); rotation about x0, (x − x0, 1); M-orthonormal."""
    fields = {"timoshenko-free-free": [TRANSLATION, (lambda x: x - 0.5 * length, 1.0)],
              "timoshenko-pinned-free": [ROTATION]}.get(family, [])
    cols = []
    for f, psi in fields:
        r = rigid_field(bw, bp, f, psi)
        for q in cols:
            r = r - q * (q @ (M @ r)) / length
        cols.append(r / np.sqrt(r @ (M @ r) / length))
    return np.array(cols).T.reshape(bw.N + bp.N, len(cols))


def _evaluators(bw, bp, phi, degree):
    return (PiecewisePolynomial(bw, phi[:bw.N], degree + 1, ElementLinePp(degree + 1)),
            PiecewisePolynomial(bp, phi[bw.N:], degree, ElementLinePp(degree)))


def _signs(w_eval, p_eval, reference, r2):
    """±1 per mode making the Timoshenko-mass overlap with the analytic mode positive."""
    x, wq = gauss_rule(reference.length, 4 * reference.wavenumbers[-1])
    overlap = np.einsum("ij,ij->i", w_eval(x) * wq, reference.shape(x)) \
        + r2 * np.einsum("ij,ij->i", p_eval(x) * wq, reference.section_rotation(x))
    return np.where(overlap < 0.0, -1.0, 1.0)


def fe_timoshenko_modes(family: str, count: int, length: float, radius_of_gyration: float,
                        shear_ratio: float, elements=None, degree: int = DEFAULT_DEGREE,
                        solver: str = "auto") -> ModeSet:
    """The first `count` FE modes (P_(degree+1) w / P_degree ψ on a uniform mesh of
    `elements`, default max(32, 6·count)); normalised and sign-aligned like the analytic ones."""
    from fem_impact.modal.timoshenko import check_parameters, timoshenko_modes
    check_parameters(family, radius_of_gyration, shear_ratio, length)
    ne = max(32, ELEMENTS_PER_MODE * count) if elements is None else int(elements)
    bw, bp = line_bases(uniform_line(length, ne), degree)
    r2 = radius_of_gyration ** 2
    a = 1.0 / (shear_ratio * r2)
    M, K = assemble(bw, bp, r2, a)
    G = _factor(bw, bp, a)
    free = np.setdiff1d(np.arange(bw.N + bp.N), _held(bw, bp, family))
    R = _rigid(bw, bp, family, length, M)
    nr = R.shape[1]
    if count > len(free) - nr:
        raise ValueError(f"count = {count} modes asked but {ne} elements support at most "
                         f"{len(free) - nr}: raise elements")
    _, vec = lowest_eigenpairs(K[free][:, free], M[free][:, free], count + nr,
                               shift=length ** -4, solver=solver)
    full = np.zeros((bw.N + bp.N, vec.shape[1]))
    full[free] = vec
    elastic, _ = split_rigid(full, R, M, length)
    lam, phi = refine(elastic, G, M, length)
    reference = timoshenko_modes(family, count, length, radius_of_gyration, shear_ratio)
    phi = phi * _signs(*_evaluators(bw, bp, phi, degree), reference, r2)
    w_eval, p_eval = _evaluators(bw, bp, phi, degree)
    strain = G @ phi
    invariants = Invariants(phi.T @ (M @ rigid_field(bw, bp, *TRANSLATION)),
                            phi.T @ (M @ rigid_field(bw, bp, *ROTATION)),    # ∫x w + r²∫ψ
                            phi.T @ (M @ phi), strain.T @ strain)
    beta = length * np.abs(lam) ** 0.25
    return ModeSet(family, float(length), beta, invariants, w_eval, "fe",
                   f"FE {family}, {count} modes, P{degree + 1}/P{degree} x {ne} elements, "
                   f"L/r = {length / radius_of_gyration:.4g}", rotation=p_eval,
                   radius_of_gyration=float(radius_of_gyration), shear_ratio=float(shear_ratio))
