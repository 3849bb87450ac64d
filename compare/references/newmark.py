"""Trapezoidal rule (Newmark β = 1/4, γ = 1/2) for M ü + K u = F(γ) b with Hertz contact.

Why this integrator: it is implicit and unconditionally stable, conserves the energy of
the linear system exactly (no numerical damping: unresolved FE modes keep their energy
but cannot grow), and is second order. Per step the only nonlinearity is the scalar Hertz
force on the fixed direction b, so with S = K + (4/Δt²) M factored once,

    u_{n+1} = u* + F_{n+1} S⁻¹b,   γ_{n+1} = γ* − g F_{n+1},   g = bᵀS⁻¹b > 0,

and F_{n+1} = F(γ_{n+1}) (the Hertz law, `fem_impact.contact.hertz.hertz_force`) reduces to
h(γ) = γ + g F(γ) − γ* = 0 (γ* > 0), increasing and convex, solved by Newton from γ = γ*
(monotone convergence).

S is factored once by banded Cholesky (LAPACK pbtrf, solved by pbtrs) in a reverse
Cuthill–McKee order, which gives FE bars and beams a band of a few DOFs (a P2 bar's own
numbering, vertices then midpoints, has one of n/2); SuperLU serves a wider band. Each
step solves with S once (`_factorised`): a whole reference run takes 0.5–0.6 of its
SuperLU time (`python benchmarks/reference_solve.py`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
import scipy.linalg as sla
from scipy.sparse.csgraph import reverse_cuthill_mckee
from scipy.sparse.linalg import splu

from fem_impact.compare.references.fe_matrices import FEModel
from fem_impact.contact.hertz import hertz_energy, hertz_force, hertz_force_slope


@dataclass(frozen=True)
class StepHistory:
    """Per-step record: times (s), contact force F (N), indentation γ (m), energy (J)."""

    times: np.ndarray
    force: np.ndarray
    indentation: np.ndarray
    energy: np.ndarray
    displacement: np.ndarray     # final state
    velocity: np.ndarray


BANDED_MAX = 64          # widest half-band solved banded: pbtrf's factor costs O(n·band²)


def _factorised(S):
    """x ↦ S⁻¹x for a sparse symmetric positive definite S."""
    S = S.tocsr()
    order = reverse_cuthill_mckee(S, symmetric_mode=True)
    P = S[order][:, order].tocoo()
    upper = P.row <= P.col
    band = int(np.max(P.col[upper] - P.row[upper]))
    if band > BANDED_MAX:
        return splu(S.tocsc()).solve
    stored = np.zeros((band + 1, S.shape[0]))        # LAPACK's upper band: a[i, j] at [band + i − j, j]
    stored[band + P.row[upper] - P.col[upper], P.col[upper]] = P.data[upper]
    factor = sla.cholesky_banded(stored, lower=False, check_finite=False)
    pbtrs = sla.get_lapack_funcs("pbtrs", (factor,))    # without cho_solve_banded's checks: a step's cost
    back = np.empty_like(order)
    back[order] = np.arange(order.size)

    def solve(rhs):
        x, info = pbtrs(factor, rhs[order], lower=0)
        if info != 0:
            raise ValueError(f"LAPACK pbtrs: argument {-info} is invalid")
        return x[back]
    return solve


def _indentation(star, compliance, stiffness):
    """Root γ ∈ [0, γ*] of γ + g F(γ) = γ*, F the Hertz law (Newton from the right)."""
    if star <= 0.0:
        return star
    gamma = star
    for _ in range(60):
        residual = gamma + compliance * float(hertz_force(gamma, stiffness)) - star
        step = residual / (1.0 + compliance * float(hertz_force_slope(gamma, stiffness)))
        gamma -= step
        if step <= 1e-15 * star:
            break
    return max(gamma, 0.0)


def integrate_contact(model: FEModel, stiffness: float, time_step: float,
                      done: Callable[[float, np.ndarray, np.ndarray, float], bool],
                      max_steps: int) -> StepHistory:
    """March from rest (u = 0, v = model.velocity0, γ = 0) until done(t, u, v, F) is true.

    stiffness: Hertz K_h (N/m^1.5); time_step Δt (s). Raises RuntimeError after max_steps.
    """
    m, k, b = model.mass, model.stiffness, model.load
    c0 = 4.0 / time_step**2
    solve = _factorised(k + c0 * m)
    w = solve(b)
    g = float(b @ w)
    u = np.zeros(b.size)
    v = model.velocity0.astype(float).copy()
    a = np.zeros(b.size)                    # F = 0 and K u = 0 at t = 0
    times, forces, gammas, energies = [0.0], [0.0], [0.0], [0.5 * v @ (m @ v)]
    for step in range(1, max_steps + 1):
        star_u = solve(m @ (c0 * u + (4.0 / time_step) * v + a))
        gamma = _indentation(float(-(b @ star_u)), g, stiffness)
        force = float(hertz_force(gamma, stiffness))
        u_new = star_u + force * w
        a_new = c0 * (u_new - u) - (4.0 / time_step) * v - a
        v = v + 0.5 * time_step * (a + a_new)
        u, a = u_new, a_new
        t = step * time_step
        times.append(t)
        forces.append(force)
        gammas.append(gamma)
        energies.append(0.5 * v @ (m @ v) + 0.5 * u @ (k @ u)
                        + float(hertz_energy(gamma, stiffness)))
        if done(t, u, v, force):
            return StepHistory(np.array(times), np.array(forces), np.array(gammas),
                               np.array(energies), u, v)
    raise RuntimeError(f"no separation for good within max_steps = {max_steps} steps "
                       f"(t = {max_steps * time_step:.3e} s)")
