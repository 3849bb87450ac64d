"""The kernel's time loop: collocation steps through contacts, closed-form free flight.

`run_kernel` takes only arrays and numbers (a `Form`, a `Layout` and the initial state), so
the same source runs interpreted (numpy) or compiled by numba (`fem_impact.solvers.kernel.jit`).
It returns the record of every step (`record.Record`), from which any state of the run is
rebuilt exactly (`fem_impact.solvers.kernel.trajectory`).

Steps follow the error estimate of `collocation.error_norm` (order-4 rule, factor in
[0.2, 4], lengths on the ladder of `basis`); a step in which a contact starts or ends, or a
contact law changes branch, is shortened until the switch lies at its end (`events`), so
they are located to round-off. Between contacts a linear scene takes no steps
(`flight.first_contact`); a nonlinear one takes force-free collocation steps no longer than
the flight bounds allow, and checks the same certificate of separation.
"""

from __future__ import annotations

import numpy as np

from fem_impact.solvers.kernel import collocation as col
from fem_impact.solvers.kernel import events as ev
from fem_impact.solvers.kernel import flight
from fem_impact.solvers.kernel.basis import NEXT, ladder, new_cache, slot_for
from fem_impact.solvers.kernel.control import (COUPLED_STEPS, END_FAILED, END_SEPARATED, END_STEPS, END_TIME,
                                       FIRST_STEP, FLIGHT_MIN, UNDERFLOW, accepted, rejected)
from fem_impact.solvers.kernel.linear import contact_zeros, updated_memory, viscous_work
from fem_impact.solvers.kernel.record import add_event, append, new_record, trimmed


def run_kernel(F, L, eta, vel, active, t_end, rtol, max_steps):
    """Integrate a nonlinear scene (linear ones: `linear.run_linear`) from t = 0 until
    separated for good, t_end or max_steps. Returns
    (steps, Record, events (E, 3) [t, k, ±1], end code, end time, η, η̇, modal-damping and
    viscous energy, memories at the end)."""
    N, K = F.n, F.beta.shape[0]
    C = new_cache(N, K)
    R, S = new_record(N, K, F.memory0.shape[1]), 0
    events, ne = np.zeros((16, 3)), 0
    memory = F.memory0.copy()
    damping, viscous = 0.0, 0.0
    t = 0.0
    tol_gamma, tol_rate, tol_energy = rtol * F.speed * F.duration, rtol * F.speed, rtol * F.energy_scale
    h_max = F.coupled_period * COUPLED_STEPS * (rtol / 1e-6) ** 0.25
    tol_force = 1e-12 * F.force_scale
    tols = (tol_force, tol_force * max(np.abs(F.beta).max(), 1e-300))
    h_ref = FIRST_STEP * F.duration
    level, h = 0, h_ref
    u0 = np.zeros(K)
    u_guess = np.zeros((K, 4))
    rest0 = start_rest(F, L, eta, vel, u0)
    rest_guess = np.zeros((4, N))
    for m in range(4):
        rest_guess[m] = rest0
    end_code = END_STEPS
    ever = active.any()
    zeros = np.zeros(K)
    while S < max_steps:
        if t >= t_end:
            end_code = END_TIME
            break
        contact_zeros(F.law, F.law_params, memory, zeros)
        if not active.any():
            # free flight of a nonlinear scene: no longer than the bounds say a contact
            # cannot close (flight.safe_interval), so no brief re-contact is stepped over
            _, g_now, r_now = col.nonlinear_forcing(F, L, eta, vel, u0)
            safe = max(flight.safe_interval(F.w, F.z, F.rigid, F.beta, F.gamma_offset, F.g_modal,
                                            F.gravity_on, eta, vel, g_now - zeros, r_now),
                       FLIGHT_MIN * F.duration)
            if safe < h:
                level, h = ladder(h_ref, safe)
        cached = h < t_end - t
        if not cached:
            h = t_end - t
        s = slot_for(C, F, h, level, cached)
        ok, u, rest, gamma, rate = col.collocate(F, L, C, s, eta, vel, u0, rest0, u_guess, rest_guess,
                                                 active, tols[0], tols[1], memory)
        if not ok:
            level, h = ladder(h_ref, 0.25 * h)
            if h < UNDERFLOW * max(t, F.duration):
                end_code = END_FAILED
                break
            continue
        err = col.error_norm(F, C, s, u, rest, tol_gamma, tol_rate)
        if err <= 1.0:
            e_end, v_end = col.end_state(F, C, s, eta, vel, u, rest)
            err = max(err, col.midpoint_error(F, L, C, s, eta, vel, e_end, v_end, u, rest,
                                              tol_gamma, tol_rate, tol_energy, memory))
        if err > 1.0:
            level, h = rejected(h_ref, h, err, h_max)
            continue
        k_ev, direction, kind = ev.first_switch(F.law, F.law_params, F.with_memory, active, gamma, rate,
                                                memory)
        if k_ev >= 0:
            values = np.empty(4)
            ev.node_switch_values(F.law, F.law_params, kind, k_ev, gamma, rate, memory, values)
            s, u, rest, gamma, rate = ev.shorten(F, L, C, h, eta, vel, u0, rest0, u, rest, active,
                                                 tols, memory, values, k_ev, direction, kind)
        step = C.h[s]
        R, S = append(R, S, t, step, eta, vel, u, rest, active, damping, viscous, memory, gamma)
        eta1, vel1 = col.end_state(F, C, s, eta, vel, u, rest)
        if F.damping_on:
            f = col.forcing(F, rest, u)
            node_vel = col.node_states(F, C, s, eta, vel, f)[1] if F.damping_off.shape[0] else f
            damping += col.dissipated(F, step, eta, vel, f, node_vel)
        if F.rate_dependent:
            viscous += viscous_work(F.law, F.law_params, step, active, gamma, rate, memory)
        eta, vel = eta1, vel1
        if not (np.isfinite(eta).all() and np.isfinite(vel).all()):
            end_code = END_FAILED
            break
        t += step
        if F.with_memory:
            memory = memory.copy()
            updated_memory(F.law, F.law_params, gamma, rate, memory, k_ev if kind == ev.BRANCH else -1)
        u0 = u[:, 3].copy()
        rest0 = rest[3].copy()
        u_guess, rest_guess = u @ NEXT.T, (rest.T @ NEXT.T).T.copy()
        if k_ev >= 0 and kind == ev.CONTACT:
            events, ne = add_event(events, ne, t, k_ev, direction)
            active[k_ev], ever = direction > 0, True
            u0[k_ev] = 0.0
            u_guess[k_ev] = 0.0
            if direction > 0:
                level, h = 0, h_ref
            continue
        if not active.any() and ever:
            contact_zeros(F.law, F.law_params, memory, zeros)
            if flight.separated_for_good(F.w, F.z, F.rigid, F.beta, F.gamma_offset, F.g_modal,
                                         F.gravity_on, eta, vel, zeros):
                end_code = END_SEPARATED
                break
        level, h = accepted(h_ref, h, err, h_max)
    return S, trimmed(R, S), events[:ne], end_code, t, eta, vel, damping, viscous, memory


def start_rest(F, L, eta, vel, u):
    """The forcing other than the contact forces at the start state."""
    f, _, _ = col.nonlinear_forcing(F, L, eta, vel, u)
    return f + u @ F.beta
