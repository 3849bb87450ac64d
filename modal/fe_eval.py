"""Evaluate FE fields and their derivatives at arbitrary points of a line mesh.

skfem's `Basis.probes` gives values only; mode sets need slopes and curvatures too.
On every line element an FE field is a polynomial of the element's degree p in the
reference coordinate ξ ∈ [0, 1]. `PiecewisePolynomial` samples each field at p + 1
Chebyshev points per element through skfem's own basis functions (so the polynomials are
exactly those the matrices were assembled with), converts the samples to Chebyshev
coefficients (a well-conditioned (p+1)×(p+1) solve) and evaluates any derivative from them.
For Lagrange bars the second derivative is the piecewise one (0 for P1, constant for P2).
"""

from __future__ import annotations

import numpy as np
from numpy.polynomial import chebyshev as C
from skfem import CellBasis


class PiecewisePolynomial:
    """Fields (DOF vectors, columns of `dofs`) of `basis` as piecewise polynomials."""

    def __init__(self, basis: CellBasis, dofs: np.ndarray, degree: int, element):
        """`element`: a fresh instance of the basis' element type (skfem's ElementLinePp
        caches its basis values by the *number* of points, so reusing the assembly
        basis' instance would return values at the quadrature points)."""
        mesh = basis.mesh
        t = np.cos(np.pi * (np.arange(degree + 1) + 0.5) / (degree + 1))  # on [-1, 1]
        xi = 0.5 * (1.0 + t)
        sampler = CellBasis(mesh, element, quadrature=(xi[None, :], np.ones_like(xi)))
        dofs = np.asarray(dofs, dtype=float).reshape(basis.N, -1)
        samples = sum(dofs[sampler.element_dofs[i]][:, :, None]
                      * np.asarray(sampler.basis[i][0])[:, None, :]
                      for i in range(sampler.Nbfun))            # (element, field, point)
        coef = np.linalg.solve(C.chebvander(t, degree), samples.transpose(2, 0, 1).reshape(
            degree + 1, -1)).reshape(degree + 1, *samples.shape[:2])  # (k, element, field)
        self._coef = [coef, C.chebder(coef, 1, axis=0), C.chebder(coef, 2, axis=0)]
        self._start = mesh.p[0, mesh.t[0]]
        self._size = mesh.p[0, mesh.t[1]] - self._start
        left = np.minimum(self._start, self._start + self._size)
        self._order = np.argsort(left)
        self._edges = left[self._order]

    def __call__(self, x, derivative: int = 0) -> np.ndarray:
        """Values of every field at x: array (field, len(x)); units m^-derivative."""
        x = np.atleast_1d(np.asarray(x, dtype=float))
        slot = np.clip(np.searchsorted(self._edges, x, side="right") - 1, 0, len(self._edges) - 1)
        element = self._order[slot]
        h = self._size[element]
        t = 2.0 * (x - self._start[element]) / h - 1.0
        c = self._coef[derivative][:, element, :]               # (k, point, field)
        if c.shape[0] == 0:
            return np.zeros((self._coef[0].shape[2], len(x)))
        values = C.chebval(t, c.transpose(0, 2, 1), tensor=False)  # (field, point)
        return values * (2.0 / h) ** derivative
