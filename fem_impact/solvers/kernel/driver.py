"""The nonlinear time loop: collocation steps through contacts and free flight.

`run_kernel` integrates a scene whose bodies turn (linear scenes: `linear.run_linear`). It
takes plain arrays and numbers (the Form's, `nonlinear_arguments`), the scene's `Layout`
(the equations of `fem_impact.model.motion`) and the initial state, and returns the record of
every step as packed rows (`record.row_layout`, plus each step's rest forcing), from which
any state of the run is rebuilt exactly (`fem_impact.solvers.kernel.trajectory`).

Shaped like the linear core: every work array allocated once per run, scalar loops or
single array expressions over modes and contacts, nothing allocated per step but the
record's rare growth, a few small arrays of the fixed point and the equations' own
(`motion.accelerations`). numba compiles it in about a minute of CPU, most of it for the
equations, which every level of the loop above them compiles again (docs/kernel.md §6,
`fem_impact.solvers.kernel.jit`); where numba is absent the same source runs interpreted.

Steps follow the error estimate of `collocation.error_norm` and `midpoint_error` (order-4
rule, factor in [0.2, 4], lengths on the ladder of `basis`); a step in which a contact
starts or ends, or a contact law changes branch, is shortened until the switch lies at its
end (`shorten`), so switches are located to round-off. Between contacts the loop takes
force-free collocation steps no longer than the flight bounds allow (`flight.safe_interval`)
and checks the certificate of separation for good at their ends.
"""

from __future__ import annotations

import numpy as np

from fem_impact.model.equations import matmul
from fem_impact.solvers.kernel import collocation as col
from fem_impact.solvers.kernel import control as ctl
from fem_impact.solvers.kernel import events as ev
from fem_impact.solvers.kernel import flight
from fem_impact.solvers.kernel.basis import NEXT, POINTS, SLOTS, fill, ladder
from fem_impact.solvers.kernel.linear import (NO_LEVEL, UNCACHED, all_finite, any_active, contact_zeros,
                                              slot_cache, updated_memory, viscous_work)
from fem_impact.solvers.kernel.oscillators import GAUSS_S, new_work
from fem_impact.solvers.kernel.record import add_event, copy_into, grow, record_row, row_width


def run_kernel(w, z, rigid, beta, gamma_offset, g_modal, gravity_on, damping_on, law, law_params,
               memory0, with_memory, rate_dependent, speed, duration, force_scale, nr, r_idx, e_idx,
               phi_r_t, phi_r_inv_t, e_scale, energy_scale, damping_off, L, eta, vel, u_start, active,
               ever, t_end, rtol, max_steps, h_start):
    """Integrate a nonlinear scene from (η, η̇) and the contacts `active` at t = 0 until
    separated for good, t_end (s) or max_steps. The first 16 arguments are those of
    `linear.run_linear`; then the modal transform (nr, r_idx, e_idx, phi_r_t, phi_r_inv_t,
    e_scale: the Form's, its dense blocks transposed, `nonlinear_arguments`), the energy
    scale (J), the off-diagonal modal damping (nr, nr or empty) and the Layout L. A run may continue one before it (`relinearised`): `u_start` are the contact
    forces at the start (N), `ever` whether a contact has been active, `h_start` the first
    step's proposed length (s; 0 for the default, a thousandth of the contact time), and the
    memories start at memory0. Returns (steps, record rows, rest rows (steps, 4·modes),
    events (E, 3) [t, k, ±1], E, end code, end time, η, η̇, modal-damping and viscous energy
    (J), memories at the end, the next step's proposed length (s))."""
    # the loop itself is `integrate`: numba compiles a function once per calling context
    # (the entry's compile flags differ from those of the functions it calls), so nothing
    # the loop calls is compiled twice when the entry only calls the loop
    return integrate(w, z, rigid, beta, gamma_offset, g_modal, gravity_on, damping_on, law, law_params,
                     memory0, with_memory, rate_dependent, speed, duration, force_scale, nr, r_idx, e_idx,
                     phi_r_t, phi_r_inv_t, e_scale, energy_scale, damping_off, L, eta, vel, u_start, active,
                     ever, t_end, rtol, max_steps, h_start)


def integrate(w, z, rigid, beta, gamma_offset, g_modal, gravity_on, damping_on, law, law_params,
              memory0, with_memory, rate_dependent, speed, duration, force_scale, nr, r_idx, e_idx,
              phi_r_t, phi_r_inv_t, e_scale, energy_scale, damping_off, L, eta, vel, u_start, active,
              ever, t_end, rtol, max_steps, h_start):
    """`run_kernel`'s loop."""
    N, K, M = w.shape[0], beta.shape[0], memory0.shape[1]
    eta, vel, active = eta.copy(), vel.copy(), active.copy()
    # the per-length cache (docs/kernel.md §2): slot j mod (SLOTS − 1), UNCACHED for events
    (levels, lengths, RL, RLV, A, B, RE, REV, RQ, RQV, H, HV, H0, HV0, G, GV, HE, HEV, HER,
     g_end, gv_end) = slot_cache(N, K)
    D, V, work = np.empty((5, POINTS.shape[0], N)), np.empty((5, POINTS.shape[0], N)), new_work()
    D8, V8 = np.empty((4, GAUSS_S.shape[0], 1)), np.empty((4, GAUSS_S.shape[0], 1))
    # the step's unknowns (node forces u, rest forcing), its results and their scratch
    u, u_guess, u_best = np.zeros((K, 4)), np.zeros((K, 4)), np.zeros((K, 4))
    rest, rest_guess, rest_best = np.zeros((4, N)), np.zeros((4, N)), np.zeros((4, N))
    gamma, rate = np.zeros((K, 4)), np.zeros((K, 4))
    gamma_best, rate_best = np.zeros((K, 4)), np.zeros((K, 4))
    u0, rest0, f_step = np.zeros(K), np.zeros(N), np.zeros((4, N))
    nodes, past = np.zeros((3, 5, N)), np.zeros((2, col.ANDERSON_DEPTH + 1, 3 * N))
    fx, kvec, phys = np.zeros(N), np.zeros((3, K)), np.zeros((2, L.free.shape[0]))
    no_contact = np.zeros(K, dtype=np.bool_)
    J, scratch, sel = np.empty((3 * K, 3 * K)), np.empty((4, 3 * K)), np.empty(3 * K, dtype=np.int64)
    eta1, vel1, modal_coef = np.empty(N), np.empty(N), np.zeros((4, N))
    zeros, gaps, values = np.zeros(K), np.zeros(K), np.empty(4)
    memory = memory0.copy()
    rows = np.zeros((64, row_width(N, K, M)))       # the record, one row per step (`row_layout`)
    rest_rows = np.zeros((64, 4 * N))
    events, ne = np.zeros((16, 3)), 0
    S = 0
    damping, viscous, t = 0.0, 0.0, 0.0
    tol_gamma, tol_rate, tol_energy = rtol * speed * duration, rtol * speed, rtol * energy_scale
    tol_force = 1e-12 * force_scale
    beta_max = 1e-300
    for k in range(K):
        for j in range(N):
            beta_max = max(beta_max, abs(beta[k, j]))
    tol_rest = tol_force * beta_max
    h_ref = ctl.FIRST_STEP * duration
    level, h = 0, h_ref
    if h_start > 0.0:
        level, h = ladder(h_ref, h_start)
    # the rest forcing at the start, the guess of every node
    copy_into(u_start, u0)
    col.nonlinear_forcing(w, z, nr, r_idx, e_idx, phi_r_t, phi_r_inv_t, e_scale, L, eta, vel, u0, rest0,
                          kvec[1], kvec[2], phys, no_contact)
    for k in range(K):
        for j in range(N):
            rest0[j] += u0[k] * beta[k, j]
    for i in range(4):
        copy_into(rest0, rest_guess[i])
        for k in range(K):
            u_guess[k, i] = u0[k]
    end_code = ctl.END_STEPS
    ever = ever or any_active(active)
    while S < max_steps:
        if t >= t_end:
            end_code = ctl.END_TIME
            break
        contact_zeros(law, law_params, memory, zeros)
        if not any_active(active):
            # free flight: no longer than the bounds say a contact cannot close
            # (flight.safe_interval), so no brief re-contact is stepped over
            col.nonlinear_forcing(w, z, nr, r_idx, e_idx, phi_r_t, phi_r_inv_t, e_scale, L, eta, vel, u0,
                                  fx, gaps, kvec[2], phys, no_contact)
            for k in range(K):
                gaps[k] -= zeros[k]
            safe = max(flight.safe_interval(w, z, rigid, beta, gamma_offset, g_modal, gravity_on, eta,
                                            vel, gaps, kvec[2]), ctl.FLIGHT_MIN * duration)
            if safe < h:
                level, h = ladder(h_ref, safe)
        cached = h < t_end - t
        if not cached:
            h = t_end - t
        s = UNCACHED
        if cached:
            s = level % (SLOTS - 1)
        if not cached or levels[s] != level:
            fill(w, z, rigid, beta, g_modal, h, RL[s], RLV[s], A[s], B[s], RE[s], REV[s], RQ[s],
                      RQV[s], H[s], HV[s], H0[s], HV0[s], G[s], GV[s], HE[s], HEV[s], HER[s],
                      g_end[s], gv_end[s], D, V, work, True)
            lengths[s] = h
            levels[s] = level if cached else NO_LEVEL
        col.start_guess(u0, rest0, u_guess, rest_guess, active, u, rest)
        ok = col.solve_nonlinear(law, law_params, w, z, beta, nr, r_idx, e_idx, phi_r_t, phi_r_inv_t, e_scale,
                                 L, A[s], B[s], RL[s], RLV[s], H[s], HV[s], eta, vel, u, rest, active,
                                 tol_force, tol_rest, memory, gamma, rate, nodes, past, kvec, phys,
                                 no_contact, J, scratch, sel)
        if not ok:
            level, h = ladder(h_ref, 0.25 * h)
            if h < ctl.UNDERFLOW * max(t, duration):
                end_code = ctl.END_FAILED
                break
            continue
        err = col.error_norm(beta, rigid, HE[s], HEV[s], HER[s], RE[s], REV[s], u, rest, tol_gamma,
                             tol_rate)
        if err <= 1.0:
            col.forcing_into(beta, rest, u, f_step)
            col.end_state_into(w, z, RL[s], RLV[s], lengths[s], eta, vel, f_step, eta1, vel1)
            col.midpoint_state(w, z, A[s], B[s], RL[s], RLV[s], eta, vel, u, f_step, nodes, kvec[0])
            col.nonlinear_forcing(w, z, nr, r_idx, e_idx, phi_r_t, phi_r_inv_t, e_scale, L, nodes[1, 4],
                                  nodes[2, 4], kvec[0], fx, kvec[1], kvec[2], phys, no_contact)
            err = max(err, col.midpoint_error(law, law_params, w, rigid, beta, RQ[s], RQV[s], eta1, vel1,
                                              kvec[0], f_step, fx, kvec[1], kvec[2], tol_gamma,
                                              tol_rate, tol_energy, memory))
        if err > 1.0:
            level, h = ctl.rejected(h_ref, h, err, np.inf)
            continue
        k_ev, direction, kind = ev.first_switch(law, law_params, with_memory, active, gamma, rate, memory)
        if k_ev >= 0:
            ev.node_switch_values(law, law_params, kind, k_ev, gamma, rate, memory, values)
            copy_into(u, u_guess)               # the full step's solution: every trial's guess
            copy_into(rest, rest_guess)
            best = shorten(law, law_params, w, z, rigid, beta, g_modal, nr, r_idx, e_idx, phi_r_t,
                           phi_r_inv_t, e_scale, L, speed, duration, lengths[s], eta, vel, u0, rest0,
                           u_guess, rest_guess, active, tol_force, tol_rest, memory, values, k_ev,
                           direction, kind, RL[UNCACHED], RLV[UNCACHED], A[UNCACHED], B[UNCACHED],
                           RE[UNCACHED], REV[UNCACHED], RQ[UNCACHED], RQV[UNCACHED], H[UNCACHED],
                           HV[UNCACHED], H0[UNCACHED], HV0[UNCACHED], G[UNCACHED], GV[UNCACHED],
                           HE[UNCACHED], HEV[UNCACHED], HER[UNCACHED], g_end[UNCACHED],
                           gv_end[UNCACHED], D, V, work, u, rest, gamma, rate, u_best, rest_best,
                           gamma_best, rate_best, nodes, past, kvec, phys, no_contact, J, scratch, sel)
            s = UNCACHED
            lengths[s], levels[s] = best, NO_LEVEL
            copy_into(u_best, u)
            copy_into(rest_best, rest)
            copy_into(gamma_best, gamma)
            copy_into(rate_best, rate)
        step = lengths[s]
        rows = record_row(rows, S, t, step, eta, vel, u, active, damping, viscous, memory, gamma)
        if S == rest_rows.shape[0]:
            rest_rows = grow(rest_rows, 2 * S)
        copy_into(rest, rest_rows[S])
        S += 1
        col.forcing_into(beta, rest, u, f_step)
        col.end_state_into(w, z, RL[s], RLV[s], step, eta, vel, f_step, eta1, vel1)
        if damping_on:
            if damping_off.shape[0] > 0:
                col.node_states_into(w, z, A[s], B[s], RL[s], RLV[s], eta, vel, f_step, nodes[1],
                                     nodes[2], 4)
            damping += col.dissipated(w, z, damping_off, step, eta, vel, f_step, nodes[2], modal_coef,
                                      D8, V8, work)
        if rate_dependent:
            viscous += viscous_work(law, law_params, step, active, gamma, rate, memory)
        copy_into(eta1, eta)
        copy_into(vel1, vel)
        if not all_finite(eta, vel):
            end_code = ctl.END_FAILED
            break
        t += step
        if with_memory:
            updated_memory(law, law_params, gamma, rate, memory, k_ev if kind == ev.BRANCH else -1)
        for k in range(K):
            u0[k] = u[k, 3]
        copy_into(rest[3], rest0)
        # the next step's guesses from this step's cubics (as products: the converged
        # values depend on the guess within the solver's tolerance)
        copy_into(matmul(u, NEXT.T), u_guess)
        copy_into(matmul(rest.T, NEXT.T).T.copy(), rest_guess)
        if k_ev >= 0 and kind == ev.CONTACT:
            events, ne = add_event(events, ne, t, k_ev, direction)
            active[k_ev], ever = direction > 0, True
            u0[k_ev] = 0.0
            for i in range(4):
                u_guess[k_ev, i] = 0.0
            if direction > 0:
                level, h = 0, h_ref
            continue
        if not any_active(active) and ever:
            contact_zeros(law, law_params, memory, zeros)
            if flight.separated_for_good(w, z, rigid, beta, gamma_offset, g_modal, gravity_on, eta, vel,
                                         zeros):
                end_code = ctl.END_SEPARATED
                break
        level, h = ctl.accepted(h_ref, h, err, np.inf)
    return S, rows, rest_rows, events, ne, end_code, t, eta, vel, damping, viscous, memory, h


def shorten(law, law_params, w, z, rigid, beta, g_modal, nr, r_idx, e_idx, phi_r_t, phi_r_inv_t, e_scale,
            L, speed, duration, h, eta, vel, u0, rest0, u_full, rest_full, active, tol, tol_rest,
            memory, values, k, direction, kind, RL, RLV, A, B, RE, REV, RQ, RQV, H, HV, H0, HV0, G, GV,
            HE, HEV, HER, g_end, gv_end, D, V, work, u, rest, gamma, rate, u_best, rest_best,
            gamma_best, rate_best, nodes, past, kvec, phys, no_contact, J, scratch, sel):
    """Re-solve the step with the length at which the switch (k, kind) lies at its end;
    `values` are the switching function's node values on the full step of length h (s),
    u_full, rest_full its solution (every trial's guess). The first trial is the root of
    their cubic, then `events.next_trial` kept inside the bracket (bisection if it leaves it),
    each a full collocation in the uncached slot (RL … gv_end). Leaves that slot filled for
    the returned length, and the step that ends at the switch in u_best, rest_best,
    gamma_best, rate_best; u, rest, gamma, rate are the trials' scratch."""
    lo, hi = 0.0, h
    best, filled = -1.0, -1.0
    trial = h * ev.cubic_root(values, direction)
    prev_h, prev_g = hi, values[3]
    # a contact: |γ − γ₀| at round-off; a branch (mixed units): only the bracket ends it
    scale = ev.CONTACT_ROUND_OFF * speed * duration if kind == ev.CONTACT else 0.0
    for _ in range(ev.MAX_EVENT_ITERATIONS):
        if not lo < trial < hi:
            trial = 0.5 * (lo + hi)
        fill(w, z, rigid, beta, g_modal, trial, RL, RLV, A, B, RE, REV, RQ, RQV, H, HV, H0, HV0,
                  G, GV, HE, HEV, HER, g_end, gv_end, D, V, work, True)
        filled = trial
        col.start_guess(u0, rest0, u_full, rest_full, active, u, rest)
        col.solve_nonlinear(law, law_params, w, z, beta, nr, r_idx, e_idx, phi_r_t, phi_r_inv_t, e_scale, L,
                            A, B, RL, RLV, H, HV, eta, vel, u, rest, active, tol, tol_rest, memory,
                            gamma, rate, nodes, past, kvec, phys, no_contact, J, scratch, sel)
        g = ev.switch_value(law, law_params, kind, k, gamma[k, 3], rate[k, 3], memory)
        at_switch = abs(g) <= scale or g == 0.0              # at the switch, to round-off
        lo, hi, accepted, nxt = ev.bracket(lo, hi, trial, g, prev_h, prev_g, direction)
        if at_switch or accepted:
            best = trial
            copy_into(u, u_best)
            copy_into(rest, rest_best)
            copy_into(gamma, gamma_best)
            copy_into(rate, rate_best)
        if at_switch or hi - lo <= ev.ROUND_OFF_BRACKET * hi:
            break
        prev_h, prev_g = trial, g
        trial = ev.next_trial(kind, g, rate[k, 3], trial, nxt)
    if best < 0.0:                                           # no trial beyond: the full step
        best = h
        fill(w, z, rigid, beta, g_modal, h, RL, RLV, A, B, RE, REV, RQ, RQV, H, HV, H0, HV0, G, GV,
                  HE, HEV, HER, g_end, gv_end, D, V, work, True)
        filled = h
        col.start_guess(u0, rest0, u_full, rest_full, active, u_best, rest_best)
        col.solve_nonlinear(law, law_params, w, z, beta, nr, r_idx, e_idx, phi_r_t, phi_r_inv_t, e_scale, L,
                            A, B, RL, RLV, H, HV, eta, vel, u_best, rest_best, active, tol, tol_rest,
                            memory, gamma_best, rate_best, nodes, past, kvec, phys, no_contact, J,
                            scratch, sel)
    if best != filled:                      # else the slot holds the best trial's length
        fill(w, z, rigid, beta, g_modal, best, RL, RLV, A, B, RE, REV, RQ, RQV, H, HV, H0, HV0, G,
                  GV, HE, HEV, HER, g_end, gv_end, D, V, work, True)
    return best


def nonlinear_arguments(F, L):
    """The arguments of `run_kernel` before the state, from a Form and a Layout (C-ordered,
    so one compiled signature serves every scene). The dense blocks of the modal transform
    go in transposed (`form.to_modal_into`)."""
    from fem_impact.solvers.kernel import linear_arguments
    c = np.ascontiguousarray
    return linear_arguments(F) + (
        int(F.nr), c(F.r_idx, dtype=np.int64), c(F.e_idx, dtype=np.int64),
        c(F.phi_r.T, dtype=np.float64).reshape(F.nr, F.nr), c(F.phi_r_inv.T, dtype=np.float64).reshape(F.nr, F.nr),
        c(F.e_scale, dtype=np.float64), float(F.energy_scale),
        c(F.damping_off, dtype=np.float64).reshape(F.damping_off.shape[0], F.damping_off.shape[0]),
        L)
