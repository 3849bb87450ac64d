"""A kernel run continued past its end without contact (the report's longer histories).

A run ends once its bodies are separated for good (docs/kernel.md §4); the paper's
figures show the motion for longer. Past that instant no contact can act again, so the
motion goes on by the free equations: in closed form for a linear scene (each mode's free
oscillation, `flight.state_after`), by the kernel's own loop from the end state for a
nonlinear one, every contact inactive and none ever active, so that the loop does not stop
at the certificate again but at the time asked. Its steps follow the accuracy, as the
run's did; DOP853 on the same equations follows the highest mode (40 000 evaluations of
the equations for the 30-mode clamped pendulum over five contact times, 3 s of CPU).
"""

from __future__ import annotations

import numpy as np

from fem_impact.solvers.kernel.form import to_physical


def continued(system, traj, t_end):
    """States [x, ẋ, dissipated] (len t, 2n + 1) at times t (s, from the run's start, past
    its end and up to t_end) of the motion continued from the end of the kernel run `traj`
    (a `KernelTrajectory`) of `system` with every contact inactive, as a function of t."""
    t_run, form = traj.t_end, traj.form
    if form.linear:
        return _LinearFlight(form, traj.eta_end, traj.vel_end, t_run, traj.damping_end)
    return _Resumed(_resumed_run(system, traj, t_end - t_run), t_run, traj.damping_end)


class _LinearFlight:
    """Each mode's free oscillation from the run's end (exact: no steps)."""

    def __init__(self, form, eta, vel, t0, dissipated):
        self.form, self.eta, self.vel, self.t0, self.dissipated = form, eta, vel, t0, dissipated

    def __call__(self, t):
        from fem_impact.solvers.kernel import flight
        F, rows = self.form, []
        start = _modal_energy(F, self.eta, self.vel)
        for ti in np.atleast_1d(np.asarray(t, float)):
            eta, vel = flight.state_after(F.w, F.z, F.g_modal, F.gravity_on, self.eta, self.vel, ti - self.t0)
            taken = start - _modal_energy(F, eta, vel) if F.damping_on else 0.0
            rows.append(np.concatenate([to_physical(F, eta), to_physical(F, vel), [self.dissipated + taken]]))
        return np.array(rows).reshape(-1, 2 * F.n + 1)


def _modal_energy(F, eta, vel):
    """The modes' energy in free flight (J; unit modal masses): kinetic, strain and the
    potential of the modal gravity. Without contact only modal damping changes it, so its
    fall is what damping took."""
    gravity = float(F.g_modal @ eta) if F.gravity_on else 0.0
    return 0.5 * float(np.sum(vel * vel + (F.w * eta) ** 2)) - gravity


class _Resumed:
    """The kernel's run from the end state, its times shifted to the first run's."""

    def __init__(self, traj, t0, dissipated):
        self.traj, self.t0, self.dissipated = traj, t0, dissipated

    def __call__(self, t):
        out = self.traj.sample(np.atleast_1d(np.asarray(t, float)) - self.t0)
        out[:, -1] += self.dissipated
        return out


def _resumed_run(system, traj, duration):
    """The kernel's run of `system` from the end state of `traj` for `duration` (s), no
    contact active and none ever was (a `KernelTrajectory` from t = 0)."""
    from fem_impact.solvers.kernel import run
    form = traj.form._replace(memory0=traj.memory_end)
    inactive = np.zeros(form.beta.shape[0], dtype=np.bool_)
    end = traj.state_row(traj.steps)[:2 * system.nfree]
    return run(system, form, traj.rtol, inactive, duration, traj.compiled, system.scene.solver.max_steps,
               start=end)
