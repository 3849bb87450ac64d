"""Time histories for the report, extended past the end of a run by free flight.

A run stops once the bodies are separated for good (`fem_impact.solvers.separation`), a fraction
of a millisecond after the impact; the paper's Figs. 7, 8, 11, 12 show the motion for
longer. After that instant no contact force can act again, so the motion is continued
without contact: a kernel run by the kernel itself from its end state
(`fem_impact.solvers.kernel.continuation`: a linear scene's modes in closed form), a SciPy
run by DOP853 on the same equations at the run's tolerances (`scipy_free_flight`);
`fem_impact.history` then samples both parts alike.
`history_record` / `history_from_record` store a History in the report's JSON cache.
"""

from __future__ import annotations

import base64
import dataclasses

import numpy as np
from scipy.integrate import solve_ivp

from fem_impact.results.history import History, history
from fem_impact.simulation import absolute_tolerances, time_scales
from fem_impact.solvers.kernel.continuation import continued
from fem_impact.solvers.kernel.trajectory import KernelTrajectory


class _Extended:
    """Trajectory stand-in: the run's dense output up to its end, free flight after
    (`free_flight`: states (len t, 2n + 1) of times t, up to t_end)."""

    def __init__(self, trajectory, free_flight, t_run, t_end):
        self._run, self._free, self._t_run = trajectory, free_flight, t_run
        self.events = trajectory.events
        self.times = list(trajectory.times) + ([t_end] if free_flight else [])

    def sample(self, t):
        t = np.atleast_1d(np.asarray(t, float))
        out = np.empty((t.size, len(self._run.states[0])))
        inside = t <= self._t_run
        if inside.any():
            out[inside] = self._run.sample(t[inside])
        if (~inside).any():
            out[~inside] = self._free(t[~inside])
        return out


def extended_history(result, t_end: float, count: int = 600, free_flight=None):
    """`History` of `result` on `count` uniform times in [0, t_end] (s), plus the events;
    beyond the end of the run the motion is continued without contact (by `free_flight`,
    states (len t, 2n + 1) of times t, if given: the default is the kernel's or DOP853's,
    as the run's)."""
    traj = result.trajectory
    t_run = float(traj.times[-1])
    free = None
    if t_end > t_run:
        free = free_flight or (continued(result.system, traj, t_end) if isinstance(traj, KernelTrajectory)
                               else scipy_free_flight(result, t_end))
    events = [e[0] for e in traj.events if e[0] <= t_end]
    times = np.unique(np.concatenate([np.linspace(0.0, t_end, count), events]))
    # the result with its trajectory continued beyond the run (everything else as it was)
    return history(dataclasses.replace(result, trajectory=_Extended(traj, free, t_run, t_end)), times)


def scipy_free_flight(result, t_end):
    """The free flight past a SciPy run's end to t_end (s): DOP853 on the same equations
    with every contact inactive, at the run's tolerances; states (len t, 2n + 1) of t."""
    system, traj = result.system, result.trajectory
    inactive = tuple(False for _ in system.contacts)
    rtol = float(result.solver["rtol"])
    atol = absolute_tolerances(system, rtol, *time_scales(system))   # the run's own
    solution = solve_ivp(lambda _t, y: system.rhs(y, inactive), (float(traj.times[-1]), t_end),
                         traj.states[-1], method="DOP853", rtol=rtol, atol=atol, dense_output=True)
    if not solution.success:
        raise RuntimeError(f"free-flight continuation failed: {solution.message}")
    return lambda t: solution.sol(t).T


_FIELDS = ("reference", "reference_velocity", "rigid_velocity", "indentation", "force", "energy")


def _pack(array) -> dict:
    array = np.ascontiguousarray(array, dtype="<f8")
    return {"shape": list(array.shape), "data": base64.b64encode(array.tobytes()).decode("ascii")}


def _unpack(record) -> np.ndarray:
    return np.frombuffer(base64.b64decode(record["data"]), dtype="<f8").reshape(record["shape"])


def history_record(h) -> dict:
    """A `History` as JSON-ready data (float64 bytes in base64), without the modal
    coordinates, which the report does not draw."""
    return {"t": _pack(h.t), **{name: {k: _pack(v) for k, v in getattr(h, name).items()}
                                for name in _FIELDS}}


def history_from_record(record) -> History:
    """The `History` of `history_record` (modal coordinates empty)."""
    fields = {name: {k: _unpack(v) for k, v in record[name].items()} for name in _FIELDS}
    return History(t=_unpack(record["t"]), modal={}, **fields)
