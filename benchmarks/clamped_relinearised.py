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
from fem_impact.solvers.kernel.basis import ladder, new_cache, slot_for
from fem_impact.solvers.kernel.control import FIRST_STEP, accepted, rejected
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


def one_step(F, L, C, h, level, h_ref, eta, vel, u0, rest0, active, rtol, tols):
    """The kernel's accepted step from (η, η̇) (retried until its error is ≤ 1), shortened to
    a contact switch if one shows: (slot, u, rest, γ, γ̇, error, level, h, switch, retries)."""
    memory = F.memory0.copy()
    tol_gamma, tol_rate, tol_energy = rtol * F.speed * F.duration, rtol * F.speed, rtol * F.energy_scale
    retries = 0
    while True:
        s = slot_for(C, F, h, level, True)
        ok, u, rest, gamma, rate = col.collocate(F, L, C, s, eta, vel, u0, rest0,
                                                 np.repeat(u0[:, None], 4, axis=1),
                                                 np.repeat(rest0[None], 4, axis=0), active,
                                                 tols[0], tols[1], memory)
        err = col.error_norm(F, C, s, u, rest, tol_gamma, tol_rate) if ok else np.inf
        if err <= 1.0:
            e1, v1 = col.end_state(F, C, s, eta, vel, u, rest)
            err = max(err, col.midpoint_error(F, L, C, s, eta, vel, e1, v1, u, rest, tol_gamma,
                                              tol_rate, tol_energy, memory))
        if err <= 1.0:
            break
        retries += 1
        level, h = ladder(h_ref, 0.25 * h) if not ok else rejected(h_ref, h, err, np.inf)
    k, direction, kind = ev.first_switch(F.law, F.law_params, F.with_memory, active, gamma, rate, memory)
    if k >= 0:
        values = np.empty(4)
        ev.node_switch_values(F.law, F.law_params, kind, k, gamma, rate, memory, values)
        s, u, rest, gamma, rate = ev.shorten(F, L, C, h, eta, vel, u0, rest0, u, rest, active, tols,
                                             memory, values, k, direction, kind)
    return s, u, rest, err, level, h, (k, direction, kind), retries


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
        rest0 = col.nonlinear_forcing(F, L, eta, vel, u0)[0] + u0 @ F.beta
        C = new_cache(F.n, len(u0))
        s, u, rest, err, level, h, (k, direction, kind), tries = one_step(
            F, L, C, h, level, h_ref, eta, vel, u0, rest0, active, rtol, tols)
        eta, vel = col.end_state(F, C, s, eta, vel, u, rest)
        x, xd = to_physical(F, eta), to_physical(F, vel)
        steps, retries, u0 = steps + 1, retries + tries, u[:, 3].copy()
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
