"""Time histories of a finished run, sampled from the dense output (for plots, VTK, reports)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fem_impact.model.bodies import FlexibleModel, J, rotation
from fem_impact.contact.hertz import hertz_force
from fem_impact.errors import SceneError
from fem_impact.results.rigid_equivalent import energy_balance, rigid_equivalent_velocity
from fem_impact.model.plane_stress import PlaneStressModel


@dataclass(frozen=True, repr=False)
class History:
    """Arrays over time t (s). Per body name: reference coordinates [X, Y, θ] (m, rad),
    reference velocities [Ẋ, Ẏ, θ̇], rigid-body-equivalent velocities [vx, vy, ω] and the
    modal coordinates q (m). Per contact name: indentation (m) and force (N). Energy
    terms (J) as in `energy_balance`."""
    t: np.ndarray
    reference: dict
    reference_velocity: dict
    rigid_velocity: dict
    modal: dict
    indentation: dict
    force: dict
    energy: dict

    def __repr__(self):
        span = f"{self.t[0]:.3g}–{self.t[-1]:.3g} s" if self.t.size else "no times"
        return (f"History({self.t.size} times, {span}; bodies: {', '.join(self.reference)}; "
                f"contacts: {', '.join(self.force)}; energy: {', '.join(self.energy)})")


def sample_times(result, count=400, end=None):
    """Uniform times from 0 to the end of the run (or `end`), always with the events."""
    t_end = result.trajectory.times[-1] if end is None else min(end, result.trajectory.times[-1])
    events = [e[0] for e in result.trajectory.events if e[0] <= t_end]
    return np.unique(np.concatenate([np.linspace(0.0, t_end, count), events]))


def law_states(result, t):
    """Per time in `t`: the contact laws' state (codes, parameters, memories (K, M) at the
    start of the step that holds it, viscous work up to that time J), or None when every
    contact is Hertz's. A step holds one branch of each law (branch switches end steps), so
    `contact_forces` brings the memory to the instant by the law's own update rule, and the
    viscous power is smooth over the part of the step before t (Gauss quadrature)."""
    traj = result.trajectory
    form, ledger = getattr(traj, "form", None), getattr(traj, "ledger", None)
    if form is None or ledger is None or not (form.with_memory or form.rate_dependent):
        return None
    steps = np.clip(np.searchsorted(traj.t0, t, side="right") - 1, 0, len(ledger[0]) - 1)
    out = []
    for ti, j in zip(t, steps):
        viscous = ledger[0][j]
        if form.rate_dependent and j < traj.steps and ti > traj.t0[j]:
            viscous += _viscous_work(result, form, ledger[1][j], traj.t0[j], min(ti, traj.t_end))
        out.append((form.law, form.law_params, ledger[1][j], viscous))
    return out


_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(4)


def _viscous_work(result, form, memory, start, end):
    """Energy the contacts' damping takes from `start` to `end` within one step (J)."""
    from fem_impact.contact import laws
    system = result.system
    nodes = start + (end - start) * 0.5 * (_GAUSS_X + 1.0)
    power = np.zeros(nodes.shape[0])
    for i, y in enumerate(result.trajectory.sample(nodes)):
        q, qd = system.full(y)
        for k, c in enumerate(system.contacts):
            gamma, grad = c.indentation_gradient(system.models, q)
            power[i] += laws.power_split(form.law[k], form.law_params[k], gamma, grad @ qd, memory[k])[2]
    return float(0.5 * (end - start) * (_GAUSS_W @ power))


def contact_forces(system, q, qd, state):
    """Contact forces (N) at (q, q̇) under the laws' `state` (Hertz's when None), and that
    state with the memories brought to this instant."""
    from fem_impact.contact import laws
    if state is None:
        return [float(hertz_force(c.indentation(system.models, q), c.stiffness))
                for c in system.contacts], None
    codes, params, memory, viscous = state
    forces, now = [], np.array(memory, dtype=float)
    for k, c in enumerate(system.contacts):
        gamma, grad = c.indentation_gradient(system.models, q)
        now[k] = laws.update_memory(codes[k], params[k], gamma, grad @ qd, memory[k])
        forces.append(float(laws.contact_force(codes[k], params[k], gamma, grad @ qd, memory[k])[0]))
    return forces, (codes, params, now, viscous)


def history(result, times=None) -> History:
    """The run sampled at `times` (s; default: 400 uniform times plus the contact events),
    from the exact dense motion of the run: see `History` for what it holds."""
    if not (hasattr(result, "system") and hasattr(result, "trajectory")):     # a SimulationResult
        raise SceneError("result", f"expected what fem_impact.simulate returns, got {type(result).__name__}")
    system, traj = result.system, result.trajectory
    t = sample_times(result) if times is None else np.asarray(times, float)
    states = traj.sample(t)
    contact_states = law_states(result, t)
    ref, ref_v, rig_v, modal = ({n: [] for n in system.names} for _ in range(4))
    ind = {c.name: [] for c in system.contacts}
    forces = {c.name: [] for c in system.contacts}
    energy = {}
    for j, y in enumerate(states):
        state = None if contact_states is None else contact_states[j]
        q, qd = system.full(y)
        for i, name in enumerate(system.names):
            ref[name].append(system.block(i, q)[:3])
            ref_v[name].append(system.block(i, qd)[:3])
            rig_v[name].append(rigid_equivalent_velocity(system, i, q, qd))
            modal[name].append(system.block(i, q)[3:])
        step_forces, state = contact_forces(system, q, qd, state)
        for c, f in zip(system.contacts, step_forces):
            ind[c.name].append(c.indentation(system.models, q))
            forces[c.name].append(f)
        for key, value in energy_balance(system, y, state).items():
            energy.setdefault(key, []).append(value)
    arr = lambda d: {k: np.array(v) for k, v in d.items()}
    return History(t, arr(ref), arr(ref_v), arr(rig_v), arr(modal), arr(ind), arr(forces), arr(energy))


def body_field(result, name, y, x):
    """Deformed state of body `name` at material points x (m) for state y.

    Returns global positions (len(x), 2) m, velocities (len(x), 2) m/s, and for flexible
    bodies the axial strain u' (dimensionless) and curvature w'' (1/m) in the body frame.
    A rigid body is one point at its centre of mass (x ignored).
    """
    system = result.system
    i = system.names.index(name)
    model = system.models[i]
    q, qd = system.full(y)
    qs, qds = system.block(i, q), system.block(i, qd)
    if not isinstance(model, FlexibleModel):
        return qs[None, :2], qds[None, :2], None, None
    x = np.asarray(x, float)
    A = rotation(qs[2])
    u = np.zeros((2, len(x)))
    du = np.zeros((2, len(x)))
    strain = np.zeros(len(x))
    curvature = np.zeros(len(x))
    if isinstance(model, PlaneStressModel):     # its mid-line; no 1D strain or curvature
        shapes = model.midline_shapes(x)
        u, du = shapes @ qs[3:], shapes @ qds[3:]
        strain[:], curvature[:] = np.nan, np.nan
    start = 0
    for modes, kind in zip(model.modes, model.kinds):
        sl = slice(start + 3, start + 3 + modes.count)
        row = 0 if kind == "axial" else 1
        u[row] += qs[sl] @ modes.shape(x)
        du[row] += qds[sl] @ modes.shape(x)
        if kind == "axial":
            strain += qs[sl] @ modes.shape(x, 1)
        else:
            curvature += qs[sl] @ modes.shape(x, 2)
        start += modes.count
    local = np.vstack([x, np.zeros_like(x)]) + u
    position = qs[:2, None] + A @ local
    velocity = qds[:2, None] + qds[2] * (A @ (J @ local)) + A @ du
    return position.T, velocity.T, strain, curvature
