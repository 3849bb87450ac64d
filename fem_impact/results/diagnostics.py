"""Checks over every state of a run: energy balance, momentum drift, frame drift.

States are rows y = [x, ẋ, dissipated] of the reduced coordinates. For a linear scene
(constant mass, linear contact geometry) the energies are quadratic forms in the modal
coordinates of the kernel's form, η = T⁻¹x, evaluated for all states at once:

    E = ½ Σ (η̇ⱼ² + ωⱼ² ηⱼ²) − g·η + Σ_k E_contact(γ_k) + dissipated,   γ_k = γ₀ₖ + β_k·η,

the same energy `rigid_equivalent.energy_balance` computes state by state. A nonlinear scene's
energies and momenta are evaluated on the scene's `Layout` by one loop over the states
(`fem_impact.model.motion.energy_rows`, `momentum_rows`), compiled and cached with the
nonlinear kernel when the run's kernel was compiled.
"""

from __future__ import annotations

import numpy as np

from fem_impact.model import motion
from fem_impact.model.bodies import FlexibleModel
from fem_impact.contact.hertz import hertz_energy
from fem_impact.results.rigid_equivalent import body_momenta, frame_drift_row


def modal_rows(form, X):
    """η for every row of X (states × reduced coordinates)."""
    out = np.empty((X.shape[0], form.n))
    out[:, :form.nr] = X[:, form.r_idx] @ form.phi_r_inv.T
    out[:, form.nr:] = X[:, form.e_idx] / form.e_scale
    return out


def energy_totals(system, form, states, ledger=None, loop_of=None, modal=None):
    """Total energy (J) at every state, and the energy that moves at the first (kinetic +
    strain + contact, without the gravity potential's arbitrary origin). `ledger` =
    (viscous energy, memories) per state, for contact laws other than Hertz; `loop_of`:
    the run's compiled version of a loop over the states (`KernelTrajectory.compiled_loop`),
    if its kernel was compiled; `modal`: (η, η̇) at the same states in `form`'s modes, if
    the run has them (`KernelTrajectory.modal_states`)."""
    states = np.asarray(states)
    n = system.nfree
    with_law = ledger is not None and bool(form.with_memory or form.rate_dependent)
    if not form.linear or with_law:
        memories = ledger[1] if with_law else np.zeros((len(states), len(system.contacts), 1))
        totals = motion.energies_of(system.layout, states, with_law, form.law, form.law_params,
                                    memories, loop=_as_run(motion.energy_rows, loop_of))
        totals += states[:, -1] + (ledger[0] if with_law else 0.0)
        potential0 = motion.gravity_potential(system.layout, system.full(states[0])[0])
        return totals, abs(totals[0] - potential0)
    eta, vel = modal if modal is not None else (modal_rows(form, states[:, :n]),
                                                modal_rows(form, states[:, n:2 * n]))
    mechanical = 0.5 * ((vel * vel).sum(axis=1) + ((eta * form.w) ** 2).sum(axis=1))
    potential = -eta @ form.g_modal
    gamma = form.gamma_offset[None, :] + eta @ form.beta.T
    contact = sum(hertz_energy(gamma[:, k], c.stiffness) for k, c in enumerate(system.contacts))
    totals = mechanical + potential + contact + states[:, -1]
    return totals, abs(totals[0] - potential[0])


def _as_run(loop, loop_of):
    """A loop of `fem_impact.model.motion` over the states, as the run's `loop_of` makes it
    (compiled with the nonlinear kernel, `energy_totals`) or as written."""
    return loop if loop_of is None else loop_of(loop)


def momentum_totals(system, states, loop_of=None):
    """(states, 3): total linear momentum (x, y; kg·m/s) and angular momentum about the
    origin (kg·m²/s) at every state, with the scene's inertia effects (those its equations
    conserve); `loop_of` as in `energy_totals`."""
    return motion.momenta_of(system.layout, np.asarray(states), loop=_as_run(motion.momentum_rows, loop_of))


def frame_drifts(system, states):
    """Largest rigid rotation stored in each body's modal coordinates over the run (rad);
    it is linear in q, so one projection per body covers every state."""
    states = np.asarray(states)
    full = np.tile(system.q_base, (len(states), 1))
    full[:, system.free] = states[:, :system.nfree]
    out = {}
    rows = system.structural("frame_drift_rows", lambda: [frame_drift_row(system, i)
                                                          for i in range(len(system.names))])
    for i, (name, row) in enumerate(zip(system.names, rows)):
        o = system.offsets[i]
        out[name] = 0.0 if row is None else float(np.abs(full[:, o + 3:o + 3 + len(row)] @ row).max())
    return out


def linear_momenta(system, states, axes, loop_of=None):
    """Total linear momentum along `axes` at every state (kg·m/s); `loop_of` as in
    `energy_totals`."""
    states = np.asarray(states)
    n = system.nfree
    if system.constant_mass:
        rows = system.structural("momentum_rows", lambda: _momentum_rows(system))
        return (states[:, n:2 * n] @ rows.T)[:, axes]
    return momentum_totals(system, states, loop_of)[:, axes]


def _momentum_rows(system):
    """(2, reduced coordinates): the total linear momentum is rows @ ẋ (constant mass)."""
    M = system.mass_matrix(system.q_base)
    rows = np.zeros((2, system.nfree))
    for o in system.offsets:
        rows += M[o:o + 2][:, system.free]
    return rows


def _holds_rotation(system, i):
    """A held θ with rotational inertia exerts a reaction torque (point masses have none)."""
    model = system.models[i]
    return "theta" in system.held(i) and (isinstance(model, FlexibleModel) or model.inertia > 0)


def conservation(system, states, loop_of=None):
    """Relative drift of the momenta the scene conserves: no ground, no gravity, and no
    held coordinate along the component (a hold exerts a reaction); `loop_of` as in
    `energy_totals`."""
    if system.effects["gravity"] or any(c.a.body is None or c.b.body is None for c in system.contacts):
        return {}
    held = [set(system.held(i)) for i in range(len(system.models))]
    out = {}
    states = np.asarray(states)
    q0, _ = system.full(states[0])
    body_p = [p for p, *_ in body_momenta(system, q0, system.full(states[0])[1])]
    p_scale = sum(np.linalg.norm(b) for b in body_p)      # Σ|p_b|: nonzero when anything moves
    axes = [j for j, axis in enumerate(("x", "y")) if not any(axis in h for h in held)]
    if axes:
        p = linear_momenta(system, states, axes, loop_of)
        out["linear_momentum_error"] = float(np.abs(p - p[0]).max() / p_scale)
    if not any(h & {"x", "y"} for h in held) and not any(_holds_rotation(system, i) for i in range(len(held))):
        h = momentum_totals(system, states, loop_of)[:, 2]
        reach = max(np.linalg.norm(system.block(i, q0)[:2]) + getattr(m, "length", 0.0)
                    for i, m in enumerate(system.models))
        h_scale = max(abs(h[0]), p_scale * reach)
        if h_scale > 0:
            out["angular_momentum_error"] = float(np.abs(h - h[0]).max() / h_scale)
    return out
