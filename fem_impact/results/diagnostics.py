"""Checks over every state of a run: energy balance, momentum drift, frame drift.

States are rows y = [x, ẋ, dissipated] of the reduced coordinates. For a linear scene
(constant mass, linear contact geometry) the energies are quadratic forms in the modal
coordinates of the kernel's form, η = T⁻¹x, evaluated for all states at once:

    E = ½ Σ (η̇ⱼ² + ωⱼ² ηⱼ²) − g·η + Σ_k E_contact(γ_k) + dissipated,   γ_k = γ₀ₖ + β_k·η,

the same energy `rigid_equivalent.energy_balance` computes state by state (which nonlinear
scenes use, and which the tests compare this with).
"""

from __future__ import annotations

import numpy as np

from fem_impact.model.bodies import FlexibleModel
from fem_impact.contact.hertz import hertz_energy
from fem_impact.results.rigid_equivalent import (angular_momentum, body_momenta, energy_balance,
                                         frame_drift_row, linear_momentum)


def modal_rows(form, X):
    """η for every row of X (states × reduced coordinates)."""
    out = np.empty((X.shape[0], form.n))
    out[:, :form.nr] = X[:, form.r_idx] @ form.phi_r_inv.T
    out[:, form.nr:] = X[:, form.e_idx] / form.e_scale
    return out


class StateMomenta:
    """`body_momenta` of every state of a run, each evaluated once on first use and shared
    by the energy balance and the momentum totals (the nonlinear scenes' per-state path)."""

    def __init__(self, system, states):
        self.system, self.states, self._rows = system, np.asarray(states), {}

    def at(self, j):
        """`body_momenta` of state j."""
        if j not in self._rows:
            self._rows[j] = body_momenta(self.system, *self.system.full(self.states[j]))
        return self._rows[j]

    @property
    def rows(self):
        return [self.at(j) for j in range(len(self.states))]


def energy_totals(system, form, states, ledger=None, momenta=None):
    """Total energy (J) at every state, and the energy that moves at the first (kinetic +
    strain + contact, without the gravity potential's arbitrary origin). `ledger` =
    (viscous energy, memories) per state, for contact laws other than Hertz; `momenta`:
    the run's `StateMomenta`, if shared."""
    states = np.asarray(states)
    hertz = ledger is None or not form.with_memory and not form.rate_dependent
    if not form.linear or not hertz:
        rows = (momenta or StateMomenta(system, states)).rows
        balances = [energy_balance(system, y, None if hertz else
                                   (form.law, form.law_params, ledger[1][j], ledger[0][j]), rows[j])
                    for j, y in enumerate(states)]
        totals = np.array([b["total"] for b in balances])
        return totals, abs(totals[0] - balances[0]["gravity_potential"])
    n = system.nfree
    eta, vel = modal_rows(form, states[:, :n]), modal_rows(form, states[:, n:2 * n])
    mechanical = 0.5 * ((vel * vel).sum(axis=1) + ((eta * form.w) ** 2).sum(axis=1))
    potential = -eta @ form.g_modal
    gamma = form.gamma_offset[None, :] + eta @ form.beta.T
    contact = sum(hertz_energy(gamma[:, k], c.stiffness) for k, c in enumerate(system.contacts))
    totals = mechanical + potential + contact + states[:, -1]
    return totals, abs(totals[0] - potential[0])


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


def linear_momenta(system, states, axes, momenta=None):
    """Total linear momentum along `axes` at every state (kg·m/s); `momenta` as in
    `energy_totals`."""
    states = np.asarray(states)
    n = system.nfree
    if system.constant_mass:
        rows = system.structural("momentum_rows", lambda: _momentum_rows(system))
        return (states[:, n:2 * n] @ rows.T)[:, axes]
    rows = (momenta or StateMomenta(system, states)).rows
    return np.array([linear_momentum(system, *system.full(y), momenta=m) for y, m in zip(states, rows)])[:, axes]


def _momentum_rows(system):
    """(2, reduced coordinates): the total linear momentum is rows @ ẋ (constant mass)."""
    M = system.mass_matrix(system.q_base)
    rows = np.zeros((2, system.nfree))
    for o in system.offsets:
        rows += M[o:o + 2][:, system.free]
    return rows


def angular_momenta(system, states, momenta=None):
    """Total angular momentum about the origin at every state (kg·m²/s); `momenta` as in
    `energy_totals`."""
    rows = (momenta or StateMomenta(system, states)).rows
    return np.array([angular_momentum(system, *system.full(y), momenta=m) for y, m in zip(states, rows)])


def _holds_rotation(system, i):
    """A held θ with rotational inertia exerts a reaction torque (point masses have none)."""
    model = system.models[i]
    return "theta" in system.held(i) and (isinstance(model, FlexibleModel) or model.inertia > 0)


def conservation(system, states, momenta=None):
    """Relative drift of the momenta the scene conserves: no ground, no gravity, and no
    held coordinate along the component (a hold exerts a reaction); `momenta` as in
    `energy_totals`."""
    if system.effects["gravity"] or any(c.a.body is None or c.b.body is None for c in system.contacts):
        return {}
    held = [set(system.held(i)) for i in range(len(system.models))]
    out = {}
    states = np.asarray(states)
    q0, _ = system.full(states[0])
    body_p = [p for p, *_ in (momenta or StateMomenta(system, states)).at(0)]
    p_scale = sum(np.linalg.norm(b) for b in body_p)      # Σ|p_b|: nonzero when anything moves
    axes = [j for j, axis in enumerate(("x", "y")) if not any(axis in h for h in held)]
    if axes:
        p = linear_momenta(system, states, axes, momenta)
        out["linear_momentum_error"] = float(np.abs(p - p[0]).max() / p_scale)
    if not any(h & {"x", "y"} for h in held) and not any(_holds_rotation(system, i) for i in range(len(held))):
        h = angular_momenta(system, states, momenta)
        reach = max(np.linalg.norm(system.block(i, q0)[:2]) + getattr(m, "length", 0.0)
                    for i, m in enumerate(system.models))
        h_scale = max(abs(h[0]), p_scale * reach)
        if h_scale > 0:
            out["angular_momentum_error"] = float(np.abs(h - h[0]).max() / h_scale)
    return out
