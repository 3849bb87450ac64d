"""The direct FE reference's linear solve (`compare.references.newmark._factorised`)."""

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from fem_impact.compare.references import newmark
from fem_impact.compare.references.fe_matrices import beam_model, rod_model
from fem_impact.compare.references.problems import AxialImpact, PendulumImpact


def _step_matrix(model, time_step):
    return (model.stiffness + 4.0 / time_step ** 2 * model.mass).tocsc()


@pytest.mark.timeout(60)
@pytest.mark.parametrize("model, time_step", [(rod_model(AxialImpact(), 40, 2), 1e-7),
                                              (beam_model(PendulumImpact(), 20, 0.0), 5e-8)])
def test_the_step_matrix_is_solved_banded_in_its_own_order(model, time_step, monkeypatch):
    """A P2 bar's numbering (vertices, then midpoints) puts a coupling n/2 off the
    diagonal, a Hermite beam's 3: reordered (reverse Cuthill–McKee), both are solved by
    banded Cholesky, not SuperLU, and agree with a sparse direct solve to 1e-12 of the
    solution (round-off of a system whose condition is about 4: S = K + 4M/Δt² is
    dominated by its mass term at these steps)."""
    S = _step_matrix(model, time_step)
    monkeypatch.setattr(newmark, "splu", lambda *a: pytest.fail("SuperLU used for a narrow band"))
    solve = newmark._factorised(S)
    rhs = np.random.default_rng(1).standard_normal(S.shape[0])
    exact = spsolve(S, rhs)
    assert np.max(np.abs(solve(rhs) - exact)) <= 1e-12 * np.abs(exact).max()


@pytest.mark.timeout(60)
def test_a_wide_band_is_left_to_superlu():
    """A matrix whose band no ordering narrows (here a dense block wider than
    BANDED_MAX) is factored by SuperLU, with the same solution."""
    n = newmark.BANDED_MAX + 20
    dense = np.random.default_rng(2).standard_normal((n, n))
    S = sp.csc_matrix(dense @ dense.T + n * np.eye(n))
    rhs = np.ones(n)
    solve = newmark._factorised(S)
    assert getattr(solve, "__self__", None).__class__.__name__ == "SuperLU"
    assert np.allclose(solve(rhs), np.linalg.solve(S.toarray(), rhs), rtol=1e-12, atol=0)
