"""Run a scene: build its equations, integrate through the contacts, evaluate e."""

from __future__ import annotations

import os
import time
from collections import namedtuple

import numpy as np

from fem_impact.contact.hertz import hertz_contact_time
from fem_impact.errors import SceneError
from fem_impact.solvers.kernel.form import build_form
from fem_impact.results.restitution import (effective_mass, normal_relative_velocity, rigid_model,
                                    rigid_velocities)
from fem_impact.results.result import SimulationResult, summarise
from fem_impact.scene.description import MODAL_METHOD, Scene
from fem_impact.model.system import build_system

TIME_LIMIT_CONTACT_TIMES = 2000.0
OVERLAP_ROUND_OFF = 1e-12          # m per m of coordinate: an initial γ above this is an overlap


def time_scales(system):
    """(approach speed m/s, contact-time estimate s) from the rigid model at t = 0."""
    q, qd = system.q_base, system.qd_base
    speed, duration = 0.0, np.inf
    for k, contact in enumerate(system.contacts):
        model = rigid_model(system, k, q)
        v = -normal_relative_velocity(model, rigid_velocities(system, model, q, qd))
        if v > 0:
            m_hat = system.structural(("effective_mass", k), lambda: effective_mass(
                model.mass_matrix, model.incidence, model.normal))        # the model at q_base
            speed = max(speed, v)
            duration = min(duration, hertz_contact_time(m_hat, contact.stiffness, v))
    if speed == 0.0:
        raise SceneError("bodies", "no contact is approaching at t = 0: give the striking body "
                         "a velocity toward the other along the contact normal")
    return speed, duration


def absolute_tolerances(system, rtol, speed, duration):
    """Per-state atol: rtol times the displacement/velocity scales of the impact."""
    length = np.ones(len(system.q_base))
    for i, model in enumerate(system.models):
        length[system.offsets[i] + 2] = getattr(model, "length", 1.0)
    scale = length[system.free]
    energy = 0.5 * speed**2 * min(m.mass for m in system.models)
    return rtol * np.concatenate([speed * duration / scale, speed / scale, [energy]])


def _active_at_end(traj, initially):
    active = list(initially)
    for _, k, direction, _ in traj.events:
        active[k] = direction > 0
    return active


def simulate(scene) -> SimulationResult:
    """Simulate a scene and return its `SimulationResult` (e, post-impact state, contact
    figures, energy balance, warnings).

    `scene` is a `Scene` from `load_scene`, or a built-in scene name / TOML file path, which
    is loaded with no overrides (`load_scene(name, overrides)` for those)."""
    if isinstance(scene, (str, os.PathLike)):
        from fem_impact.scene.loading import load_scene
        scene = load_scene(scene)
    if not isinstance(scene, Scene):
        raise SceneError("scene", f"expected a Scene (from fem_impact.load_scene), a built-in scene "
                         f"name or a .toml path, got {type(scene).__name__}")
    wall = time.perf_counter()
    return simulate_system(build_system(scene), wall)


def simulate_system(system, wall=None) -> SimulationResult:
    """`simulate` of a built `System` (references that alter a body's model use it);
    `wall`: the perf_counter the wall time counts from (default: now)."""
    wall = time.perf_counter() if wall is None else wall
    scene = system.scene
    speed, duration = time_scales(system)
    if scene.solver.method != MODAL_METHOD:      # the kernel's steps do not follow ω (0 estimated)
        check_cost(cost_floor(system), scene.solver, duration, floor=True)   # before the O(n³) form
    form = build_form(system, speed, duration)
    initially, closing = initial_contacts(system)
    t_end = scene.solver.time_limit or (closing + TIME_LIMIT_CONTACT_TIMES * duration)
    check_cost(form, scene.solver, duration)
    traj = _integrate(system, form, scene.solver, initially, t_end, speed, duration)
    if not traj.events and not any(initially):
        raise SceneError("solver.time_limit", f"the bodies never touched within {t_end:.3g} s; "
                         "check positions and velocities, or raise the time limit")
    if traj.end_reason != "separated for good":
        raise SceneError(*_unfinished(traj, initially, t_end, scene.solver.max_steps))
    return summarise(system, form, traj, initially, time.perf_counter() - wall)


def initial_contacts(system):
    """(contacts active at t = 0, time until the last approaching gap closes in rigid
    motion); refuses bodies that overlap at t = 0 beyond round-off."""
    q0 = system.q_base
    gradients = system.structural("indentation_gradients", lambda: [
        c.indentation_gradient(system.models, q0) for c in system.contacts])
    indentation0 = np.array([gamma for gamma, _ in gradients])
    rates = np.array([grad @ system.qd_base for _, grad in gradients])
    for contact, gamma in zip(system.contacts, indentation0):
        if gamma > OVERLAP_ROUND_OFF * (1.0 + np.abs(q0).max()):
            a, b = contact.points(system.models, q0)
            raise SceneError(f"contacts.{contact.name}", f"the bodies overlap at t = 0 by "
                             f"γ = {gamma:.3g} m ({contact.a.label} at {_point(a)} m, {contact.b.label} "
                             f"at {_point(b)} m, normal {_point(contact.normal0)}); a run must start "
                             "touching (γ = 0) or apart: move them apart by at least γ along the normal")
    initially = tuple(bool(g > 0.0 or (g >= -1e-15 and r > 0)) for g, r in zip(indentation0, rates))
    closing = max((-g / r for g, r in zip(indentation0, rates) if g < 0 and r > 0), default=0.0)
    return initially, closing


# explicit Runge–Kutta steps at the stability limit, per unit ω·t (calibrated on DOP853:
# ~1300 steps for the 30-mode pendulum, ω_max = 6.2e6 rad/s over ~2.5e-4 s of run)
EXPLICIT_STEPS_PER_RADIAN = 0.8


def estimated_steps(form, solver, duration):
    """Steps a SciPy run will take, from its time scales: the impact and the flight until
    separation for good last about two contact times (the time limit only bounds them).
    The kernel's steps follow the impact's accuracy, not the modes' frequencies: 0."""
    if solver.method == MODAL_METHOD:
        return 0.0
    span = 2.0 * duration
    steps = 0.0
    if solver.method in ("DOP853", "RK45"):
        steps = EXPLICIT_STEPS_PER_RADIAN * span * float(form.w.max())
    if solver.max_step:
        steps = max(steps, span / solver.max_step)
    return steps


# what `estimated_steps` reads of a Form: its frequencies ω (rad/s)
CostFloor = namedtuple("CostFloor", ["w"])


def cost_floor(system) -> CostFloor:
    """Bounds of a Form's frequencies from the system alone, without its dense eigen-solve
    (O(n³): 2000 clamped-frame modes take seconds to minutes): ω_j = √(k_j/m_j) of each
    mode with the reference coordinates held. Holding coordinates lowers the highest
    eigenvalue of K x = λ M₀ x (Rayleigh's quotient over a subspace) and the modal block
    of M₀ is diagonal, so these ω bound the Form's highest frequencies from below: steps
    estimated from them are at most those from the Form."""
    return system.structural("cost_floor", lambda: _cost_floor(system))


def _cost_floor(system) -> CostFloor:
    from fem_impact.solvers.kernel.form import reduced_linear_part
    M0, K, _ = reduced_linear_part(system)
    elastic = K > 0.0
    w = np.sqrt(K[elastic] / np.diag(M0)[elastic])
    return CostFloor(w if w.size else np.zeros(1))


def check_cost(form, solver, duration, floor=False):
    """Refuse up front a SciPy run that would take more than solver.max_steps steps; `form`
    is a Form, or with floor=True a `cost_floor` (whose estimate is a lower bound)."""
    steps = estimated_steps(form, solver, duration)
    if steps <= solver.max_steps:
        return
    why = (f"{solver.method} steps are limited by the highest mode ({form.w.max():.3g} rad/s) or by "
           "solver.max_step; the default method, modal-collocation, is not")
    raise SceneError("solver.max_steps", f"this run needs {'at least' if floor else 'about'} "
                     f"{steps:.3g} steps, more than "
                     f"solver.max_steps = {solver.max_steps}: {why}; or raise solver.max_steps")


def _point(v):
    return "[" + ", ".join(f"{x:.6g}" for x in v) + "]"


def _integrate(system, form, solver, initially, t_end, speed, duration):
    if solver.method == MODAL_METHOD:
        from fem_impact.solvers import kernel
        return kernel.run(system, form, solver.rtol, initially, t_end, solver.jit, solver.max_steps)
    from fem_impact.solvers.scipy_ivp import integrate
    from fem_impact.solvers.separation import SeparationCheck
    other = [c.name for c in system.scene.contacts.values() if c.law != "hertz"]
    if other:
        raise SceneError("solver.method", f"contact laws other than hertz ({', '.join(other)}) run with "
                         f"{MODAL_METHOD}, which keeps their memory and branches; SciPy's methods "
                         "have none (the rigid-mass reference compare/references/sdof.py checks the laws)")
    return integrate(system.rhs, system.indentations, system.initial_state(), t_end,
                     method=solver.method, rtol=solver.rtol,
                     atol=absolute_tolerances(system, solver.rtol, speed, duration),
                     max_step=solver.max_step or np.inf, initially_active=initially,
                     stop=SeparationCheck(system), max_steps=solver.max_steps)


def _unfinished(traj, initially, t_end, max_steps):
    """(field, message) of a run that ended before the bodies separated for good: the
    field is the limit that stopped it."""
    still = "still in contact" if any(_active_at_end(traj, initially)) else \
        "apart, but a re-contact not yet excluded"
    if traj.end_reason.startswith("step limit"):
        return "solver.max_steps", (f"the run stopped at {traj.times[-1]:.3g} s after "
                                    f"solver.max_steps = {max_steps} steps, with the bodies {still}; "
                                    "raise solver.max_steps (or loosen solver.rtol)")
    if traj.end_reason not in ("time limit", ""):
        return "solver", f"the run stopped at {traj.times[-1]:.3g} s: {traj.end_reason}"
    return "solver.time_limit", (f"the run reached {t_end:.3g} s with the bodies {still}; raise "
                                 "solver.time_limit (or remove it: the default follows the contact time)")


def warm_up(nonlinear: bool = False):
    """Compile the kernel's linear core (and with `nonlinear`, the nonlinear time loop and
    a clamped frame's split modes, `arrowhead.clamped_modes`) or load them from the disk
    cache, with a small run each (`fem-impact compile`)."""
    from fem_impact.scene.loading import load_scene
    simulate(load_scene("axial-free", ["bodies.rod.modes.count=2", "solver.jit=true"]))
    if nonlinear:
        from fem_impact.solvers.kernel.arrowhead import arrowhead_eigen
        simulate(load_scene("transverse-free", ["bodies.beam.modes.count=2", "solver.jit=true"]))
        arrowhead_eigen(np.array([[2.0, 0.5], [0.5, 1.0]]), np.array([0.0, 4.0]))   # a split's types
