"""Clamped frames: the split of the inertia re-linearised as the run goes (docs/kernel.md §5).

A clamped frame's modes nearly contain the rigid rotation, so M(x) moves the frequency of
the highest coupled mode of the split at t = 0 by O(1) during the impact: steps of that
split would have to resolve that mode (~7/ω_c, ω_c growing like n²). Here the split
follows the run instead: at x_split = x_n + ½ h ẋ_n for the proposed length h, the modal
form is rebuilt (`split_form`: modes of (K, M(x_split))), the state carried over in
physical coordinates, and the next steps taken by the nonlinear loop itself
(`driver.run_kernel`, so the collocation, error estimates, step control and event
location are the loop's own). A split serves two steps (one where the frame's reference
inertia beside the modes is below 1e-7 of I_O, past about 70 modes: `steps_per_split`).
Over them M(x) − M(x_split) stays small against M(x_split), so the rest forcing is smooth
and the steps no longer follow ω_c.

Each split pays the form's rebuild (about 0.26 ms at 30 modes, 2 ms at 300, most of it the
eigen-solve of the coupled block: dense below `form.ARROWHEAD_FROM` coordinates, the
frame's secular equation from there, `arrowhead`). A step's own form is not kept: `StepForms`
rebuilds it from its split configuration when a state inside the step is asked for
(histories, VTK frames).
"""

from __future__ import annotations

import sys
import time
from collections import OrderedDict

import numpy as np

from fem_impact.solvers.blas import single_threaded_for
from fem_impact.solvers.kernel import control as ctl
from fem_impact.solvers.kernel.driver import nonlinear_arguments
from fem_impact.solvers.kernel.form import configuration_form, to_modal, to_physical
from fem_impact.solvers.kernel.record import ROW_DAMPING, ROW_T0, ROW_VISCOUS, row_layout, row_width

# steps one split serves while the frame's scaled reference inertia beside the modes
# (`system.reference_inertia_margins`) is at least SHARED_SPLIT_MARGIN, about 70 modes of
# the pendulum; one below, where e grows sensitive to a split's reach (docs/kernel.md §5)
STEPS_PER_SPLIT = 2
SHARED_SPLIT_MARGIN = 1e-7
LONG_RUN_NOTICE_S = 30.0  # s of wall time after which a run says it is still running
FORMS_KEPT = 4           # rebuilt step forms kept by a trajectory (states are read in time order)


def split_form(system, x, form):
    """The modal form of `system` split at the reduced configuration x (m, rad): modes of
    (K, M(x)), contact gradients and gravity there; the impact's scales and contact laws
    are the run's `form`'s (`kernel.form.configuration_form`)."""
    q = system.q_base.copy()
    q[system.free] = x
    return configuration_form(system, form, q)


class StepForms:
    """Step j's form of a re-linearised run, rebuilt from its split configuration (once
    for the steps that share it)."""

    def __init__(self, system, form, splits):
        self.system, self.form, self.splits = system, form, splits
        self._kept = OrderedDict()

    def __call__(self, j):
        key = self.splits[j].tobytes()
        if key not in self._kept:
            with single_threaded_for(self.form.n):     # as the run built it (blas.py)
                self._kept[key] = split_form(self.system, self.splits[j], self.form)
            if len(self._kept) > FORMS_KEPT:
                self._kept.popitem(last=False)
        return self._kept[key]


class LongRunNotice:
    """One line on stderr once a run has taken `LONG_RUN_NOTICE_S` of wall time after its
    first split (which may compile the nonlinear loop, not the run's own cost): a clamped
    frame's cost per step grows faster than n² in its coordinates (about 4 ms at 300
    modes; at 1000 the steps are no longer flat either: minutes), and a Python caller has
    no other sign of progress. It reports what is known (splits so far, the
    simulated time against the contact's), no forecast: the steps stop being flat with
    the mode count somewhere past 300 modes (docs/kernel.md §5)."""

    def __init__(self, form):
        self.form, self.start, self.splits, self.told = form, None, 0, False

    def __call__(self, t):
        self.splits += 1
        if self.start is None:          # from the first split's end: it may have compiled the loop
            self.start = time.perf_counter()
            return
        elapsed = time.perf_counter() - self.start
        if self.told or elapsed < LONG_RUN_NOTICE_S:
            return
        self.told = True
        splits = f"{self.splits} split{'s' * (self.splits != 1)}"
        print(f"fem-impact: still running after {elapsed:.0f} s: a clamped frame of {self.form.n} "
              f"coordinates steps in a modal form rebuilt at every split, at a cost per step that "
              f"grows faster than n² "
              f"(docs/kernel.md §5); {splits} so far, simulated time {t:.3g} s against a "
              f"contact of about {self.form.duration:.3g} s. Fewer modes run much faster.",
              file=sys.stderr, flush=True)


def steps_per_split(system):
    """How many steps one split serves: STEPS_PER_SPLIT while every turning body's scaled
    reference inertia beside its modes is at least SHARED_SPLIT_MARGIN, else 1."""
    from fem_impact.model.system import reference_inertia_margins
    margins = system.structural("inertia_margins", lambda: reference_inertia_margins(system))
    return STEPS_PER_SPLIT if min(margins.values(), default=1.0) >= SHARED_SPLIT_MARGIN else 1


def run_relinearised(system, form, rtol, active, t_end, max_steps, entry, compiled=False, start=None):
    """Integrate a clamped-frame scene from its initial state (or the physical [x, ẋ]
    `start`) and the contacts `active` at t = 0 (as `kernel.run`), each call of `entry`
    (`driver.run_kernel`, compiled or not) taking up to `steps_per_split` steps split at
    the middle of its first. Returns its `KernelTrajectory`."""
    from fem_impact.solvers.kernel import _record, refuse_overdamped
    from fem_impact.solvers.kernel.trajectory import KernelTrajectory
    L, nf, K = system.layout, system.nfree, form.beta.shape[0]
    y0 = system.initial_state() if start is None else start
    x, xd = y0[:nf].copy(), y0[nf:2 * nf].copy()
    active, ever, memory, u0 = active.copy(), bool(active.any()), form.memory0.copy(), np.zeros(K)
    t, h, damping, viscous, code = 0.0, 0.0, 0.0, 0.0, ctl.END_STEPS
    rows, rests, splits, starts, events = [], [], [], [], []
    c_eta, c_vel, c_u = row_layout(form.n, K, form.memory0.shape[1])[:3]
    per_split, notice = steps_per_split(system), LongRunNotice(form)
    while len(rows) < max_steps and code == ctl.END_STEPS:
        if t >= t_end:
            code = ctl.END_TIME
            break
        split = x + 0.5 * (h or ctl.FIRST_STEP * form.duration) * xd
        F = split_form(system, split, form)
        refuse_overdamped(system, F)
        S, row, rest, found, ne, code, dt, eta1, vel1, d, v, memory, h = entry(
            *nonlinear_arguments(F._replace(memory0=memory), L), to_modal(F, x), to_modal(F, xd), u0,
            active, ever, t_end - t, rtol, min(per_split, max_steps - len(rows)), h)
        for j in range(S):
            r = row[j].copy()
            starts.append(np.concatenate([to_physical(F, r[c_eta:c_vel]), to_physical(F, r[c_vel:c_u])])
                          if j else np.concatenate([x, xd]))
            r[ROW_T0] += t
            r[ROW_DAMPING] += damping
            r[ROW_VISCOUS] += viscous
            rows.append(r)
            rests.append(rest[j])
            splits.append(split)
        if S:
            u0 = row[S - 1, c_u + 3:c_u + 4 * K:4].copy()     # node 3 of each contact's force
        for te, k, direction in found[:ne]:
            events.append((t + te, k, direction))
            active[int(k)] = direction > 0
            if te == dt:                                     # at the end: the force starts or ends
                u0[int(k)] = 0.0
            ever = True
        t, damping, viscous = t + dt, damping + d, viscous + v
        x, xd = to_physical(F, eta1), to_physical(F, vel1)
        notice(t)
    steps = len(rows)
    rows = np.array(rows).reshape(steps, row_width(form.n, K, form.memory0.shape[1]))
    record = _record(form, steps, rows, np.array(rests).reshape(steps, 4, form.n),
                     np.array(events).reshape(-1, 3), len(events))
    end = np.concatenate([x, xd])
    output = record + (code, t, to_modal(form, x), to_modal(form, xd), damping, viscous, memory)
    return KernelTrajectory(form, output, rtol, compiled,
                            step_forms=StepForms(system, form, np.array(splits)),
                            starts=np.array(starts + [end]))
