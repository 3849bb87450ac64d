"""Direct time integration of the full FE models: the modal-truncation-free reference for e.

(A) axial: P1/P2 Lagrange bar (free–free) plus the striker as an extra mass DOF.
(B) transverse: Hermite Euler–Bernoulli pendulum pinned at x = 0 ('u' held, slope free)
    striking a fixed rigid stop at L1. Linear beam theory about the initial position: the
    beam turns by θ ~ ω⁻·t_contact ≈ 1.3e-3 rad during contact, so the geometric terms
    neglected are of relative size θ²/2 ~ 1e-6 (contact kinematics, paper Eq. 31:
    cos θ ≈ 1, sin θ ≈ θ; the deformed inertia ∫ρA w² is ~1e-7 of I_O) and
    ρAω²L⁴/EI ≈ 2e-4 (centrifugal stiffening / softening from the rigid rotation, as a
    fraction of the lowest bending stiffness). Their effect on e, measured by adding the
    steady-spin stiffness at ω⁻ (`spin=` option; ω² only falls during the impact), is
    Δe ≈ 3.6e-7.

Both are marched with the trapezoidal rule (`fem_impact.compare.references.newmark`). "Separation for good":
with F = 0 the rigid part of the motion (rod translation + striker, or beam rotation) is
exactly linear in t and the vibration energy E_vib is constant, so the vibration at the
contact DOF is bounded by √(2 E_vib c) (c the inertia-relief compliance, `FEModel`). Once
the rigid-equivalent gap opens (approach rate ≤ 0) and exceeds that bound, no further
contact is possible within linear theory; the run stops there. e is Eq. 21 in the form
e = −γ̇_RB⁺/γ̇_RB⁻, γ̇_RB the rate of the indentation carried by the rigid-equivalent motion:
(V₂⁺ − V₁⁺)/v⁻ for (A), −ω⁺/ω⁻ for (B) with ω = H_O/I_O.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from fem_impact.compare.references.fe_matrices import FEModel, beam_model, rod_model
from fem_impact.compare.references.newmark import integrate_contact
from fem_impact.compare.references.problems import AxialImpact, PendulumImpact

PROBLEMS = {"axial": AxialImpact, "transverse": PendulumImpact}
# Δt (s): ~1/2000 of the contact duration (0.19 ms for A, 0.12 ms for B)
DEFAULT_TIME_STEP = {"axial": 1e-7, "transverse": 5e-8}


@dataclass(frozen=True)
class DirectFEResult:
    """One direct-FE run (SI units).

    e                   kinematic coefficient of restitution (Eq. 21 with V_RB), with the
                        V_RB⁺ from impulse–momentum (see `_after_impulse`)
    e_from_momenta      the same from the final momenta rᵀMv (differs by round-off only)
    velocities_after    rigid-equivalent velocities after separation: {'striker', 'rod'}
                        (m/s) for (A), {'beam'} ω = H_O/I_O (rad/s) for (B)
    contact_duration    time from first contact (t = 0) to the last separation (s)
    contact_intervals   number of separate contact phases;  peak_force (N)
    energy_error        max |E(t) − E₀| / E₀ over the run (trapezoidal rule + Hertz)
    end_time            when separation for good was established (s)
    times, force        per-step history (s, N);  runtime wall-clock (s)
    """

    problem: str
    elements: int
    dofs: int
    time_step: float
    e: float
    e_from_momenta: float
    velocities_after: dict
    contact_duration: float
    contact_intervals: int
    peak_force: float
    energy_error: float
    end_time: float
    runtime: float
    times: np.ndarray = field(repr=False)
    force: np.ndarray = field(repr=False)


def _rigid_split(model: FEModel, u):
    """(rigid coordinate q = rᵀMu/rᵀMr, indentation carried by rigid + striker motion)."""
    q = float(model.rigid_momentum @ u) / model.rigid_mass
    gamma = -float(model.load @ (model.rigid_mode * q + _striker_part(model, u)))
    return q, gamma


def _after_impulse(model: FEModel, impulse):
    """Rigid-equivalent velocities after a contact impulse (N·s), from impulse–momentum.

    Exact for the discrete scheme (the trapezoidal rule conserves rᵀMv up to F), and free
    of the round-off torque rᵀK u (K r vanishes only to round-off in the assembly).
    """
    v = model.velocity0 + impulse * _striker_part(model, model.load) / model.mass.diagonal()
    q_dot = float(model.rigid_momentum @ model.velocity0) / model.rigid_mass
    q_dot += impulse * float(model.rigid_mode @ model.load) / model.rigid_mass
    return model.rigid_mode * q_dot + _striker_part(model, v), q_dot


def _striker_part(model: FEModel, u):
    s = u.copy()
    s[model.body_dofs] = 0.0
    return s


def _vibration_energy(model: FEModel, u, v):
    """Energy of the body minus the kinetic energy of its rigid-equivalent motion (J)."""
    vb = v - _striker_part(model, v)
    q_dot = float(model.rigid_momentum @ vb) / model.rigid_mass
    return max(0.5 * vb @ (model.mass @ vb) + 0.5 * u @ (model.stiffness @ u)
               - 0.5 * model.rigid_mass * q_dot**2, 0.0)


def _run(name: str, model: FEModel, problem, elements, time_step, max_time,
         linger) -> DirectFEResult:
    approach = _rigid_split(model, model.velocity0)[1]           # γ̇_RB⁻ > 0

    separated = []

    def done(t, u, v, force):
        if separated:
            return t >= separated[0] + linger
        if force > 0.0:
            return False
        rate = _rigid_split(model, v)[1]
        if rate > 0.0:
            return False
        bound = np.sqrt(2.0 * _vibration_energy(model, u, v) * model.compliance)
        if _rigid_split(model, u)[1] + bound < 0.0:
            separated.append(t)
        return bool(separated) and linger <= 0.0

    start = time.perf_counter()
    hist = integrate_contact(model, problem.stiffness, time_step, done,
                             max_steps=int(np.ceil(max_time / time_step)))
    runtime = time.perf_counter() - start
    dt_f = np.diff(hist.times) * 0.5 * (hist.force[1:] + hist.force[:-1])
    v_rb, q_dot = _after_impulse(model, float(np.sum(dt_f)))  # trapezoidal = the scheme's
    rate_after = _rigid_split(model, v_rb)[1]
    if name == "axial":
        after = {"striker": float(v_rb[-1]), "rod": q_dot}
    else:
        after = {"beam": q_dot}
    on = hist.force > 0.0
    starts = np.count_nonzero(on[1:] & ~on[:-1]) + int(on[0])
    last = hist.times[np.nonzero(on)[0][-1] + 1] if on.any() else 0.0
    return DirectFEResult(
        problem=name, elements=elements, dofs=model.mass.shape[0], time_step=time_step,
        e=-rate_after / approach, e_from_momenta=-_rigid_split(model, hist.velocity)[1] / approach,
        velocities_after=after, contact_duration=float(last),
        contact_intervals=int(max(starts, 1)), peak_force=float(hist.force.max()),
        energy_error=float(np.max(np.abs(hist.energy - hist.energy[0])) / hist.energy[0]),
        end_time=float(separated[0]), runtime=runtime, times=hist.times, force=hist.force)


def direct_fe_axial(elements: int = 200, time_step: float = 1e-7, *, degree: int = 2,
                    parameters: AxialImpact | None = None, max_time: float = 5e-3,
                    linger: float = 0.0) -> DirectFEResult:
    """Problem (A): rigid mass on a free–free rod, `elements` P1/P2 bar elements.

    time_step Δt (s); degree 1 or 2 (Lagrange); parameters: the problem (default paper §5.1);
    max_time (s): give up (RuntimeError) if no separation for good by then; linger (s):
    keep integrating this long after separation for good (a check of the criterion).
    """
    problem = parameters or AxialImpact()
    _check_step(time_step)
    return _run("axial", rod_model(problem, elements, degree), problem, elements,
                time_step, max_time, linger)


def direct_fe_transverse(elements: int = 100, time_step: float = 5e-8, *,
                         parameters: PendulumImpact | None = None, max_time: float = 5e-3,
                         linger: float = 0.0, spin: float = 0.0) -> DirectFEResult:
    """Problem (B): pinned Hermite beam on a rigid stop, `elements` beam elements.

    time_step Δt (s); parameters: the problem (default paper §5.2); max_time, linger (s) as
    for (A); spin Ω (rad/s): probe of the neglected rotation terms (see `beam_model`).
    """
    problem = parameters or PendulumImpact()
    _check_step(time_step)
    return _run("transverse", beam_model(problem, elements, spin), problem, elements,
                time_step, max_time, linger)


def _check_step(time_step):
    if not (np.isfinite(time_step) and time_step > 0):
        raise ValueError(f"time_step must be a positive number of seconds, got {time_step}")


@dataclass(frozen=True)
class ConvergenceResult:
    """e on a geometric sequence of refinements, with Richardson extrapolation.

    parameter      'h' (element size, m) or 'dt' (time step, s);  values: that sequence
    e              e per refinement;  rate: observed order p from the last three
    e_extrapolated e∞ = e_n + (e_n − e_{n−1})/(r^p − 1)
    time_error     mesh studies only: residual time-discretisation error of the finest
                   mesh's Δt-extrapolated e (from a Δt/4 run), else 0
    error_estimate |e∞ − e_n| + time_error: the size of the Richardson correction
                   (conservative for e∞) plus what the time extrapolation leaves
    """

    parameter: str
    values: np.ndarray
    e: np.ndarray
    rate: float
    e_extrapolated: float
    error_estimate: float
    time_error: float = 0.0
    runs: tuple = field(default=(), repr=False)


def richardson(values, e):
    """(rate p, e∞, |e∞ − e_n|) from the last three entries of a geometric refinement.

    If the last difference is not smaller than the one before (round-off or time-error
    floor), e∞ is not extrapolated: e∞ = e_n with the estimate |d₁| + |d₂|.
    """
    values, e = np.asarray(values, float), np.asarray(e, float)
    if values.size < 3:
        raise ValueError("need at least three refinements for an observed rate")
    h1, h2, h3 = values[-3:]
    ratio = h1 / h2
    if not np.isclose(h2 / h3, ratio, rtol=1e-9) or ratio <= 1:
        raise ValueError(f"refinements must be geometric and decreasing, got {values[-3:]}")
    d1, d2 = e[-2] - e[-3], e[-1] - e[-2]
    if d2 == 0.0:
        return np.inf, float(e[-1]), 0.0
    rate = float(np.log(abs(d1 / d2)) / np.log(ratio))
    if abs(d2) >= abs(d1):              # not converging (noise floor): do not extrapolate
        return rate, float(e[-1]), float(abs(d1) + abs(d2))
    correction = d2 / (ratio**rate - 1.0)
    return rate, float(e[-1] + correction), float(abs(correction))


def direct_fe_convergence(problem: str, element_counts, time_step: float | None = None, *,
                          time_extrapolation: bool = True, **options) -> ConvergenceResult:
    """Mesh study: e for each element count (geometric sequence), rate and e∞.

    problem: 'axial' or 'transverse'; time_step Δt (s), the same on every mesh (default
    DEFAULT_TIME_STEP). time_extrapolation: per mesh, also run Δt/2 and use the
    second-order Richardson value (4 e(Δt/2) − e(Δt))/3 (the trapezoidal rule's observed
    order is 2, see `direct_fe_time_convergence`), so the study sees the mesh error only;
    the finest mesh is also run at Δt/4 to measure what that leaves (`time_error`).
    Other options go to direct_fe_axial / direct_fe_transverse.
    """
    runner = _runner(problem)
    dt = time_step if time_step is not None else DEFAULT_TIME_STEP[problem]
    runs = [tuple(runner(int(n), time_step=dt / 2**j, **options)
                  for j in range(2 if time_extrapolation else 1)) for n in element_counts]
    values = [(4.0 * r[1].e - r[0].e) / 3.0 if time_extrapolation else r[0].e for r in runs]
    time_error = 0.0
    if time_extrapolation:
        finest = runs[-1] + (runner(int(element_counts[-1]), time_step=dt / 4, **options),)
        runs[-1] = finest
        time_error = abs((4.0 * finest[2].e - finest[1].e) / 3.0 - values[-1])
    length = (options.get("parameters") or PROBLEMS[problem]()).length
    h = length / np.asarray(element_counts, float)
    rate, e_inf, correction = richardson(h, values)
    return ConvergenceResult("h", h, np.array(values), rate, e_inf, correction + time_error,
                             time_error, tuple(runs))


def direct_fe_time_convergence(problem: str, elements: int, time_steps,
                               **options) -> ConvergenceResult:
    """Time-step study on one mesh: e for each Δt (geometric sequence), rate and e∞."""
    runner = _runner(problem)
    runs = tuple(runner(elements, time_step=float(dt), **options) for dt in time_steps)
    e = [r.e for r in runs]
    return ConvergenceResult("dt", np.asarray(time_steps, float), np.array(e),
                             *richardson(time_steps, e), runs=runs)


def _runner(problem: str):
    runners = {"axial": direct_fe_axial, "transverse": direct_fe_transverse}
    if problem not in runners:
        raise ValueError(f"problem must be one of {', '.join(runners)}, got {problem!r}")
    return runners[problem]
