"""The kernel's record of a run: one row per accepted step, in growable arrays.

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


def new_record(N, K, M, cap=64):
    return Record(np.zeros(cap), np.zeros(cap), np.zeros((cap, N)), np.zeros((cap, N)),
                  np.zeros((cap, K, 4)), np.zeros((cap, 4, N)), np.zeros((cap, K), dtype=np.bool_),
                  np.zeros(cap), np.zeros(cap), np.zeros((cap, K, M)), np.zeros((cap, K, 4)))


def grow(a, n):
    """a (C-ordered) with n rows, the new ones zero: copied by a loop, which numba compiles
    in a fraction of the time of a checked slice assignment."""
    out = np.zeros((n,) + a.shape[1:], dtype=a.dtype)
    flat_out, flat_a = out.reshape(-1), a.reshape(-1)
    for i in range(flat_a.shape[0]):
        flat_out[i] = flat_a[i]
    return out


def append(R, S, t, h, eta, vel, u, rest, active, damping, viscous, memory, gamma):
    """R with row S set (grown first when full); returns (R, S + 1)."""
    if S == R.t0.shape[0]:
        n = 2 * S
        R = Record(grow(R.t0, n), grow(R.h, n), grow(R.eta, n), grow(R.vel, n), grow(R.u, n),
                   grow(R.rest, n), grow(R.active, n), grow(R.damping, n), grow(R.viscous, n),
                   grow(R.memory, n), grow(R.gamma, n))
    R.t0[S], R.h[S] = t, h
    R.eta[S], R.vel[S] = eta, vel
    R.u[S], R.rest[S], R.active[S] = u, rest, active
    R.damping[S], R.viscous[S] = damping, viscous
    R.memory[S], R.gamma[S] = memory, gamma
    return R, S + 1


def trimmed(R, S):
    return Record(R.t0[:S], R.h[:S], R.eta[:S], R.vel[:S], R.u[:S], R.rest[:S], R.active[:S],
                  R.damping[:S], R.viscous[:S], R.memory[:S], R.gamma[:S])


def add_event(events, ne, t, k, direction):
    if ne == events.shape[0]:
        events = grow(events, 2 * ne)
    events[ne, 0], events[ne, 1], events[ne, 2] = t, k, direction
    return events, ne + 1
