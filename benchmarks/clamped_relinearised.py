"""Experiment (issue 16, item 5): the clamped frame with the split re-linearised every step.

    python benchmarks/clamped_relinearised.py [--counts 30 100 300] [--rtol 1e-6] [--split mid]

Not the kernel: a measurement of what it would gain. The kernel splits M(x) ẍ + K x = Q at
t = 0 (M₀) and collocates (M(x) − M₀) ẍ; on a clamped frame that difference changes the
frequency of the highest coupled mode by O(1), so its steps are capped at ~6.7/ω_c
(docs/kernel.md §5). Here every step is split near its own middle instead (`--split mid`:
at x_n + ½h ẋ_n for the proposed length h; `start`: at x_n): the modal form is rebuilt
there (`build_form` on the scene with q_base = that configuration: modes of (K, M(x))),
the state is carried over in physical coordinates, and one step is taken with the kernel's
own collocation, error estimates, step control and event location, with no cap. The run
stops at the contact's end, where e is read (as `simulate` reads it). Steps do not follow
ω_c; each step pays a dense eigen-solve and a basis fill (no per-length cache), which is
what a kernel version would have to make cheap (a rank-2 update: only M's θ row and column
depend on q).
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

import fem_impact
from fem_impact.compare.convergence import cost
from fem_impact.solvers.kernel import collocation as col
from fem_impact.solvers.kernel import events as ev
from fem_impact.solvers.kernel.basis import fill_slot, ladder
from fem_impact.solvers.kernel.control import FIRST_STEP, accepted, rejected
from fem_impact.solvers.kernel.driver import nonlinear_arguments, shorten
from fem_impact.solvers.kernel.oscillators import new_work
from fem_impact.solvers.kernel.form import build_form, to_modal, to_physical
from fem_impact.results.restitution import kinematic_restitution, rigid_model, rigid_velocities
from fem_impact.simulation import initial_contacts, time_scales
from fem_impact.model.system import build_system

SCENE = "transverse-rigid"


def split_at(system, x, speed, duration):
    """The modal form of `system` split at the reduced configuration x."""
    q = system.q_base.copy()
    q[system.free] = x
    return build_form(dataclasses.replace(system, q_base=q), speed, duration)


class Step:
    """The kernel's arrays for one step of a form F (its per-length basis in one slot, the
    unknowns and the scratch of `driver.integrate`), so that a step is taken with the
    kernel's own functions (`collocation`, `driver.shorten`)."""

    def __init__(self, F, L):
        N, K = F.n, F.beta.shape[0]
        self.F, self.L = F, L
        self.w, self.z, self.rigid, self.beta, _, self.g_modal = nonlinear_arguments(F, L)[:6]
        self.T = nonlinear_arguments(F, L)[16:22]           # nr, r_idx, e_idx, phi_r, phi_r_inv, e_scale
        self.slot = [np.zeros((4, 5, N)), np.zeros((4, 5, N)), np.zeros((4, N)), np.zeros((4, N))] + \
            [np.zeros(N) for _ in range(4)] + [np.zeros((3 * K, 3 * K)), np.zeros((3 * K, 3 * K)),
                                               np.zeros((3 * K, K)), np.zeros((3 * K, K)),
                                               np.zeros((K, 3)), np.zeros((K, 3))] + \
            [np.zeros((K, K)) for _ in range(3)] + [np.zeros(N), np.zeros(N)]
        self.basis_work = [np.zeros((5, 5, N)), np.zeros((5, 5, N)), new_work()]
        self.u, self.rest = np.zeros((K, 4)), np.zeros((4, N))
        self.gamma, self.rate = np.zeros((K, 4)), np.zeros((K, 4))
        self.trial = [np.zeros((K, 4)), np.zeros((4, N)), np.zeros((K, 4)), np.zeros((K, 4))]
        self.work = [np.zeros((3, 5, N)), np.zeros((2, col.ANDERSON_DEPTH + 1, 3 * N)), np.zeros((3, K)),
                     np.zeros((2, L.free.shape[0])), np.zeros(K, dtype=np.bool_), np.zeros((3 * K, 3 * K)),
                     np.zeros((4, 3 * K)), np.zeros(3 * K, dtype=np.int64)]

    def fill(self, h):
        fill_slot(self.w, self.z, self.rigid, self.beta, self.g_modal, h, *self.slot, *self.basis_work, True)

    def solve(self, eta, vel, u0, rest0, active, tol, tol_rest, memory):
        RL, RLV, A, B, *_ = self.slot
        H, HV = self.slot[8], self.slot[9]
        col.start_guess(u0, rest0, np.repeat(u0[:, None], 4, axis=1), np.repeat(rest0[None], 4, axis=0),
                        active, self.u, self.rest)
        return col.solve_nonlinear(self.F.law, self.F.law_params, self.w, self.z, self.beta, *self.T, self.L,
                                   A, B, RL, RLV, H, HV, eta, vel, self.u, self.rest, active, tol, tol_rest,
                                   memory, self.gamma, self.rate, *self.work)


def one_step(F, L, h, level, h_ref, eta, vel, u0, rest0, active, rtol, tols):
    """The kernel's accepted step from (η, η̇) (retried until its error is ≤ 1), shortened to
    a contact switch if one shows: (step, h_step, err, level, h, switch, retries)."""
    memory = F.memory0.copy()
    tol_gamma, tol_rate, tol_energy = rtol * F.speed * F.duration, rtol * F.speed, rtol * F.energy_scale
    step = Step(F, L)
    RL, RLV, A, B, RE, REV, RQ, RQV = step.slot[:8]
    HE, HEV, HER = step.slot[14:17]
    f, eta1, vel1, fx = np.zeros((4, F.n)), np.zeros(F.n), np.zeros(F.n), np.zeros(F.n)
    nodes, kvec, phys, no_contact = step.work[0], step.work[2], step.work[3], step.work[4]
    retries = 0
    while True:
        step.fill(h)
        ok = step.solve(eta, vel, u0, rest0, active, tols[0], tols[1], memory)
        err = col.error_norm(step.beta, step.rigid, HE, HEV, HER, RE, REV, step.u, step.rest, tol_gamma,
                             tol_rate) if ok else np.inf
        if err <= 1.0:
            col.forcing_into(step.beta, step.rest, step.u, f)
            col.end_state_into(step.w, step.z, RL, RLV, h, eta, vel, f, eta1, vel1)
            col.midpoint_state(step.w, step.z, A, B, RL, RLV, eta, vel, step.u, f, nodes, kvec[0])
            col.nonlinear_forcing(step.w, step.z, *step.T, L, nodes[1, 4], nodes[2, 4], kvec[0], fx,
                                  kvec[1], kvec[2], phys, no_contact)
            err = max(err, col.midpoint_error(F.law, F.law_params, step.w, step.rigid, step.beta, RQ, RQV,
                                              eta1, vel1, kvec[0], f, fx, kvec[1], kvec[2], tol_gamma,
                                              tol_rate, tol_energy, memory))
        if err <= 1.0:
            break
        retries += 1
        level, h = ladder(h_ref, 0.25 * h) if not ok else rejected(h_ref, h, err, np.inf)
    h_step = h
    k, direction, kind = ev.first_switch(F.law, F.law_params, F.with_memory, active, step.gamma, step.rate,
                                         memory)
    if k >= 0:
        values = np.empty(4)
        ev.node_switch_values(F.law, F.law_params, kind, k, step.gamma, step.rate, memory, values)
        u_full, rest_full = step.u.copy(), step.rest.copy()
        h_step = shorten(F.law, F.law_params, step.w, step.z, step.rigid, step.beta, step.g_modal, *step.T, L,
                         F.speed, F.duration, h, eta, vel, u0, rest0, u_full, rest_full, active, tols[0],
                         tols[1], memory, values, k, direction, kind, *step.slot, *step.basis_work, step.u,
                         step.rest, step.gamma, step.rate, *step.trial, *step.work)
        step.u, step.rest = step.trial[0], step.trial[1]
    return step, h_step, err, level, h, (k, direction, kind), retries


def run(modes, rtol, mid=True):
    """(e, steps, retries, CPU s) of the re-linearised run up to the contact's end."""
    system = build_system(fem_impact.load_scene(SCENE, [f"bodies.beam.modes.count={modes}"]))
    speed, duration = time_scales(system)
    active = np.array(initial_contacts(system)[0], dtype=np.bool_)
    L, nf = system.layout, system.nfree
    y0 = system.initial_state()
    x, xd = y0[:nf].copy(), y0[nf:2 * nf].copy()
    u0 = np.zeros(len(system.contacts))
    h_ref = FIRST_STEP * duration
    level, h, steps, retries = 0, h_ref, 0, 0
    clock = time.process_time()
    while True:
        F = split_at(system, x + 0.5 * h * xd if mid else x, speed, duration)
        tol_force = 1e-12 * F.force_scale
        tols = (tol_force, tol_force * max(np.abs(F.beta).max(), 1e-300))
        eta, vel = to_modal(F, x), to_modal(F, xd)
        rest0 = np.zeros(F.n)
        col.nonlinear_forcing(F.w, F.z, *nonlinear_arguments(F, L)[16:22], L, eta, vel, u0, rest0,
                              np.zeros(len(u0)), np.zeros(len(u0)), np.zeros((2, nf)),
                              np.zeros(len(u0), dtype=np.bool_))
        rest0 = rest0 + u0 @ F.beta
        step, h_step, err, level, h, (k, direction, kind), tries = one_step(
            F, L, h, level, h_ref, eta, vel, u0, rest0, active, rtol, tols)
        f = col.forcing(F, step.rest, step.u)
        eta1, vel1 = np.zeros(F.n), np.zeros(F.n)
        col.end_state_into(F.w, F.z, step.slot[0], step.slot[1], h_step, eta, vel, f, eta1, vel1)
        x, xd = to_physical(F, eta1), to_physical(F, vel1)
        steps, retries, u0 = steps + 1, retries + tries, step.u[:, 3].copy()
        if k >= 0 and kind == ev.CONTACT:
            active[k], u0[k] = direction > 0, 0.0
            if direction < 0:
                break
            level, h = 0, h_ref
            continue
        level, h = accepted(h_ref, h, err, np.inf)
    cpu = time.process_time() - clock
    q1, qd1 = system.full(y0)
    q2, qd2 = system.full(np.concatenate([x, xd, [0.0]]))
    model = rigid_model(system, 0, q1)
    e = kinematic_restitution(model, rigid_velocities(system, model, q1, qd1),
                              rigid_velocities(system, model, q2, qd2))
    return e, steps, retries, cpu


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--counts", type=int, nargs="*", default=[30, 100, 300])
    parser.add_argument("--rtol", type=float, default=1e-6)
    parser.add_argument("--split", choices=("mid", "start"), default="mid")
    args = parser.parse_args(argv)
    print(f"{SCENE}, split re-linearised every step (at its {args.split}), rtol {args.rtol:g}, "
          "interpreted, to the contact's end")
    print(f"{'modes':>5} {'e':>15} {'steps':>6} {'retries':>7} {'CPU s':>7}")
    with cost.pinned_blas():
        for n in args.counts:
            e, steps, retries, cpu = run(n, args.rtol, args.split == "mid")
            print(f"{n:>5d} {e:>15.12f} {steps:>6d} {retries:>7d} {cpu:>7.2f}")


if __name__ == "__main__":
    main()
