"""The compiled core: the whole run of a linear scene (docs/kernel.md §1–§4, §6).

A scene is linear when its mass matrix is constant and every indentation is linear in the
coordinates (the axial rod, any scene whose contact points sit on bodies that do not turn):
then the modal forcing is the contact forces along fixed directions β plus constant gravity,
and a run is exact modal propagation (`oscillators`), Lobatto collocation of the contact
forces with Newton's method on them (`collocation.contact_newton`), switches located to
round-off (`events`) and closed-form free flight with its certificate (`flight`).

Numba-shaped: arrays and numbers in, every work array allocated once per run, scalar loops
over modes and contacts, nothing allocated per step but the record's rare growth. numba
compiles `run_linear` and what it calls in seconds (`fem_impact.solvers.kernel.jit`); where numba is
absent the same source runs interpreted.
"""

from __future__ import annotations

import math

import numpy as np

from fem_impact.solvers.kernel import control as ctl
from fem_impact.solvers.kernel import events as ev
from fem_impact.solvers.kernel import flight
from fem_impact.solvers.kernel.basis import LAG, NEXT, SLOTS, WEIGHTS, fill_slot, ladder
from fem_impact.solvers.kernel.collocation import contact_newton, embedded_defect
from fem_impact.solvers.kernel.oscillators import GAUSS_S, damping_work, new_work
from fem_impact.solvers.kernel.record import add_event, copy_into, record_row, row_width
from fem_impact.contact import dispatch as laws

MAX_ITERATIONS = 40
UNCACHED = SLOTS - 1          # the slot of a step shortened to an event (its exact length)
NO_LEVEL = -(10 ** 9)


def run_linear(w, z, rigid, beta, gamma_offset, g_modal, gravity_on, damping_on, law, law_params,
               memory0, with_memory, rate_dependent, speed, duration, force_scale, eta, vel, active,
               t_end, rtol, max_steps):
    """Integrate a linear scene's modes (ω rad/s, ζ; `rigid`: ω = 0) with contacts along β
    (K, modes), offsets γ₀ (m) and modal gravity, from (η, η̇) and the contacts `active` at
    t = 0 until separated for good, t_end (s) or max_steps. `speed` (m/s), `duration` (s)
    and `force_scale` (N) are the impact's scales. Returns the record of the steps (t0, h,
    η, η̇, node forces, active, damping and viscous energy at the step start, memories,
    node indentations), events (E, 3) [t, k, ±1], the end code and time, and the end's
    η, η̇, damping and viscous energy (J) and memories."""
    N, K, M = w.shape[0], beta.shape[0], memory0.shape[1]
    eta, vel, active = eta.copy(), vel.copy(), active.copy()
    # the per-length cache (docs/kernel.md §2): slot j mod (SLOTS − 1), UNCACHED for events
    (levels, lengths, RL, RLV, A, B, RE, REV, RQ, RQV, H, HV, H0, HV0, G, GV, HE, HEV, HER,
     g_end, gv_end) = slot_cache(N, K)
    D, V, work = np.empty((5, 5, N)), np.empty((5, 5, N)), new_work()
    D8, V8 = np.empty((4, GAUSS_S.shape[0], 1)), np.empty((4, GAUSS_S.shape[0], 1))
    # the step's unknowns and scratch
    u, u_guess, u_full = np.zeros((K, 4)), np.zeros((K, 4)), np.zeros((K, 4))
    gamma, rate = np.zeros((K, 4)), np.zeros((K, 4))
    base, base_rate = np.zeros((K, 4)), np.zeros((K, 4))
    J, r, slope, slope_rate, du = (np.empty((3 * K, 3 * K)), np.empty(3 * K), np.empty(3 * K),
                                   np.empty(3 * K), np.empty(3 * K))
    sel = np.empty(3 * K, dtype=np.int64)
    eta1, vel1, coef = np.empty(N), np.empty(N), np.zeros((4, N))
    zeros, values, no_force = np.zeros(K), np.empty(4), np.zeros((K, 4))
    memory = memory0.copy()
    rows = np.zeros((64, row_width(N, K, M)))       # the record, one row per step (`row_layout`)
    events, ne = np.zeros((16, 3)), 0
    S = 0
    damping, viscous, t = 0.0, 0.0, 0.0
    tol_gamma, tol_rate = rtol * speed * duration, rtol * speed
    tol_force = 1e-12 * force_scale
    h_ref = ctl.FIRST_STEP * duration
    level, h = 0, h_ref
    end_code = ctl.END_STEPS
    ever = False
    for k in range(K):
        ever = ever or active[k]
    while S < max_steps:
        if t >= t_end:
            end_code = ctl.END_TIME
            break
        contact_zeros(law, law_params, memory, zeros)
        if not any_active(active):
            if ever and flight.separated_for_good(w, z, rigid, beta, gamma_offset, g_modal, gravity_on,
                                                  eta, vel, zeros):
                end_code = ctl.END_SEPARATED
                break
            kind, t1, e1, v1, k = flight.first_contact(w, z, rigid, beta, gamma_offset, g_modal,
                                                       gravity_on, duration, eta, vel, t, t_end,
                                                       ctl.FLIGHT_MIN * duration, zeros)
            if t1 > t:
                rows = record_row(rows, S, t, t1 - t, eta, vel, no_force, active, damping, viscous,
                                  memory, no_force)
                S += 1
                if damping_on:
                    modal_forcing_coefficients(g_modal, beta, no_force, coef)
                    damping += damping_work(w, z, t1 - t, eta, vel, coef, D8, V8, work)
            t = t1
            copy_into(e1, eta)
            copy_into(v1, vel)
            if kind != 1:
                end_code = ctl.END_SEPARATED if kind == 2 else (ctl.END_TIME if kind == 3 else ctl.END_STUCK)
                break
            events, ne = add_event(events, ne, t, k, 1.0)
            active[k], ever = True, True
            level, h = 0, h_ref
            u_guess[:] = 0.0
            continue
        cached = h < t_end - t
        if not cached:
            h = t_end - t
        s = UNCACHED
        if cached:
            s = level % (SLOTS - 1)
        if not cached or levels[s] != level:
            fill_slot(w, z, rigid, beta, g_modal, h, RL[s], RLV[s], A[s], B[s], RE[s], REV[s], RQ[s],
                      RQV[s], H[s], HV[s], H0[s], HV0[s], G[s], GV[s], HE[s], HEV[s], HER[s],
                      g_end[s], gv_end[s], D, V, work, False)
            lengths[s] = h
            levels[s] = level if cached else NO_LEVEL
        ok = collocate(law, law_params, w, z, beta, gamma_offset, A[s], B[s], H[s], HV[s], H0[s],
                       HV0[s], G[s], GV[s], eta, vel, u_guess, active, tol_force, memory, u, gamma,
                       rate, base, base_rate, J, r, slope, slope_rate, sel, du)
        if not ok:
            level, h = ladder(h_ref, 0.25 * h)
            if h < ctl.UNDERFLOW * max(t, duration):
                end_code = ctl.END_FAILED
                break
            continue
        err = error_norm(HE[s], HEV[s], HER[s], u, tol_gamma, tol_rate)
        if err > 1.0:
            level, h = ctl.rejected(h_ref, h, err, math.inf)
            continue
        k_ev, direction, kind = ev.first_switch(law, law_params, with_memory, active, gamma, rate, memory)
        if k_ev >= 0:
            ev.node_switch_values(law, law_params, kind, k_ev, gamma, rate, memory, values)
            copy_into(u, u_full)
            best = shorten(law, law_params, w, z, rigid, beta, gamma_offset, g_modal, speed, duration,
                           h, eta, vel, u_full, active, tol_force, memory, values, k_ev, direction,
                           kind, RL[UNCACHED], RLV[UNCACHED], A[UNCACHED], B[UNCACHED], RE[UNCACHED],
                           REV[UNCACHED], RQ[UNCACHED], RQV[UNCACHED], H[UNCACHED], HV[UNCACHED],
                           H0[UNCACHED], HV0[UNCACHED], G[UNCACHED], GV[UNCACHED], HE[UNCACHED],
                           HEV[UNCACHED], HER[UNCACHED], g_end[UNCACHED], gv_end[UNCACHED], D, V, work,
                           u, gamma, rate, base, base_rate, J, r, slope, slope_rate, sel, du)
            s = UNCACHED
            lengths[s], levels[s] = best, NO_LEVEL
        step = lengths[s]
        rows = record_row(rows, S, t, step, eta, vel, u, active, damping, viscous, memory, gamma)
        S += 1
        end_state(w, z, beta, A[s], B[s], RL[s], RLV[s], g_end[s], gv_end[s], eta, vel, u, eta1, vel1)
        if damping_on:
            modal_forcing_coefficients(g_modal, beta, u, coef)
            damping += damping_work(w, z, step, eta, vel, coef, D8, V8, work)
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
        next_guess(u, u_guess)
        if k_ev >= 0 and kind == ev.CONTACT:
            events, ne = add_event(events, ne, t, k_ev, direction)
            active[k_ev], ever = direction > 0, True
            for i in range(4):
                u_guess[k_ev, i] = 0.0
            if direction > 0:
                level, h = 0, h_ref
            continue
        level, h = ctl.accepted(h_ref, h, err, math.inf)
    return S, rows, events, ne, end_code, t, eta, vel, damping, viscous, memory


def any_active(active):
    for k in range(active.shape[0]):
        if active[k]:
            return True
    return False


def all_finite(eta, vel):
    for j in range(eta.shape[0]):
        if not (math.isfinite(eta[j]) and math.isfinite(vel[j])):
            return False
    return True


def collocate(law, law_params, w, z, beta, gamma_offset, A, B, H, HV, H0, HV0, G, GV, eta0, vel0,
              u_guess, active, tol, memory, u, gamma, rate, base, base_rate, J, r, slope,
              slope_rate, sel, du):
    """Newton on the node forces u (contacts, 4) of one step from (η₀, η̇₀), starting from
    u_guess (column 0: the known start force); fills u, γ and γ̇ at the nodes. True when
    converged to `tol` (N)."""
    K = beta.shape[0]
    for k in range(K):
        u[k, 0] = u_guess[k, 0]
        for i in range(1, 4):
            u[k, i] = u_guess[k, i] if active[k] else 0.0
    node_bases(beta, gamma_offset, w, z, A, B, H0, HV0, G, GV, eta0, vel0, u, base, base_rate)
    for _ in range(MAX_ITERATIONS):
        node_gammas(H, HV, base, base_rate, u, gamma, rate)
        if contact_newton(law, law_params, H, HV, u, gamma, rate, active, memory, J, r, slope,
                          slope_rate, sel, du) <= tol:
            node_gammas(H, HV, base, base_rate, u, gamma, rate)
            return True
    node_gammas(H, HV, base, base_rate, u, gamma, rate)
    return False


def node_bases(beta, gamma_offset, w, z, A, B, H0, HV0, G, GV, eta0, vel0, u, base, base_rate):
    """Indentations and rates at the nodes without the unknown forces (contacts, 4): column
    0 at the step start, columns 1..3 from the free motion (A, B), gravity (G, GV) and the
    start force through H0, HV0."""
    K, N = beta.shape[0], beta.shape[1]
    for k in range(K):
        g0, r0 = gamma_offset[k], 0.0
        for j in range(N):
            g0 += beta[k, j] * eta0[j]
            r0 += beta[k, j] * vel0[j]
        base[k, 0], base_rate[k, 0] = g0, r0
        for i in range(3):
            acc, acc_rate = gamma_offset[k] + G[k, i], GV[k, i]
            for j in range(N):
                zw = z[j] * w[j]
                acc += beta[k, j] * (A[i, j] * eta0[j] + B[i, j] * (vel0[j] + zw * eta0[j]))
                acc_rate += beta[k, j] * (A[i, j] * vel0[j] - B[i, j] * (w[j] * w[j] * eta0[j] + zw * vel0[j]))
            for l in range(K):
                acc -= H0[3 * k + i, l] * u[l, 0]
                acc_rate -= HV0[3 * k + i, l] * u[l, 0]
            base[k, 1 + i], base_rate[k, 1 + i] = acc, acc_rate


def node_gammas(H, HV, base, base_rate, u, gamma, rate):
    """Indentations and rates at the nodes: the bases minus the responses H u, H_v u."""
    K = base.shape[0]
    for k in range(K):
        gamma[k, 0], rate[k, 0] = base[k, 0], base_rate[k, 0]
        for i in range(3):
            acc, acc_rate = base[k, 1 + i], base_rate[k, 1 + i]
            for l in range(K):
                for m in range(3):
                    acc -= H[3 * k + i, 3 * l + m] * u[l, 1 + m]
                    acc_rate -= HV[3 * k + i, 3 * l + m] * u[l, 1 + m]
            gamma[k, 1 + i], rate[k, 1 + i] = acc, acc_rate


def error_norm(HE, HEV, HER, u, tol_gamma, tol_rate):
    """Scaled local error (≤ 1 accepts): the response at the step end to the cubic minus the
    embedded quadratic, on γ, γ̇ and the rigid part of γ̇ of every contact."""
    K = u.shape[0]
    worst = 0.0
    for k in range(K):
        d_gamma, d_rate, d_rigid = 0.0, 0.0, 0.0
        for l in range(K):
            d = embedded_defect(u, l)
            d_gamma += HE[k, l] * d
            d_rate += HEV[k, l] * d
            d_rigid += HER[k, l] * d
        worst = max(worst, abs(d_gamma) / tol_gamma, abs(d_rate) / tol_rate, abs(d_rigid) / tol_rate)
    return worst


def end_state(w, z, beta, A, B, RL, RLV, g_end, gv_end, eta0, vel0, u, eta, vel):
    """(η, η̇) at the step end into eta, vel: the free motion from the slot's coefficients
    at the end (A[2], B[2]: s = 1), gravity and the response to the node forces along β."""
    for j in range(w.shape[0]):
        zw = z[j] * w[j]
        e = A[2, j] * eta0[j] + B[2, j] * (vel0[j] + zw * eta0[j]) + g_end[j]
        v = A[2, j] * vel0[j] - B[2, j] * (w[j] * w[j] * eta0[j] + zw * vel0[j]) + gv_end[j]
        for k in range(beta.shape[0]):
            load, load_v = 0.0, 0.0
            for m in range(4):
                load += u[k, m] * RL[m, 3, j]
                load_v += u[k, m] * RLV[m, 3, j]
            e -= load * beta[k, j]
            v -= load_v * beta[k, j]
        eta[j], vel[j] = e, v


def modal_forcing_coefficients(g_modal, beta, u, coef):
    """Monomial coefficients (4, modes) in s of the step's modal forcing g − Σ_k u_k β_k."""
    for j in range(g_modal.shape[0]):
        for p in range(4):
            acc = 0.0
            for m in range(4):
                f = g_modal[j]
                for k in range(beta.shape[0]):
                    f -= u[k, m] * beta[k, j]
                acc += LAG[m, p] * f
            coef[p, j] = acc


def shorten(law, law_params, w, z, rigid, beta, gamma_offset, g_modal, speed, duration, h, eta,
            vel, u_full, active, tol, memory, values, k, direction, kind, RL, RLV, A, B, RE, REV, RQ,
            RQV, H, HV, H0, HV0, G, GV, HE, HEV, HER, g_end, gv_end, D, V, work, u, gamma, rate, base,
            base_rate, J, r, slope, slope_rate, sel, du):
    """Re-solve the step with the length at which the switch (k, kind) lies at its end
    (`values`: the switching function at the nodes of the full step of length h): the root
    of their cubic first, then `events.next_trial` inside the bracket. Leaves the uncached slot's
    arrays (RL … gv_end) and u, γ, γ̇ at the step that ends at the switch; returns its length."""
    lo, hi = 0.0, h
    best, filled = -1.0, -1.0
    trial = h * ev.cubic_root(values, direction)
    prev_h, prev_g = hi, values[3]
    # a contact: |γ − γ₀| at round-off; a branch (mixed units): only the bracket ends it
    scale = ev.CONTACT_ROUND_OFF * speed * duration if kind == ev.CONTACT else 0.0
    for _ in range(ev.MAX_EVENT_ITERATIONS):
        if not lo < trial < hi:
            trial = 0.5 * (lo + hi)
        fill_slot(w, z, rigid, beta, g_modal, trial, RL, RLV, A, B, RE, REV, RQ, RQV, H, HV, H0, HV0,
                  G, GV, HE, HEV, HER, g_end, gv_end, D, V, work, False)
        collocate(law, law_params, w, z, beta, gamma_offset, A, B, H, HV, H0, HV0, G, GV, eta, vel,
                  u_full, active, tol, memory, u, gamma, rate, base, base_rate, J, r, slope,
                  slope_rate, sel, du)
        filled = trial
        g = ev.switch_value(law, law_params, kind, k, gamma[k, 3], rate[k, 3], memory)
        if abs(g) <= scale or g == 0.0:                      # at the switch, to round-off
            return trial
        lo, hi, accepted, nxt = ev.bracket(lo, hi, trial, g, prev_h, prev_g, direction)
        if accepted:
            best = trial
        if hi - lo <= ev.ROUND_OFF_BRACKET * hi:
            break
        prev_h, prev_g = trial, g
        trial = ev.next_trial(kind, g, rate[k, 3], trial, nxt)
    best = h if best < 0.0 else best                          # no trial beyond: the full step
    if best != filled:                      # else the slot, u, γ and γ̇ are the best trial's
        fill_slot(w, z, rigid, beta, g_modal, best, RL, RLV, A, B, RE, REV, RQ, RQV, H, HV, H0, HV0,
                  G, GV, HE, HEV, HER, g_end, gv_end, D, V, work, False)
        collocate(law, law_params, w, z, beta, gamma_offset, A, B, H, HV, H0, HV0, G, GV, eta, vel,
                  u_full, active, tol, memory, u, gamma, rate, base, base_rate, J, r, slope,
                  slope_rate, sel, du)
    return best


def next_guess(u, u_guess):
    """Node forces of the next step (same length) from this step's cubic: u @ NEXTᵀ, with
    column 0 the force at this step's end."""
    for k in range(u.shape[0]):
        for m in range(4):
            acc = 0.0
            for i in range(4):
                acc += u[k, i] * NEXT[m, i]
            u_guess[k, m] = acc
        u_guess[k, 0] = u[k, 3]


def contact_zeros(law, law_params, memory, zeros):
    """Per contact, the indentation at which its force vanishes (m), into zeros."""
    for k in range(zeros.shape[0]):
        zeros[k] = laws.contact_zero(law[k], law_params[k], memory[k])


def updated_memory(law, law_params, gamma, rate, memory, switched):
    """The laws' memories after a step ending at (γ, γ̇) (column 3), in place; `switched` is
    the contact whose law changed branch there (−1 for none)."""
    for k in range(memory.shape[0]):
        copy_into(laws.update_memory(law[k], law_params[k], gamma[k, 3], rate[k, 3], memory[k],
                                     k == switched), memory[k])


def viscous_work(law, law_params, h, active, gamma, rate, memory):
    """Energy the viscous contact laws took over a step (J), Lobatto quadrature of their
    dissipation rate on the node values (the force and rate are smooth within a step)."""
    total = 0.0
    for k in range(active.shape[0]):
        if not active[k]:
            continue
        for i in range(4):
            _, _, rate_v = laws.power_split(law[k], law_params[k], gamma[k, i], rate[k, i], memory[k])
            total += h * WEIGHTS[i] * rate_v
    return total


def slot_cache(N, K):
    """The per-length cache's arrays for N modes and K contacts (docs/kernel.md §2),
    allocated once per run: each slot's level and length, its oscillator responses, the
    contact couplings H, the end-state parts; no slot is filled yet (levels NO_LEVEL)."""
    levels = np.full(SLOTS, NO_LEVEL, dtype=np.int64)
    lengths = np.zeros(SLOTS)
    RL, RLV = np.empty((SLOTS, 4, 5, N)), np.empty((SLOTS, 4, 5, N))
    A, B = np.empty((SLOTS, 4, N)), np.empty((SLOTS, 4, N))
    RE, REV, RQ, RQV = np.empty((SLOTS, N)), np.empty((SLOTS, N)), np.empty((SLOTS, N)), np.empty((SLOTS, N))
    H, HV = np.empty((SLOTS, 3 * K, 3 * K)), np.empty((SLOTS, 3 * K, 3 * K))
    H0, HV0 = np.empty((SLOTS, 3 * K, K)), np.empty((SLOTS, 3 * K, K))
    G, GV = np.empty((SLOTS, K, 3)), np.empty((SLOTS, K, 3))
    HE, HEV, HER = np.empty((SLOTS, K, K)), np.empty((SLOTS, K, K)), np.empty((SLOTS, K, K))
    g_end, gv_end = np.empty((SLOTS, N)), np.empty((SLOTS, N))
    return (levels, lengths, RL, RLV, A, B, RE, REV, RQ, RQV, H, HV, H0, HV0, G, GV, HE, HEV, HER,
            g_end, gv_end)
