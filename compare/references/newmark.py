"""Trapezoidal rule (Newmark β = 1/4, γ = 1/2) for M ü + K u = F(γ) b with Hertz contact.

Why this integrator: it is implicit and unconditionally stable, conserves the energy of
the linear system exactly (no numerical damping: unresolved FE modes keep their energy
but cannot grow), and is second order. Per step the only nonlinearity is the scalar Hertz
force on the fixed direction b, so with S = K + (4/Δt²) M factored once,

    u_{n+1} = u* + F_{n+1} S⁻¹b,   γ_{n+1} = γ* − g F_{n+1},   g = bᵀS⁻¹b > 0,

and F_{n+1} = F(γ_{n+1}) (the Hertz law, `fem_impact.contact.hertz.hertz_force`) reduces to
h(γ) = γ + g F(γ) − γ* = 0 (γ* > 0), increasing and convex, solved by Newton from γ = γ*
(monotone convergence).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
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
    lu = splu((k + c0 * m).tocsc())
    w = lu.solve(b)
    g = float(b @ w)
    u = np.zeros(b.size)
    v = model.velocity0.astype(float).copy()
    a = np.zeros(b.size)                    # F = 0 and K u = 0 at t = 0
    times, forces, gammas, energies = [0.0], [0.0], [0.0], [0.5 * v @ (m @ v)]
    for step in range(1, max_steps + 1):
        star_u = lu.solve(m @ (c0 * u + (4.0 / time_step) * v + a))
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
