"""The continuum-reference table: e∞ of one impact problem from every independent route.

Routes (each e∞ with its own error estimate):

* modal, analytic modes, per attachment: `fem_impact.compare.convergence.study.convergence_study`,
  extrapolated in the mode count (free and rigid attachment are separate rows);
* modal, FE modes (`source = "fe"`), extrapolated the same way;
* full FE model, no modal truncation: `fem_impact.compare.references.direct_fe.direct_fe_convergence`
  (Richardson in h, Δt-extrapolated);
* axial only: the d'Alembert wave solution `fem_impact.compare.references.wave.wave_solution`.

The reference problems (`AxialImpact`, `PendulumImpact`) are built from the scene
(`axial_problem`, `pendulum_problem`), so a user's change of the scene reaches the
references too. Two rows agree if |e∞,i − e∞,j| ≤ err_i + err_j.
"""

from __future__ import annotations

import functools
import hashlib
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from fem_impact.compare.convergence.runs import SideTask, code_fingerprint, flexible_body
from fem_impact.compare.references.problems import AxialImpact, PendulumImpact
from fem_impact import load_scene
from fem_impact.scene.description import RigidBody

AGREEMENT_FLOOR = 1e-4          # the floor: all routes within 1e-4 of each other
DIRECT_COUNTS = {"axial": (50, 100, 200, 400, 800), "transverse": (25, 50, 100, 200, 400)}
QUICK_DIRECT_COUNTS = {"axial": (25, 50, 100), "transverse": (16, 32, 64)}


def problem_kind(scene) -> str | None:
    """'axial' (rigid striker on a bar end), 'transverse' (pinned beam on a stop) or None."""
    try:
        body = scene.bodies[flexible_body(scene)]
    except ValueError:
        return None
    contacts = list(scene.contacts.values())
    if len(contacts) != 1:
        return None
    if body.modes.family.startswith("bar"):
        others = [b for b in contacts[0].bodies if b != body.name]
        if len(others) == 1 and isinstance(scene.bodies.get(others[0]), RigidBody):
            return "axial"
    elif {"x", "y"} <= set(body.held) and "ground" in contacts[0].bodies:
        return "transverse"
    return None


def axial_problem(scene) -> AxialImpact:
    """The axial reference problem of a scene: rigid striker on the end x = 0 of a rod."""
    if isinstance(scene, str):
        scene = load_scene(scene)
    if problem_kind(scene) != "axial":
        raise ValueError(f"scene {scene.name!r} is not an axial impact of a rigid striker on "
                         "the end of a bar")
    rod = scene.bodies[flexible_body(scene)]
    contact = next(iter(scene.contacts.values()))
    striker = scene.bodies[[b for b in contact.bodies if b != rod.name][0]]
    n = np.asarray(contact.normal, float)
    sign = 1.0 if contact.bodies[0] == striker.name else -1.0
    speed = sign * float(n @ (np.asarray(striker.velocity) - np.asarray(rod.velocity)))
    if contact.position not in (0.0, None) or any(rod.velocity) or rod.angular_velocity:
        raise ValueError(f"scene {scene.name!r}: the references assume the striker hits the "
                         "rod end x = 0 with the rod at rest")
    return AxialImpact(striker_mass=striker.mass, striker_speed=speed, length=rod.length,
                       area=rod.area, density=rod.density, youngs_modulus=rod.youngs_modulus,
                       stiffness=contact.stiffness)


def pendulum_problem(scene) -> PendulumImpact:
    """The transverse reference problem of a scene: pinned beam rotating into a stop."""
    if isinstance(scene, str):
        scene = load_scene(scene)
    if problem_kind(scene) != "transverse":
        raise ValueError(f"scene {scene.name!r} is not a pinned beam striking a fixed stop")
    beam = scene.bodies[flexible_body(scene)]
    contact = next(iter(scene.contacts.values()))
    if beam.moment_of_inertia is not None and not math.isclose(
            beam.moment_of_inertia, beam.mass * beam.length ** 2 / 3, rel_tol=1e-9):
        raise ValueError(f"scene {scene.name!r}: moment_of_inertia overrides ρAL³/3; the "
                         "continuum references derive I_O from the beam")
    return PendulumImpact(length=beam.length, mass=beam.mass, area=beam.area,
                          second_moment=beam.second_moment_of_area,
                          youngs_modulus=beam.youngs_modulus,
                          contact_position=contact.position,
                          angular_speed=abs(beam.angular_velocity), stiffness=contact.stiffness)


@dataclass(frozen=True)
class RouteEstimate:
    """One row: e∞ ± error_estimate from one route, how (detail) and its cost (s)."""
    route: str
    e_inf: float
    error_estimate: float
    detail: str
    wall_time_s: float

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class ContinuumTable:
    """All routes of one problem; pairwise agreement within the error estimates.

    spread: max − min of e∞; agree: every pair within err_i + err_j;
    within_floor: spread ≤ AGREEMENT_FLOOR (1e-4).
    """
    problem: str
    parameters: dict
    rows: tuple
    pairs: tuple

    @property
    def spread(self) -> float:
        values = [r.e_inf for r in self.rows]
        return float(max(values) - min(values))

    @property
    def agree(self) -> bool:
        return all(p["agree"] for p in self.pairs)

    @property
    def within_floor(self) -> bool:
        return self.spread <= AGREEMENT_FLOOR

    def to_dict(self) -> dict:
        return {"problem": self.problem, "parameters": self.parameters,
                "rows": [r.to_dict() for r in self.rows], "pairs": list(self.pairs),
                "spread": self.spread, "agree": self.agree, "within_floor": self.within_floor,
                "floor": AGREEMENT_FLOOR}


def study_estimate(study) -> RouteEstimate:
    """A row from a `ConvergenceStudy` (modal route)."""
    fit = study.extrapolation
    attachment = "rigid" if study.family in ("bar-clamped-free", "beam-cantilever") else "free"
    source = "analytic modes" if study.source == "analytic" else f"FE modes ({study.element})"
    detail = (f"{study.family}, n = {study.counts[0]}…{study.counts[-1]}, fit on "
              f"{list(fit.used)}, p = {fit.rate:.3f}")
    return RouteEstimate(f"{source}, {attachment} attachment", fit.e_inf, fit.error_estimate,
                         detail, study.wall_time_s)


def _cached(cache, key, compute):
    record = cache.get(key) if cache is not None else None
    if record is None:
        record = compute()
        if cache is not None:
            cache.put(key, record)
    return RouteEstimate(**record)


def _key(*parts) -> str:
    """Cache key of a reference row: its inputs, the engine's `code_fingerprint()` and the
    source of the reference solvers (this folder), so that an edit of either recomputes."""
    text = repr((parts, code_fingerprint(), _reference_source()))
    return "ref-" + hashlib.sha256(text.encode()).hexdigest()[:20]


@functools.lru_cache(maxsize=1)
def _reference_source() -> str:
    digest = hashlib.sha256()
    for path in sorted(Path(__file__).parent.glob("*.py")):
        digest.update(path.name.encode() + path.read_bytes())
    return digest.hexdigest()[:20]


def direct_fe_estimate(problem: str, parameters, element_counts=None, cache=None) -> RouteEstimate:
    """Full FE model row: Richardson-extrapolated e∞ on `element_counts` (geometric)."""
    counts = tuple(element_counts or DIRECT_COUNTS[problem])
    return _cached(cache, _key("direct", problem, parameters, counts),
                   lambda: _direct_record(problem, parameters, counts))


def _direct_record(problem, parameters, counts) -> dict:
    from fem_impact.compare.references.direct_fe import direct_fe_convergence
    start = time.perf_counter()
    conv = direct_fe_convergence(problem, counts, parameters=parameters)
    element = "P2" if problem == "axial" else "Hermite"
    return RouteEstimate(
        "full FE model (no modal truncation)", float(conv.e_extrapolated),
        float(conv.error_estimate),
        f"{element}, N = {counts[0]}…{counts[-1]} elements, Richardson in h, rate "
        f"{conv.rate:.2f}, Δt-extrapolated", time.perf_counter() - start).to_dict()


def wave_estimate(parameters: AxialImpact, rtol: float = 1e-12, cache=None) -> RouteEstimate:
    """d'Alembert wave solution row (axial only)."""
    return _cached(cache, _key("wave", parameters, rtol), lambda: _wave_record(parameters, rtol))


def _wave_record(parameters, rtol) -> dict:
    from fem_impact.compare.references.wave import wave_solution
    start = time.perf_counter()
    p = parameters
    w = wave_solution(p.striker_mass, p.striker_speed, p.length, p.density, p.area,
                      p.youngs_modulus, p.stiffness, rtol=rtol, samples=3)
    return RouteEstimate("wave solution (d'Alembert, exact rod)", float(w.e),
                         float(w.e_error_estimate),
                         f"DOP853 rtol {rtol:g}, {w.contact_intervals} contact phase(s)",
                         time.perf_counter() - start).to_dict()


def reference_tasks(problem: str, parameters, direct_counts=None, wave_rtol: float = 1e-12) -> list:
    """The reference rows of `continuum_table` as `SideTask`s (same keys), to compute beside
    the runs in the report's pool."""
    counts = tuple(direct_counts or DIRECT_COUNTS[problem])
    tasks = [SideTask(_key("direct", problem, parameters, counts), f"full FE model ({problem})",
                      _direct_record, (problem, parameters, counts))]
    if problem == "axial":
        tasks.append(SideTask(_key("wave", parameters, wave_rtol), "wave solution",
                              _wave_record, (parameters, wave_rtol)))
    return tasks


def agreement(rows) -> tuple:
    """Pairwise |Δe∞| against err_i + err_j."""
    out = []
    for i, a in enumerate(rows):
        for b in rows[i + 1:]:
            diff = abs(a.e_inf - b.e_inf)
            bound = a.error_estimate + b.error_estimate
            out.append({"a": a.route, "b": b.route, "difference": diff,
                        "combined_error": bound, "agree": bool(diff <= bound)})
    return tuple(out)


def continuum_table(problem: str, parameters, studies=(), *, direct_counts=None,
                    wave_rtol: float = 1e-12, cache=None) -> ContinuumTable:
    """The side-by-side table of `problem` ('axial' or 'transverse').

    parameters: the AxialImpact / PendulumImpact (from `axial_problem(scene)` etc.);
    studies: ConvergenceStudy objects of scenes of this problem (modal rows);
    direct_counts: element counts of the full-FE study (default DIRECT_COUNTS).
    """
    if problem not in DIRECT_COUNTS:
        raise ValueError(f"problem must be 'axial' or 'transverse', got {problem!r}")
    rows = [study_estimate(s) for s in studies]
    rows.append(direct_fe_estimate(problem, parameters, direct_counts, cache))
    if problem == "axial":
        rows.append(wave_estimate(parameters, wave_rtol, cache))
    return ContinuumTable(problem, asdict(parameters), tuple(rows), agreement(rows))
