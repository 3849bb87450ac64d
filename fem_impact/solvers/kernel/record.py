"""The kernel's record of a run: one packed row per accepted step in a growable 2-D array
(`record_row`; the nonlinear loop keeps each step's rest forcing in a second one), read
back as a `Record` of arrays (`unpacked`).

A step's row holds what rebuilds any state inside it exactly (start time, length, modal
start state, node forces and rest forcing) and the ledger at its start (energy taken by
modal damping and by viscous contact damping, the contact laws' memories), plus the
indentations at its nodes (peak indentation of laws without a closed inverse).
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

Record = namedtuple("Record", ["t0", "h", "eta", "vel", "u", "rest", "active", "damping",
                               "viscous", "memory", "gamma"])


def grow(a, n):
    """a (C-ordered) with n rows, the new ones zero: copied by a loop, which numba compiles
    in a fraction of the time of a checked slice assignment."""
    out = np.zeros((n,) + a.shape[1:], dtype=a.dtype)
    flat_out, flat_a = out.reshape(-1), a.reshape(-1)
    for i in range(flat_a.shape[0]):
        flat_out[i] = flat_a[i]
    return out


def add_event(events, ne, t, k, direction):
    if ne == events.shape[0]:
        events = grow(events, 2 * ne)
    events[ne, 0], events[ne, 1], events[ne, 2] = t, k, direction
    return events, ne + 1


# ---- the compiled core's record: one packed row per step (fem_impact.solvers.kernel.linear)

def copy_into(src, dst):
    """dst[...] = src for arrays of one shape (1 or 2 dimensions), as a loop: numba compiles
    a loop in a fraction of the time of a checked slice assignment."""
    flat_src, flat_dst = src.reshape(-1), dst.reshape(-1)
    for i in range(flat_src.shape[0]):
        flat_dst[i] = flat_src[i]


ROW_T0, ROW_H, ROW_DAMPING, ROW_VISCOUS, ROW_STATE = 0, 1, 2, 3, 4


def row_width(N, K, M):
    """Columns of a record row: t0, h, damping and viscous energy at the step start (J),
    then η, η̇ (N each), the node forces u (4K), the node indentations γ (4K), the contacts
    active (K, 0/1) and the laws' memories (K·M) (`row_layout`)."""
    return ROW_STATE + 2 * N + 9 * K + K * M


def row_layout(N, K, M):
    """Start columns of η, η̇, u, γ, active and memory in a record row."""
    eta = ROW_STATE
    vel = eta + N
    u = vel + N
    gamma = u + 4 * K
    active = gamma + 4 * K
    memory = active + K
    return eta, vel, u, gamma, active, memory


def record_row(rows, S, t, h, eta, vel, u, active, damping, viscous, memory, gamma):
    """rows with row S set (twice as many rows first when full)."""
    if S == rows.shape[0]:
        bigger = np.zeros((2 * S, rows.shape[1]))
        copy_into(rows, bigger[:S])
        rows = bigger
    N, K, M = eta.shape[0], u.shape[0], memory.shape[1]
    c_eta, c_vel, c_u, c_gamma, c_active, c_memory = row_layout(N, K, M)
    row = rows[S]
    row[ROW_T0], row[ROW_H], row[ROW_DAMPING], row[ROW_VISCOUS] = t, h, damping, viscous
    for j in range(N):
        row[c_eta + j], row[c_vel + j] = eta[j], vel[j]
    for k in range(K):
        for i in range(4):
            row[c_u + 4 * k + i], row[c_gamma + 4 * k + i] = u[k, i], gamma[k, i]
        row[c_active + k] = 1.0 if active[k] else 0.0
        for m in range(M):
            row[c_memory + M * k + m] = memory[k, m]
    return rows


def unpacked(rows, S, N, K, M):
    """The record's rows as (t0, h, η, η̇, u, active, damping, viscous, memory, γ) arrays."""
    c_eta, c_vel, c_u, c_gamma, c_active, c_memory = row_layout(N, K, M)
    rows = rows[:S]
    return (rows[:, ROW_T0], rows[:, ROW_H], rows[:, c_eta:c_vel], rows[:, c_vel:c_u],
            rows[:, c_u:c_gamma].reshape(S, K, 4), rows[:, c_active:c_memory] > 0.5,
            rows[:, ROW_DAMPING], rows[:, ROW_VISCOUS], rows[:, c_memory:].reshape(S, K, M),
            rows[:, c_gamma:c_active].reshape(S, K, 4))
