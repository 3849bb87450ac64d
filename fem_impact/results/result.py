"""The result of a run: e, post-impact state, contact figures, energy balance."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import NamedTuple

import numpy as np

from fem_impact.model.bodies import FlexibleModel
from fem_impact.contact.hertz import hertz_force
from fem_impact.results.restitution import (kinematic_restitution, normal_relative_velocity,
                                    rigid_model, rigid_velocities)
from fem_impact.results import diagnostics
from fem_impact.results.trust import result_warnings
from fem_impact.results.rigid_equivalent import (body_momenta, energy_balance, reference_point_velocity,
                                         rigid_equivalent_velocities)


@dataclass(frozen=True, repr=False)
class SimulationResult:
    """What `simulate` returns; `to_dict()` is all of it as plain values (`run --json`).
    Its repr is the headline: e, the impact's figures and how the run went.

    e and the contacts' figures (rigid-body-equivalent velocities before and after, peak
    force and indentation, intervals) are evaluated by `simulate`; the figures that read
    the whole run (`bodies`, `energy`, `energy_error`, `conservation`, `warnings`,
    `ledger`, `modes`) at their first reading, from the same run, and kept: a loop that
    reads e only does not pay for them (docs/performance.md, "What a call costs"). It
    pickles whole (a process pool's results: docs/api.md)."""
    scene: str
    e: float
    e_reference_velocities: float
    contacts: dict                   # per contact: e, intervals, peak force ...
    effects: tuple
    effects_omitted: tuple
    solver: dict
    wall_time_s: float               # the run and e, not the figures read later
    system: object = field(repr=False, compare=False)
    trajectory: object = field(repr=False, compare=False)
    impact_index: int = 0
    run: object = field(default=None, repr=False, compare=False)   # what the later figures read (_Run)

    def __repr__(self):
        main = self.main_contact
        e_ref = self.e_reference_velocities
        return (f"SimulationResult(scene={self.scene!r}, e={self.e:.9g}, e_reference_velocities="
                f"{'None' if e_ref is None else format(e_ref, '.9g')}, impacts={main['intervals_count']}, "
                f"peak_force_N={main['peak_force_N']:.6g}, energy_error={self.energy_error:.2g}, "
                f"steps={self.solver['steps']}, compiled={self.solver['compiled']}, "
                f"warnings={len(self.warnings)})")

    @property
    def main_contact(self):
        return self.contacts[self.system.contacts[self.impact_index].name]

    @cached_property
    def bodies(self) -> dict:
        """Per body: rigid-body-equivalent velocity [vx m/s, vy m/s, ω rad/s] before the
        impact and after it, the reference frame's velocity after, the frame drift (rad)."""
        return _bodies(self.system, self.run, self.main_contact)

    @cached_property
    def _energies(self):
        """(total energy at every state J, the energy that moves at t = 0 J)."""
        return _energy_totals(self.system, self.run)

    @cached_property
    def energy(self) -> dict:
        """Final energy terms (J, `energy_balance`) and the initial total."""
        return {**_final_energy(self.system, self.run), "initial_total": float(self._energies[0][0])}

    @cached_property
    def energy_error(self) -> float:
        """Largest departure of the total energy from its start, over the energy that moves."""
        energies, scale = self._energies
        return float(np.max(np.abs(energies - energies[0])) / scale)

    @cached_property
    def conservation(self) -> dict:
        """Relative drift of the momenta the scene conserves (`diagnostics.conservation`)."""
        run = self.run
        return diagnostics.conservation(self.system, _states(run.traj), run.loop_of)

    @cached_property
    def warnings(self) -> tuple:
        """Reasons to distrust the result (fem_impact.results.trust)."""
        return result_warnings(self.system, self.run.form, self.run.y_after, self.energy_error, self.contacts)

    @cached_property
    def ledger(self) -> dict:
        """Where the impact's energy went (`loss_ledger`)."""
        run = self.run
        return loss_ledger(self.system, run.form, run.traj, run.y_after, run.t_after,
                           self._energies[0][0], run.momenta_after)

    @cached_property
    def modes(self) -> dict:
        """Per flexible body, its mode sets and their frequencies (rad/s)."""
        return {m.name: m.mode_summary() for m in self.system.models if isinstance(m, FlexibleModel)}

    def headline(self) -> dict:
        """The scalars `to_dict` starts with: e (both ways), the main contact's impacts,
        duration (s), peak force (N) and indentation (m), the energy error; of the figures
        of the whole run it evaluates the energy totals only (a sweep's row)."""
        main = self.main_contact
        return {
            "scene": self.scene, "e": self.e,
            "e_reference_velocities": self.e_reference_velocities,
            "impacts": main["intervals_count"],
            "contact_duration_s": main["duration_s"],
            "peak_force_N": main["peak_force_N"],
            "peak_indentation_m": main["peak_indentation_m"],
            "energy_error": self.energy_error,
        }

    def to_dict(self) -> dict:
        """All of the result as plain Python values (`run --json`; keys: docs/results.md),
        every figure of the whole run evaluated if it was not yet."""
        return {
            **self.headline(),
            "energy": self.energy, "conservation": self.conservation,
            "effects": list(self.effects), "effects_omitted": list(self.effects_omitted),
            "modes": self.modes, "bodies": self.bodies, "contacts": self.contacts,
            "solver": self.solver, "wall_time_s": self.wall_time_s,
            "warnings": list(self.warnings), "energy_ledger": self.ledger,
        }


class _Run(NamedTuple):
    """What a result's later figures read of its run."""
    form: object
    traj: object                 # the run's own trajectory (a result's may be replaced: history)
    y_after: np.ndarray          # the state at the last separation
    t_after: object              # its time (s), None if the run ended in contact
    momenta_after: list          # `body_momenta` at y_after
    velocities: dict             # rigid-equivalent velocities by time (`_Velocities`)
    velocities_after: list
    loop_of: object              # the run's compiled loops over states, or None


def _intervals(traj, k, initially):
    starts = [0.0] if initially[k] else []
    ends = []
    for t, idx, direction, _ in traj.events:
        if idx == k:
            (starts if direction > 0 else ends).append(t)
    return [[s, ends[j] if j < len(ends) else None] for j, s in enumerate(starts)]


def _state_at(traj, t):
    for te, _, _, y in traj.events:
        if te == t:
            return y
    if t != 0.0:
        return traj.sample([t])[0]
    return traj.state_row(0) if hasattr(traj, "state_row") else traj.states[0]


def _peaks(system, traj, k):
    """Peak indentation (m) and force (N): the kernel's own force representation, or the
    largest indentation on the SciPy path's dense output (`Trajectory.peak_indentation`)."""
    if hasattr(traj, "peaks"):
        return traj.peaks(k)
    contact = system.contacts[k]
    peak = traj.peak_indentation(k, lambda y: contact.indentation(system.models, system.full(y)[0]))
    return float(peak), float(hertz_force(peak, contact.stiffness))


class _Velocities(dict):
    """The bodies' rigid-equivalent velocities at states of the run, by time (s), each
    evaluated once: the contacts and the bodies read the same ones."""

    def __init__(self, system, traj):
        super().__init__()
        self.system, self.traj = system, traj

    def __missing__(self, t):
        y = _state_at(self.traj, t)
        self[t] = rigid_equivalent_velocities(self.system, *self.system.full(y))
        return self[t]


def _contact_summary(system, traj, k, initially, velocities, velocities_after):
    intervals = _intervals(traj, k, initially)
    if not intervals:
        return None
    y_first = _state_at(traj, intervals[0][0])
    q1, qd1 = system.full(y_first)
    model = rigid_model(system, k, q1)
    before = rigid_velocities(system, model, q1, qd1, velocities[intervals[0][0]])
    after = rigid_velocities(system, model, None, None, velocities_after)
    last = [iv[1] for iv in intervals if iv[1] is not None]
    e_ref = None
    if last:
        q_s, qd_s = system.full(_state_at(traj, last[-1]))
        e_ref = -_reference_normal_velocity(system, k, q1, q_s, qd_s) / normal_relative_velocity(model, before)
    indentation, force = _peaks(system, traj, k)
    closed = [iv for iv in intervals if iv[1] is not None]
    return {
        "e": kinematic_restitution(model, before, after),
        "e_reference_velocities": e_ref,
        "intervals": intervals, "intervals_count": len(intervals),
        "duration_s": (closed[-1][1] - intervals[0][0]) if closed else None,
        "time_in_contact_s": sum(iv[1] - iv[0] for iv in closed),
        "peak_force_N": force, "peak_indentation_m": indentation,
        "normal_velocity_before": normal_relative_velocity(model, before),
        "normal_velocity_after": normal_relative_velocity(model, after),
        "rigid_model": {"labels": list(model.labels), "velocity_before": before.tolist(),
                        "velocity_after": after.tolist()},
    }


def _reference_normal_velocity(system, k, q_impact, q, qd):
    """n·(v_B − v_A) with both points moving rigidly with their frames (reference velocities)."""
    contact = system.contacts[k]
    v = []
    for side in (contact.a, contact.b):
        v.append(np.zeros(2) if side.body is None else
                 reference_point_velocity(system, side.body, q, qd, side.material or 0.0,
                                          side.material_y))
    return float(contact.normal(q_impact) @ (v[1] - v[0]))


def summarise(system, form, traj, initially, wall_time) -> SimulationResult:
    """Post-impact values are read at the last separation (right after the impact, as the
    rigid model needs them); the run goes on only to exclude re-contacts."""
    separations = [e for e in traj.events if e[2] < 0]
    y_after = separations[-1][3] if separations else _states(traj)[-1]
    # a nonlinear scene's loops over the states: compiled when its kernel was
    loop_of = None if form.linear or not getattr(traj, "compiled", False) else traj.compiled_loop
    velocities = _Velocities(system, traj)
    momenta_after = body_momenta(system, *system.full(y_after))      # the velocities and the ledger's
    velocities_after = rigid_equivalent_velocities(system, None, None, momenta_after)
    contacts = {}
    for k, c in enumerate(system.contacts):
        summary = _contact_summary(system, traj, k, initially, velocities, velocities_after)
        if summary is not None:
            contacts[c.name] = summary
    names = [c.name for c in system.contacts]
    main = "impact" if "impact" in contacts else next(iter(contacts))
    scene = system.scene
    run = _Run(form, traj, y_after, separations[-1][0] if separations else None,
               momenta_after, velocities, velocities_after, loop_of)
    return SimulationResult(
        scene=scene.name, e=contacts[main]["e"],
        e_reference_velocities=contacts[main]["e_reference_velocities"],
        contacts=contacts,
        effects=tuple(k for k, on in system.effects.items() if on),
        effects_omitted=tuple(k for k, on in system.effects.items() if system.applicable[k] and not on),
        solver={"method": scene.solver.method, "rtol": scene.solver.rtol, "steps": traj.steps,
                "rhs_evaluations": traj.rhs_evaluations, "compiled": bool(getattr(traj, "compiled", False)),
                "end_reason": traj.end_reason,
                "end_time_s": float(traj.times[-1])},
        wall_time_s=wall_time, system=system, trajectory=traj, impact_index=names.index(main), run=run)


def _states(traj):
    """[x, ẋ, dissipated] at every step start and the end, one array read by every
    diagnostic."""
    return traj.state_array if hasattr(traj, "state_array") else np.asarray(traj.states)


def _bodies(system, run, main):
    """`SimulationResult.bodies` of a run whose main contact's summary is `main`."""
    t_first = main["intervals"][0][0]
    last = [iv[1] for iv in main["intervals"] if iv[1] is not None]
    q3, qd3 = system.full(_state_at(run.traj, last[-1])) if last else system.full(run.y_after)
    drift = diagnostics.frame_drifts(system, _states(run.traj))
    return {name: {
        "velocity_before": run.velocities[t_first][i].tolist(),
        "velocity_after": run.velocities_after[i].tolist(),
        "reference_velocity_after": system.block(i, qd3)[:3].tolist(),
        "frame_drift_rad": drift[name],
    } for i, name in enumerate(system.names)}


def _energy_totals(system, run):
    """(total energy at every state, the energy that moves at t = 0), J: relative to the
    latter the gravity potential's arbitrary origin does not scale the error."""
    traj = run.traj
    return diagnostics.energy_totals(system, run.form, _states(traj), getattr(traj, "ledger", None),
                                     run.loop_of, getattr(traj, "modal_states", None))


def _final_energy(system, run):
    """`energy_balance` at the run's last state."""
    ledger, form = getattr(run.traj, "ledger", None), run.form
    return energy_balance(system, _states(run.traj)[-1], None if ledger is None else
                          (form.law, form.law_params, ledger[1][-1], ledger[0][-1]))


def loss_ledger(system, form, traj, y_after, t_after, initial, momenta=None):
    """Where the energy went, at the last separation (J): the rigid-body-equivalent kinetic
    energy left, the vibration (kinetic + strain), plastic work, viscous contact damping and
    modal damping, the balance error, and the share of the rigid model's loss
    ΔT = T₀ − T_rigid (½(1 − e²) m̂ v⁻², paper Eq. 19) each loss explains. `momenta`:
    `body_momenta` at y_after, if already known."""
    ledger = getattr(traj, "ledger", None)
    state = None
    if ledger is not None and t_after is not None:
        j = min(int(np.searchsorted(traj.t0, t_after, side="left")), len(ledger[0]) - 1)
        state = (form.law, form.law_params, ledger[1][j], ledger[0][j])
    terms = energy_balance(system, y_after, state, momenta)
    vibration = terms["vibration_kinetic"] + terms["strain"]
    losses = {"vibration": vibration, "plastic_work": terms["plastic_work"],
              "viscous": terms["viscous"], "modal_damping": terms["dissipated"]}
    loss = initial - terms["gravity_potential"] - terms["rigid_kinetic"] - terms["contact"]
    out = {"initial": float(initial), "rigid_kinetic_after": float(terms["rigid_kinetic"]),
           **{k: float(v) for k, v in losses.items()},
           "balance_error": float(loss - sum(losses.values()))}
    out["share_of_loss"] = {k: (float(v / loss) if loss > 0 else 0.0) for k, v in losses.items()}
    return out
