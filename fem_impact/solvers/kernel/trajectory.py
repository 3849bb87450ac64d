"""A kernel run as a trajectory: exact states at any time, from the record of its steps.

Each step stores its start time, length, start state (modal) and node forcing, so the state
anywhere inside it is the exact propagation of `collocation.dense` (free flight of a linear
scene: `flight.state_after`). Same surface as `fem_impact.solvers.scipy_ivp.Trajectory` (times,
states, events, sample, peaks), so results, histories and exports read either; `ledger`
adds what only the kernel tracks (viscous contact damping, the laws' memories).
"""

from __future__ import annotations

import math
from functools import cached_property

import numpy as np

from fem_impact.solvers.kernel import collocation as col
from fem_impact.solvers.kernel import flight
from fem_impact.solvers.kernel.basis import LAG
from fem_impact.solvers.kernel.form import to_physical
from fem_impact.contact import dispatch as laws

END_REASONS = {1: "contact", 2: "separated for good", 3: "time limit",
               4: "free flight: a re-contact could not be excluded", 5: "step limit",
               6: "the state became non-finite or the step size underflowed (an unstable scene: "
                  "check its masses, stiffnesses and mode count)"}


class KernelTrajectory:
    """`step_forms`, `starts`: for a run whose steps have modal forms of their own (a split
    for one or two steps, `relinearised`): step j's form (a callable of j) and the physical states [x, ẋ] at every
    step start and at the end (steps + 1, 2n); otherwise every step is in `form`'s modes.
    `initial`: the physical [x, ẋ] the run started from, which the first state is exactly
    (its round trip through the modes differs by round-off, so the diagnostics read at
    t = 0 would evaluate the initial state twice: `rigid_equivalent.body_momenta`)."""

    def __init__(self, form, output, rtol, compiled=False, step_forms=None, starts=None, initial=None):
        (self.steps, self.record, events, code, t_end, self.eta_end, self.vel_end,
         self.damping_end, self.viscous_end, self.memory_end) = output
        self.form, self.rtol, self.compiled = form, rtol, compiled
        self._step_forms, self._starts = step_forms, starts
        self._initial = initial
        self.end_reason = END_REASONS[int(code)]
        self.t_end = float(t_end)
        self._events = events
        self.rhs_evaluations = 0

    def compiled_loop(self, func):
        """`func`, a loop over the run's states (`jit.STATE_LOOPS`), compiled (cached with
        the nonlinear loop) when this run's kernel was, else as written."""
        if not self.compiled:
            return func
        from fem_impact.solvers.kernel import jit
        return jit.compiled_loop(func)

    @property
    def t0(self):
        return self.record.t0

    # --- states ---
    def _step_at(self, t):
        return int(np.clip(np.searchsorted(self.record.t0, t, side="right") - 1, 0, self.steps - 1))

    def _form_of(self, j):
        return self.form if self._step_forms is None else self._step_forms(j)

    def _start(self, j):
        """Physical [x, ẋ] at the start of step j (j = steps: the end)."""
        if self._starts is not None:
            return self._starts[j]
        if j == 0 and self._initial is not None:
            return self._initial.copy()
        R, F = self.record, self.form
        eta, vel = (R.eta[j], R.vel[j]) if j < self.steps else (self.eta_end, self.vel_end)
        return np.concatenate([to_physical(F, eta), to_physical(F, vel)])

    def physical_state(self, t):
        """[x, ẋ] at time t (s) within the run."""
        R = self.record
        if t >= self.t_end or self.steps == 0:
            return self._start(self.steps)
        j = self._step_at(t)
        tau = t - R.t0[j]
        if tau <= 0.0:
            return self._start(j)
        F = self._form_of(j)
        if not R.active[j].any() and F.linear:
            eta, vel = flight.state_after(F.w, F.z, F.g_modal, F.gravity_on, R.eta[j], R.vel[j], tau)
        else:
            eta, vel = col.dense(F, R.h[j], R.eta[j], R.vel[j], col.forcing(F, R.rest[j], R.u[j]),
                                 tau / R.h[j])
        return np.concatenate([to_physical(F, eta), to_physical(F, vel)])

    def _damping_at(self, t):
        """Energy taken by modal damping up to t: exact at step ends, linear inside (J)."""
        R = self.record
        if t >= self.t_end or self.steps == 0:
            return self.damping_end
        j = self._step_at(t)
        end = R.damping[j + 1] if j + 1 < self.steps else self.damping_end
        return R.damping[j] + (t - R.t0[j]) / R.h[j] * (end - R.damping[j])

    @cached_property
    def times(self):
        return list(self.record.t0) + [self.t_end]

    @cached_property
    def states(self):
        """Physical state rows [x, ẋ, dissipated] at every step start and at the end."""
        return list(self.state_array)

    @cached_property
    def state_array(self):
        """`states` as one array (states, 2n + 1)."""
        R, F = self.record, self.form
        out = np.empty((self.steps + 1, 2 * F.n + 1))
        if self._starts is not None:
            out[:, :2 * F.n] = self._starts
        else:
            for start, eta in zip((0, F.n), self.modal_states):
                out[:, start:start + F.n] = to_physical(F, eta.T).T
            if self._initial is not None:
                out[0, :2 * F.n] = self._initial
        out[:-1, -1] = R.damping
        out[-1, -1] = self.damping_end
        return out

    @cached_property
    def modal_states(self):
        """(η, η̇) at every step start and at the end, (states, n) each, in `form`'s modes;
        None for a run whose steps have forms of their own (`step_forms`)."""
        if self._starts is not None:
            return None
        R = self.record
        return (np.concatenate((R.eta, self.eta_end[None])), np.concatenate((R.vel, self.vel_end[None])))

    @cached_property
    def events(self):
        """(t s, contact, +1 closing / −1 opening, the state row there) per switch. An event
        ends a step, so its state is a step start's (or the end's): only those rows are
        evaluated (`state_row`), and e needs no other state."""
        R, out = self.record, []
        for t, k, d in self._events:
            j = int(np.searchsorted(R.t0, t, side="left"))
            if not (j < self.steps and R.t0[j] == t):
                j = self.steps
            out.append((float(t), int(k), int(d), self.state_row(j)))
        return out

    def state_row(self, j):
        """[x, ẋ, dissipated] at the start of step j (j = steps: the end): the row of
        `state_array`, evaluated alone (equal to round-off: one state's product, not all
        states' at once)."""
        dissipated = self.record.damping[j] if j < self.steps else self.damping_end
        return np.append(self._start(j), dissipated)

    def sample(self, t):
        t = np.atleast_1d(np.asarray(t, float))
        return np.array([np.append(self.physical_state(ti), self._damping_at(ti)) for ti in t])

    @property
    def segments(self):
        ends = list(self.record.t0[1:]) + [self.t_end]
        return [(self.record.t0[j], ends[j], lambda t: self.sample([t])[0], tuple(self.record.active[j]))
                for j in range(self.steps)]

    @cached_property
    def ledger(self):
        """Per state (as `states`): (viscous contact dissipation J, memories (K, 5))."""
        R = self.record
        viscous = np.append(R.viscous, self.viscous_end)
        memory = np.concatenate([R.memory, self.memory_end[None]]) if self.steps else self.memory_end[None]
        return viscous, memory

    def peaks(self, k):
        """(peak indentation m, peak force N) of contact k: the largest value of the
        collocation's force cubic over the contact steps (critical points in closed form);
        the indentation from the Hertz law, or the largest node value for other laws."""
        R, F = self.record, self.form
        steps = R.active[:, k] if self.steps else np.zeros(0, dtype=bool)
        if not steps.any():
            return 0.0, 0.0
        force = cubic_peak(R.u[steps, k])
        if F.law[k] == laws.HERTZ:
            stiffness = F.law_params[k, 0]
            return float((force / stiffness) ** (2.0 / 3.0)), force
        return float(R.gamma[steps, k].max()), force


def _lebesgue_constant():
    """Λ = max over [0, 1] of Σ|ℓ_m(s)| of the nodes (1.5), sampled, with a 0.1 % margin: a
    cubic through node values v departs from their middle (max v + min v)/2 by at most
    Λ (max v − min v)/2 anywhere on [0, 1]."""
    s = np.linspace(0.0, 1.0, 10_001)
    return 1.001 * float(np.abs(np.vander(s, 4, increasing=True) @ LAG.T).sum(axis=1).max())


LEBESGUE = _lebesgue_constant()


def cubic_peak(values):
    """The largest value on [0, 1] of the cubics through the rows of node values (S, 4),
    S ≥ 1: `cubic_maxima` of only the rows that can exceed the largest node value, those
    whose bound max v + (Λ − 1)(max v − min v)/2 reaches it (a step or two at a smooth
    peak, so its cost does not grow with the steps)."""
    top, low = values.max(axis=1), values.min(axis=1)
    best = float(top.max())
    rows = values[top + 0.5 * (LEBESGUE - 1.0) * (top - low) >= best]
    return max(best, float(cubic_maxima(rows).max()))


def cubic_maxima(values):
    """Per row of node values (S, 4): the cubic's largest value on [0, 1]."""
    return np.array([_cubic_maximum(*c) for c in (values @ LAG).tolist()])


def _cubic_maximum(c0, c1, c2, c3):
    """The largest value on [0, 1] of c₀ + c₁s + c₂s² + c₃s³: at an end or at a root of
    P′(s) = a s² + b s + d inside (closed form)."""
    best = max(c0, c0 + c1 + c2 + c3)
    a, b, d = 3.0 * c3, 2.0 * c2, c1
    if a != 0.0:
        disc = b * b - 4.0 * a * d
        root = math.sqrt(disc) if disc >= 0.0 else math.nan       # NaN: no s inside
        roots = ((-b + root) / (2.0 * a), (-b - root) / (2.0 * a))
    else:
        roots = (-d / b,) if b != 0.0 else ()
    for s in roots:
        if 0.0 < s < 1.0:
            best = max(best, c0 + s * (c1 + s * (c2 + s * c3)))
    return best
