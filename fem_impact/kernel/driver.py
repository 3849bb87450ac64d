"""The kernel's time loop: collocation steps through contacts, closed-form free flight.

`run_kernel` takes only arrays and numbers (a `Form`, a `Layout` and the initial state), so
the same source runs interpreted (numpy) or compiled by numba (`fem_impact.kernel.jit`).
It returns the record of every step (`record.Record`), from which any state of the run is
rebuilt exactly (`fem_impact.kernel.trajectory`).

Steps follow the error estimate of `collocation.error_norm` (order-4 rule, factor in
[0.2, 4], lengths on the ladder of `basis`); a step in which a contact starts or ends, or a
contact law changes branch, is shortened until the switch lies at its end (`events`), so
they are located to round-off. Between contacts a linear scene takes no steps
(`flight.first_contact`); a nonlinear one takes force-free collocation steps no longer than
the flight bounds allow, and checks the same certificate of separation.
"""

from __future__ import annotations

import numpy as np

from fem_impact.kernel import collocation as col
from fem_impact.kernel import events as ev
from fem_impact.kernel import flight
from fem_impact.kernel.basis import NEXT, WEIGHTS, ladder, new_cache, slot_for
from fem_impact.kernel.record import add_event, append, new_record, trimmed
from fem_impact.laws import dispatch as laws

END_CONTACT, END_SEPARATED, END_TIME, END_STUCK, END_STEPS, END_FAILED = 1, 2, 3, 4, 5, 6
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 4.0
FIRST_STEP = 1e-3             # of the contact-time scale, at t = 0 and after a contact starts
# A clamped frame makes its highest mode strongly nonlinear (docs/kernel.md §5): steps then
# resolve that mode, h ≤ COUPLED_STEPS·(rtol/1e-6)^¼/ω_c, calibrated so that the error in e
# stays near 0.5 % of rtol as on the other scenes (benchmarks/kernel_speed.py shows it).
COUPLED_STEPS = 6.7
FLIGHT_MIN = 1e-4             # of the contact time: the shortest free-flight step


def run_kernel(F, L, eta, vel, active, t_end, rtol, max_steps):
    """Integrate from t = 0 until separated for good, t_end or max_steps. Returns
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
    while S < max_steps:
        if t >= t_end:
            end_code = END_TIME
            break
        zeros = contact_zeros(F, memory)
        if not active.any() and F.linear:
            if ever and flight.separated_for_good(F, eta, vel, zeros):
                end_code = END_SEPARATED
                break
            kind, t1, e1, v1, k = flight.first_contact(F, eta, vel, t, t_end, FLIGHT_MIN * F.duration, zeros)
            if t1 > t:
                R, S = append(R, S, t, t1 - t, eta, vel, np.zeros((K, 4)), rest_guess, active,
                              damping, viscous, memory, np.zeros((K, 4)))
                damping += col.dissipated(F, t1 - t, eta, vel, rest_guess, rest_guess)
            t, eta, vel = t1, e1, v1
            if kind != 1:
                end_code = END_SEPARATED if kind == 2 else (END_TIME if kind == 3 else END_STUCK)
                break
            events, ne = add_event(events, ne, t, k, 1.0)
            active[k], ever = True, True
            level, h = 0, h_ref
            u_guess[:] = 0.0
            continue
        if not active.any():
            # free flight of a nonlinear scene: no longer than the bounds say a contact
            # cannot close (flight.safe_interval), so no brief re-contact is stepped over
            _, g_now, r_now = col.nonlinear_forcing(F, L, eta, vel, u0)
            safe = max(flight.safe_interval(F, eta, vel, g_now - zeros, r_now), FLIGHT_MIN * F.duration)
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
            if h < 1e-14 * max(t, F.duration):
                end_code = END_FAILED
                break
            continue
        err = col.error_norm(F, C, s, u, rest, F.linear, tol_gamma, tol_rate)
        if not F.linear and err <= 1.0:
            e_end, v_end = col.end_state(F, C, s, eta, vel, u, rest, False)
            err = max(err, col.midpoint_error(F, L, C, s, eta, vel, e_end, v_end, u, rest,
                                              tol_gamma, tol_rate, tol_energy, memory))
        if err > 1.0:
            level, h = ladder(h_ref, min(h * max(MIN_FACTOR, SAFETY * err ** -0.25), h_max))
            continue
        k_ev, direction, kind = ev.first_switch(F, active, gamma, rate, memory)
        if k_ev >= 0:
            values = np.empty(4)
            for i in range(4):
                values[i] = ev.switch_value(F, kind, k_ev, gamma[k_ev, i], rate[k_ev, i], memory)
            s, u, rest, gamma, rate = ev.shorten(F, L, C, h, eta, vel, u0, rest0, u, rest, active,
                                                 tols, memory, values, k_ev, direction, kind)
        step = C.h[s]
        R, S = append(R, S, t, step, eta, vel, u, rest, active, damping, viscous, memory, gamma)
        eta1, vel1 = col.end_state(F, C, s, eta, vel, u, rest, F.linear)
        if F.damping_on:
            f = col.forcing(F, rest, u)
            node_vel = col.node_states(F, C, s, eta, vel, f)[1] if F.damping_off.shape[0] else f
            damping += col.dissipated(F, step, eta, vel, f, node_vel)
        if F.rate_dependent:
            viscous += viscous_work(F, step, active, gamma, rate, memory)
        eta, vel = eta1, vel1
        if not (np.isfinite(eta).all() and np.isfinite(vel).all()):
            end_code = END_FAILED
            break
        t += step
        if F.with_memory:
            memory = updated_memory(F, gamma, rate, memory, k_ev if kind == ev.BRANCH else -1)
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
        if not active.any() and ever and flight.separated_for_good(F, eta, vel, contact_zeros(F, memory)):
            end_code = END_SEPARATED
            break
        level, h = ladder(h_ref, min(h * min(MAX_FACTOR, SAFETY * max(err, 1e-12) ** -0.25), h_max))
    return S, trimmed(R, S), events[:ne], end_code, t, eta, vel, damping, viscous, memory


def start_rest(F, L, eta, vel, u):
    """The forcing other than the contact forces at the start state."""
    if F.linear:
        return F.g_modal.copy()
    f, _, _ = col.nonlinear_forcing(F, L, eta, vel, u)
    return f + u @ F.beta


def contact_zeros(F, memory):
    """Per contact, the indentation at which its force vanishes (m)."""
    out = np.zeros(F.beta.shape[0])
    for k in range(out.shape[0]):
        out[k] = laws.contact_zero(F.law[k], F.law_params[k], memory[k])
    return out


def updated_memory(F, gamma, rate, memory, switched):
    """The laws' memories after a step ending at (γ, γ̇) (column 3); `switched` is the
    contact whose law changed branch there (−1 for none)."""
    out = memory.copy()
    for k in range(memory.shape[0]):
        out[k] = laws.update_memory(F.law[k], F.law_params[k], gamma[k, 3], rate[k, 3], memory[k],
                                    k == switched)
    return out


def viscous_work(F, h, active, gamma, rate, memory):
    """Energy the viscous contact laws took over a step (J), Lobatto quadrature of their
    dissipation rate on the node values (the force and rate are smooth within a step)."""
    total = 0.0
    for k in range(active.shape[0]):
        if not active[k]:
            continue
        for i in range(4):
            _, _, rate_v = laws.power_split(F.law[k], F.law_params[k], gamma[k, i], rate[k, i], memory[k])
            total += h * WEIGHTS[i] * rate_v
    return total
