"""Everything a report shows, computed from the scenes: runs, studies, references, renders.

`report_settings(quick)` says how much (mode counts, meshes); `compute(scenes, settings,
cache, jobs, progress)` runs it and returns a `ReportData`. The expensive simulations of
all studies are first run in parallel into the cache
(`fem_impact.compare.convergence.runs.prefetch`), then every study is assembled from it.
The other costly pieces (each scene's run with its history, the mode cross-validation,
the renders) are cached too (`fem_impact.compare.report.cache`), so a re-run with nothing
changed computes nothing. Each phase reports its progress (`fem_impact.compare.progress`).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field

from fem_impact.compare.references.continuum import (DIRECT_COUNTS, QUICK_DIRECT_COUNTS, axial_problem,
                               continuum_table, pendulum_problem, problem_kind, reference_tasks)
from fem_impact.compare.convergence.study import (attachment_agreement, convergence_study, mesh_study,
                                 mesh_tasks, mode_counts, study_tasks)
from fem_impact.compare.convergence.runs import flexible_body, prefetch, scene_key
from fem_impact.compare.progress import Progress
from fem_impact.compare.report import cache as artefacts
from fem_impact.compare.report.deps import renders_unavailable
from fem_impact.compare.report.history import extended_history, history_from_record, history_record
from fem_impact.compare.report.modes_renders import (crossval_artefacts, mode_reports_of,
                                                     render_artefacts, renders_of)
from fem_impact import load_scene, simulate

PAPER_SCENES = ("axial-free", "axial-rigid", "transverse-free", "transverse-rigid")
HISTORY_CONTACT_TIMES = 10.0      # history window: this many contact durations
HISTORY_SAMPLES = 600


@dataclass(frozen=True)
class ReportSettings:
    """Sizes of a report. Per kind ('axial' bars, 'transverse' beams): largest analytic
    and FE mode counts; n_min the smallest; the mesh study uses mesh_count FE modes on
    mesh_elements uniform meshes; direct_counts the full-FE meshes; crossval_count the
    modes of the FE-vs-analytic tables. study_rtol is the tolerance of the convergence
    studies' runs per kind (None: the scene's own): for the rod, at the default method's
    1e-6 the error in e (~1e-9) is as large as the change of e between the last counts of
    its clamped–free modes, which spoils the fit of e(n); at 1e-8 it is ~1e-11
    (tests/validation/test_kernel.py). The beams' e(n) still changes by ≥ 1e-8 there."""
    quick: bool
    analytic_n_max: dict
    fe_n_max: dict
    n_min: int
    mesh_count: int
    mesh_elements: tuple
    direct_counts: dict
    wave_rtol: float
    crossval_count: int
    study_rtol: dict = field(default_factory=lambda: {"axial": 1e-8, "transverse": None})

    def to_dict(self) -> dict:
        return asdict(self)


def report_settings(quick: bool = False) -> ReportSettings:
    if quick:
        return ReportSettings(True, {"axial": 64, "transverse": 32}, {"axial": 64, "transverse": 32},
                              4, 8, (8, 16, 32, 64), dict(QUICK_DIRECT_COUNTS), 1e-12, 10)
    return ReportSettings(False, {"axial": 400, "transverse": 200}, {"axial": 200, "transverse": 100},
                          1, 30, (16, 32, 64, 128, 256), dict(DIRECT_COUNTS), 1e-12, 30)


def size_kind(scene) -> str:
    """'axial' for a bar family, 'transverse' for a beam family (sets the study sizes)."""
    return "axial" if scene.bodies[flexible_body(scene)].modes.family.startswith("bar") \
        else "transverse"


@dataclass
class SceneData:
    name: str                     # as given (built-in name or file)
    scene: object                 # validated Scene
    kind: str                     # size kind
    problem: str | None           # continuum problem kind, if any
    result_dict: dict = None      # SimulationResult.to_dict() at the scene's own settings
    history: object = None
    study: object = None          # analytic-mode ConvergenceStudy
    fe_study: object = None
    mesh: object = None
    timings: dict = field(default_factory=dict)


@dataclass
class ReportData:
    settings: ReportSettings
    scenes: list
    agreements: list
    tables: dict
    mode_reports: list
    renders: list                 # (name, png bytes, caption)
    notes: list                   # what could not be done, and why
    timings: dict
    cache_stats: dict = field(default_factory=dict)   # kind -> {"reused", "computed"}
    renders_skipped: str = ""     # why there are no renders, if skipped on purpose
    store: object = None          # the Artifacts cache of this report
    command: str = ""
    jobs: int = 1

    def figure(self, draw, *args) -> bytes:
        """PNG of `draw(*args)` (a `figures` function), cached by a digest of its data."""
        if self.store is None:
            return draw(*args)
        key = artefacts.artifact_key("figure", (draw.__name__, artefacts.data_digest(args)),
                                     modules=artefacts.FIGURE_MODULES, packages=("matplotlib",))
        return self.store.png("figures", key, lambda: draw(*args))


def scene_data(name) -> SceneData:
    """Validate a scene for the report (SceneError / ValueError on bad input)."""
    scene = load_scene(name)
    return SceneData(name, scene, size_kind(scene), problem_kind(scene))


def _tasks(sd: SceneData, s: ReportSettings):
    counts = mode_counts(s.analytic_n_max[sd.kind], s.n_min)
    fe_counts = mode_counts(s.fe_n_max[sd.kind], s.n_min)
    tol = _study_overrides(s, sd.kind)
    return (study_tasks(sd.name, counts, overrides=tol) + study_tasks(sd.name, fe_counts, source="fe", overrides=tol)
            + mesh_tasks(sd.name, s.mesh_count, s.mesh_elements, overrides=tol))


def _study_overrides(s: ReportSettings, kind: str) -> tuple:
    rtol = s.study_rtol.get(kind)
    return () if rtol is None else (f"solver.rtol={rtol!r}",)


def _count_keys(cache, prefix=""):
    return sum(1 for k in cache.runs if k.startswith(prefix))


def _side_tasks(data, settings):
    """What the report computes besides the runs, in the same pool: the continuum
    references, the cached artefacts of the sections beyond the paper, each scene's run
    with its history, the mode cross-validation and the renders (each longer than most
    runs; in the pool they no longer wait for the runs to end on one core)."""
    from fem_impact.compare.report import beyond, theories
    tasks = [t for kind, params in _problems(data) for t in reference_tasks(
        kind, params, settings.direct_counts[kind], settings.wave_rtol)]
    longest = theories.artefacts_of(settings.quick)           # ~20 s of CPU: started first
    cached = beyond.artefacts_of(settings.quick) + [scene_run_artefact(sd) for sd in data] \
        + [a for _, a in crossval_artefacts(data, settings)] \
        + ([] if renders_unavailable() else [a for _, a, _ in render_artefacts(data)])
    return [a.side_task() for a in longest] + tasks + [a.side_task() for a in cached]


def _problems(data):
    """[(continuum problem kind, its parameters)] of the report's scenes, axial first."""
    out = []
    for kind in ("axial", "transverse"):
        members = [sd for sd in data if sd.problem == kind]
        if members:
            out.append((kind, (axial_problem if kind == "axial" else pendulum_problem)(members[0].scene)))
    return out


def _simulations(data, settings, cache, jobs, progress, store, notes):
    tasks = [task for sd in data for task in _tasks(sd, settings)]
    before = _count_keys(cache)
    for error in prefetch(tasks, cache, jobs, progress.bar, side=_side_tasks(data, settings),
                          computed=store.prefetched):
        notes.append(f"failed in the parallel phase (computed again below): {error}")
    computed = _count_keys(cache) - before - len(store.prefetched)
    unique = len({(scene, tuple(o)) for scene, o in tasks})
    store.count("simulations", reused=max(unique - computed, 0), computed=computed)


def scene_run_record(scene) -> dict:
    """The scene's own result (as a dict) and its extended history (the costly part:
    `HISTORY_CONTACT_TIMES` contact durations sampled `HISTORY_SAMPLES` times)."""
    result = simulate(scene)
    duration = result.to_dict()["contact_duration_s"] or result.trajectory.times[-1]
    h = extended_history(result, HISTORY_CONTACT_TIMES * duration, HISTORY_SAMPLES)
    return {"result": result.to_dict(), "history": history_record(h)}


def scene_run_artefact(sd) -> artefacts.Artefact:
    key = artefacts.artifact_key("history", (scene_key(sd.scene), HISTORY_CONTACT_TIMES,
                                             HISTORY_SAMPLES),
                                 modules=("fem_impact.compare.report.history",))
    return artefacts.Artefact("scene runs", key, scene_run_record, (sd.scene,))


def _scene_run(sd, store):
    record = store.artefact(scene_run_artefact(sd))
    sd.result_dict, sd.history = record["result"], history_from_record(record["history"])


def _studies(sd, settings, cache, notes):
    tol = _study_overrides(settings, sd.kind)
    sd.study = convergence_study(sd.name, mode_counts(settings.analytic_n_max[sd.kind],
                                                      settings.n_min), cache=cache,
                                 overrides=tol, progress=False)
    sd.fe_study = convergence_study(sd.name, mode_counts(settings.fe_n_max[sd.kind],
                                                         settings.n_min),
                                    source="fe", cache=cache, overrides=tol, progress=False)
    sd.mesh = mesh_study(sd.name, settings.mesh_count, settings.mesh_elements,
                         cache=cache, overrides=tol, progress=False)
    notes += [f"{s.label}: {s.truncated}" for s in (sd.study, sd.fe_study) if s.truncated]


def _agreements(data):
    out = []
    for i, a in enumerate(data):
        for b in data[i + 1:]:
            if a.problem and a.problem == b.problem:
                for source in ("study", "fe_study"):
                    out.append(attachment_agreement(getattr(a, source), getattr(b, source)))
    return out


def _continuum(data, settings, cache, progress, store):
    problems = _problems(data)
    kinds = [kind for kind, _ in problems]
    before = _count_keys(cache, "ref-") - sum(1 for k in store.prefetched if k.startswith("ref-"))
    tables = {}
    with progress.phase("continuum references (full FE model, wave)", len(kinds)) as phase:
        for kind, params in problems:
            members = [sd for sd in data if sd.problem == kind]
            studies = [sd.study for sd in members] + [sd.fe_study for sd in members]
            tables[kind] = continuum_table(kind, params, studies,
                                           direct_counts=settings.direct_counts[kind],
                                           wave_rtol=settings.wave_rtol, cache=cache)
            phase.update(kind)
    computed = _count_keys(cache, "ref-") - before
    references = sum(1 + (k == "axial") for k in kinds)
    store.count("continuum references", reused=references - computed, computed=computed)
    return tables


def compute(scenes, settings: ReportSettings, cache, jobs: int = 1, progress=None) -> ReportData:
    """Run everything the report shows for `scenes` (names or TOML paths); progress: a
    `fem_impact.compare.progress.Progress` (None: quiet)."""
    progress = progress or Progress(quiet=True)
    start = time.perf_counter()
    data = [scene_data(name) for name in scenes]
    notes, timings, store = [], {}, artefacts.Artifacts(cache)
    t = time.perf_counter()
    _simulations(data, settings, cache, jobs, progress, store, notes)
    timings["simulations (parallel phase)"] = time.perf_counter() - t
    t = time.perf_counter()
    with progress.phase("each scene's run, history and studies", len(data)) as phase:
        for sd in data:
            t_scene = time.perf_counter()
            _scene_run(sd, store)
            sd.timings["run + history"] = time.perf_counter() - t_scene
            t_scene = time.perf_counter()
            _studies(sd, settings, cache, notes)
            sd.timings["studies (from cache)"] = time.perf_counter() - t_scene
            cache.save()
            phase.update(sd.scene.name)
    timings["scene runs and studies"] = time.perf_counter() - t
    agreements = _agreements(data)
    t = time.perf_counter()
    tables = _continuum(data, settings, cache, progress, store)
    cache.save()
    timings["continuum references"] = time.perf_counter() - t
    t = time.perf_counter()
    mode_reports = mode_reports_of(data, settings, notes, progress, store)
    timings["mode cross-validation"] = time.perf_counter() - t
    t = time.perf_counter()
    skipped = renders_unavailable()
    renders = [] if skipped else renders_of(data, notes, progress, store)
    timings["renders"] = time.perf_counter() - t
    cache.save()
    timings["total compute"] = time.perf_counter() - start
    return ReportData(settings, data, agreements, tables, mode_reports, renders, notes, timings,
                      cache_stats=store.stats, renders_skipped=skipped, store=store, jobs=jobs)
