"""The modal kernel: exact modal propagation with Lobatto collocation of the contact forces.

    trajectory = fem_impact.solvers.kernel.run(system, form, rtol, initially, t_end, jit="auto")

`form` builds the numeric form of a scene once, `oscillators` propagates modes exactly,
`basis` holds what a step length needs, `linear` is the whole run of a linear scene (the
compiled core), `collocation` and `driver` the step and time loop of a nonlinear one,
`relinearised` a clamped frame's run (split at its own configuration as it goes),
`flight` contact-free motion in closed form and `events` the switches; `trajectory`
rebuilds states from the record of steps. See docs/kernel.md for the method and its error
control.
"""

from __future__ import annotations

import numpy as np

MAX_STEPS = 1_000_000


def run(system, form, rtol, initially, t_end, jit="auto", max_steps=MAX_STEPS, start=None):
    """Integrate `system` (its `kernel.form.build_form`) from its initial state (or the
    physical [x, ẋ] `start`) at t = 0 to the first of: separated for good (a nonlinear
    scene's loop asks only once a contact has been active: `continuation`), t_end (s); a
    clamped frame is re-split at its own configuration as the run goes (`relinearised`)."""
    from fem_impact.solvers.kernel import jit as jitting
    from fem_impact.solvers.kernel.form import to_modal
    from fem_impact.solvers.kernel.trajectory import KernelTrajectory
    compiled = jitting.use_compiled(jit, form.linear)
    refuse_overdamped(system, form)
    y0 = system.initial_state() if start is None else start
    n = system.nfree
    eta, vel = to_modal(form, y0[:n]), to_modal(form, y0[n:2 * n])
    active = np.array(initially, dtype=np.bool_)
    if form.linear:
        output = _run_linear(form, eta, vel, active, float(t_end), float(rtol), int(max_steps), compiled)
    elif np.isfinite(form.coupled_period):
        from fem_impact.solvers.blas import single_threaded_for
        from fem_impact.solvers.kernel.relinearised import run_relinearised
        with single_threaded_for(form.n):          # its splits repeat O(n³) calls: blas.py
            return run_relinearised(system, form, float(rtol), active, float(t_end), int(max_steps),
                                    nonlinear_entry(compiled), compiled, start=y0)
    else:
        output = _run_nonlinear(form, system.layout, eta, vel, active, float(t_end), float(rtol),
                                int(max_steps), compiled)
    return KernelTrajectory(form, output, rtol, compiled, initial=y0[:2 * n])


def _run_linear(F, eta, vel, active, t_end, rtol, max_steps, compiled):
    """`linear.run_linear` on the form's arrays; its record as the trajectory reads it."""
    from fem_impact.solvers.kernel import jit as jitting
    from fem_impact.solvers.kernel.linear import run_linear
    entry = jitting.compiled_entry("linear") if compiled else run_linear
    out = jitting.call(entry, *linear_arguments(F), eta, vel, active, t_end, rtol, max_steps) \
        if compiled else entry(*linear_arguments(F), eta, vel, active, t_end, rtol, max_steps)
    rest = np.broadcast_to(F.g_modal, (out[0], 4, F.n))     # a linear scene's rest forcing is gravity
    return _record(F, out[0], out[1], rest, out[2], out[3]) + tuple(out[4:])


def refuse_overdamped(system, form):
    """Refuse a form with an overdamped mode (ζ ≥ 1): the exact oscillators propagate
    0 ≤ ζ < 1 only. Modal damping of a clamped frame's modes does that to the coupled mode
    (the rigid rotation the modes carry, with little inertia of its own: docs/kernel.md §5)."""
    from fem_impact.errors import SceneError
    if not form.z.size or form.z.max() < 1.0:
        return
    damped = [(name, key, spec.damping_ratio) for name, body in system.scene.bodies.items()
              for key in ("modes", "axial_modes")
              if (spec := getattr(body, key, None)) is not None and spec.damping_ratio > 0.0]
    name, key, ratio = damped[0] if damped else (next(iter(system.scene.bodies)), "modes", 0.0)
    z = float(form.z.max())
    smaller = f"below about {ratio / z:.2g} (ζ scales with it)" if len(damped) == 1 else "smaller"
    raise SceneError(f"bodies.{name}.{key}.damping_ratio",
                     f"with this modal damping the form's mode of {form.w[form.z.argmax()]:.3g} rad/s (a "
                     f"clamped frame's coupled mode: the rigid rotation its modes carry, with little "
                     f"inertia of its own) is overdamped, ζ = {z:.3g}, which the modal kernel does not "
                     f"propagate (0 ≤ ζ < 1); use a damping ratio {smaller}, the free attachment's modes "
                     '(e.g. family = "beam-pinned-free", as transverse-free), or solver.method = "DOP853"')


def nonlinear_entry(compiled):
    """`driver.run_kernel`, compiled or interpreted."""
    from fem_impact.solvers.kernel import jit as jitting
    from fem_impact.solvers.kernel.driver import run_kernel
    if not compiled:
        return run_kernel
    entry = jitting.compiled_entry("nonlinear")
    return lambda *args: jitting.call(entry, *args)


def _run_nonlinear(F, L, eta, vel, active, t_end, rtol, max_steps, compiled):
    """`driver.run_kernel` on the form's arrays and the layout; its record as the
    trajectory reads it."""
    from fem_impact.solvers.kernel.driver import nonlinear_arguments
    args = nonlinear_arguments(F, L) + (eta, vel, np.zeros(F.beta.shape[0]), active, False, t_end, rtol,
                                        max_steps, 0.0)
    out = nonlinear_entry(compiled)(*args)
    S, rows, rest_rows = out[:3]
    return _record(F, S, rows, rest_rows[:S].reshape(S, 4, F.n), out[3], out[4]) + tuple(out[5:12])


def _record(F, S, rows, rest, events, ne):
    """(steps, Record, events) from a run's packed rows and its rest forcing (S, 4, modes)."""
    from fem_impact.solvers.kernel.record import Record, unpacked
    t0, h, R_eta, R_vel, R_u, R_active, R_damping, R_viscous, R_memory, R_gamma = \
        unpacked(rows, S, F.n, F.beta.shape[0], F.memory0.shape[1])
    record = Record(t0, h, R_eta, R_vel, R_u, rest, R_active, R_damping, R_viscous, R_memory, R_gamma)
    return S, record, events[:ne]


def linear_arguments(F):
    """The arguments of `linear.run_linear` before the state, from a Form (C-ordered, so one
    compiled signature serves every scene)."""
    c = np.ascontiguousarray
    return (c(F.w, dtype=np.float64), c(F.z, dtype=np.float64), c(F.rigid, dtype=np.bool_),
            c(F.beta, dtype=np.float64), c(F.gamma_offset, dtype=np.float64),
            c(F.g_modal, dtype=np.float64), bool(F.gravity_on), bool(F.damping_on),
            c(F.law, dtype=np.int64), c(F.law_params, dtype=np.float64),
            c(F.memory0, dtype=np.float64), bool(F.with_memory), bool(F.rate_dependent),
            float(F.speed), float(F.duration), float(F.force_scale))
