"""Integration driver: adaptive steps, switching events located on the dense output.

The right-hand side depends on which contacts are active (γ_k > 0). After every step the
driver samples each switching function γ_k on the step's interpolant, finds the earliest
sign change, locates it with a bracketing root finder, and restarts the method from the
event state with the new active set. Sampling inside the step (not only at its ends)
catches brief re-contacts that begin and end within one step. Methods are SciPy's
`OdeSolver` classes chosen by name; a faster method only has to follow that interface.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.integrate
from scipy.integrate import DOP853, RK45
from scipy.optimize import brentq, minimize_scalar

from fem_impact.scene.description import SCIPY_METHODS

METHODS = {name: getattr(scipy.integrate, name) for name in SCIPY_METHODS}
SAMPLES_PER_STEP = 6


@dataclass
class Trajectory:
    times: list = field(default_factory=list)        # step ends, s
    states: list = field(default_factory=list)
    segments: list = field(default_factory=list)     # (t0, t1, interpolant, active)
    events: list = field(default_factory=list)       # (t, index, +1 start / -1 end, state)
    steps: int = 0
    rhs_evaluations: int = 0
    end_reason: str = ""

    def sample(self, t):
        """States at times t (within the run) from the dense output, shape (len(t), n)."""
        t = np.atleast_1d(t)
        starts = np.array([s[0] for s in self.segments])
        idx = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(self.segments) - 1)
        return np.array([self.segments[i][2](ti) for i, ti in zip(idx, t)])

    def peak_indentation(self, k, gamma):
        """The largest indentation γ = gamma(state) (m) of contact k over the run: the
        largest step-end value, refined on the dense output of the two steps around it."""
        active = [j for j, seg in enumerate(self.segments) if seg[3][k]]
        if not active:
            return 0.0
        ends = [gamma(self.segments[j][2](self.segments[j][1])) for j in active]
        best = int(np.argmax(ends))
        largest = ends[best]
        for j in active[max(best - 1, 0):best + 2]:
            t0, t1, interp, _ = self.segments[j]
            largest = max(largest, peak(lambda t: gamma(interp(t)), t0, t1)[1])
        return largest


def peak(g, lo, hi):
    """(t, g(t)) at the maximum of a scalar function g on [lo, hi] (bounded Brent)."""
    found = minimize_scalar(lambda t: -g(t), bounds=(lo, hi), method="bounded",
                            options={"xatol": 1e-14 * max(1.0, abs(hi))})
    return found.x, -found.fun


def _bracket(g, ts, values, active):
    """(lo, hi) around the first place where g leaves its side (> 0 while active), or None.

    Besides sign changes at the samples, a sampled γ that peaks between samples is refined
    to its maximum, so an overlap that begins and ends between two samples is still found.
    """
    wrong = values[1:] < 0.0 if active else values[1:] > 0.0
    if wrong.any():
        j = int(np.argmax(wrong)) + 1
        lo, hi = ts[j - 1], ts[j]
        if active and g(lo) < 0.0:          # restarted on a root: the overlap lies inside
            t_max, g_max = peak(g, lo, hi)
            return (t_max, hi) if g_max > 0.0 else (lo, lo)
        return lo, hi
    if not active:
        j = int(np.argmax(values))
        if 0 < j < len(ts) - 1:
            t_max, g_max = peak(g, ts[j - 1], ts[j + 1])
            if g_max > 0.0:
                return ts[j - 1], t_max
    return None


def _first_switch(interp, t0, t1, switching, active):
    """Earliest (t, k) in (t0, t1] where switching function k leaves its active side."""
    ts = np.linspace(t0, t1, SAMPLES_PER_STEP + 1)
    values = np.array([switching(interp(t)) for t in ts])       # (samples, contacts)
    best = None
    for k in range(values.shape[1]):
        g = lambda t, k=k: switching(interp(t))[k]
        bracket = _bracket(g, ts, values[:, k], active[k])
        if bracket is None:
            continue
        lo, hi = bracket
        t = lo if lo == hi or g(lo) == 0 else brentq(g, lo, hi, xtol=1e-15 * max(1.0, abs(hi)), rtol=1e-15)
        t = max(t, ts[0] + 1e-16 * max(1.0, abs(ts[0])))
        if best is None or t < best[0]:
            best = (t, k)
    return best


@dataclass(frozen=True, eq=False)      # compared and hashed by identity, as a closure was
class _Hermite:
    """Cubic Hermite interpolant of a step from its end values and slopes (no evaluations);
    a class, not a closure, so that a trajectory holding it pickles."""
    t0: float
    h: float
    y0: np.ndarray
    y1: np.ndarray
    f0: np.ndarray
    f1: np.ndarray

    def __call__(self, t):
        s, h = (t - self.t0) / self.h, self.h
        h00, h10 = (1 + 2 * s) * (1 - s) ** 2, s * (1 - s) ** 2
        h01, h11 = s * s * (3 - 2 * s), s * s * (s - 1)
        return h00 * self.y0 + h10 * h * self.f0 + h01 * self.y1 + h11 * h * self.f1


def _step_interpolant(solver, y_old, f_old, switching, active):
    """(interpolant, first switch) for the step just taken.

    Explicit Runge–Kutta steps are screened with the free cubic Hermite interpolant; the
    method's own dense output (three extra evaluations for DOP853) is built only when the
    screen finds a switch, and the switch is then located on it.
    """
    f_new = getattr(solver, "f", None)
    if f_old is not None and f_new is not None and isinstance(solver, (DOP853, RK45)):
        cheap = _Hermite(solver.t_old, solver.t - solver.t_old, y_old, solver.y, f_old, f_new)
        if _first_switch(cheap, solver.t_old, solver.t, switching, active) is None:
            return cheap, None
    interp = solver.dense_output()
    return interp, _first_switch(interp, solver.t_old, solver.t, switching, active)


def _guarded(rhs, y, active):
    """rhs with overflow silenced: a trial stage that overflows yields a non-finite error
    estimate, which the Runge–Kutta step control rejects and retries with a smaller step
    (`integrate` silences the same warnings inside the method's step)."""
    with np.errstate(over="ignore", invalid="ignore"):
        return rhs(y, active)


def integrate(rhs, switching, y0, t_end, *, method="DOP853", rtol=1e-10, atol=1e-12,
              max_step=np.inf, initially_active, stop=None, max_steps=10**9) -> Trajectory:
    """Integrate y' = rhs(y, active) from t = 0 to t_end with contact switching.

    switching(y) -> array of γ_k; initially_active: tuple of bools; stop(t, y, active,
    trajectory) -> reason string to end the run early, or None.
    """
    solver_class = METHODS[method]
    traj = Trajectory(times=[0.0], states=[np.array(y0, dtype=float)])
    t, y, active = 0.0, np.array(y0, dtype=float), tuple(initially_active)
    while True:
        fun = lambda _t, yy, a=active: _guarded(rhs, yy, a)
        solver = solver_class(fun, t, y, t_end, rtol=rtol, atol=atol, max_step=max_step)
        y_old, f_old = solver.y, getattr(solver, "f", None)
        restart = False
        while solver.status == "running":
            with np.errstate(over="ignore", invalid="ignore"):   # see _guarded
                message = solver.step()
            if solver.status == "failed":
                raise RuntimeError(f"integration failed at t = {solver.t:.6g} s: {message}")
            traj.steps += 1
            if traj.steps > max_steps:
                traj.end_reason = f"step limit: more than {max_steps} steps (solver.max_steps)"
                traj.rhs_evaluations += solver.nfev
                return traj
            interp, found = _step_interpolant(solver, y_old, f_old, switching, active)
            y_old, f_old = solver.y, getattr(solver, "f", None)
            if found is not None:
                t, k = found
                y = interp(t)
                flipped = list(active)
                flipped[k] = not flipped[k]
                traj.events.append((t, k, 1 if flipped[k] else -1, y.copy()))
                traj.segments.append((solver.t_old, t, interp, active))
                traj.times.append(t)
                traj.states.append(y.copy())
                active, restart = tuple(flipped), True
                break
            traj.segments.append((solver.t_old, solver.t, interp, active))
            traj.times.append(solver.t)
            traj.states.append(solver.y.copy())
            reason = stop(solver.t, solver.y, active, traj) if stop else None
            if reason:
                traj.end_reason = reason
                traj.rhs_evaluations += solver.nfev
                return traj
        traj.rhs_evaluations += solver.nfev
        if not restart:
            traj.end_reason = "time limit"
            return traj
