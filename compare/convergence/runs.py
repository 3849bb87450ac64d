"""Running, caching and showing progress of the many simulations of a convergence study.

`run_scene(scene, overrides, cache)` -> `ModeRun`, simulated or taken from the cache.
A run's key is a hash of the validated scene (every field, the overrides applied) and of
the code that computes it (`code_fingerprint`: the source of modal and fem_impact, the
shipped meshes, and the numpy/scipy/scikit-fem versions), so a cached e is reused only
for an identical scene computed by identical code. `RunCache` keeps
the runs in one JSON file, written atomically (temp file, then replace), with a digest of
each record: a record that does not match its digest, and a file that is not the JSON
object `RunCache.save` writes, are dropped when read (`read_records`) and computed again.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import sys
from dataclasses import asdict, dataclass
from importlib import resources
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Callable

import numpy as np

from fem_impact import load_scene, simulate
from fem_impact.outputs.atomic import atomic_path
from fem_impact.compare.progress import ProgressBar
from fem_impact.scene.description import FlexibleBody


def flexible_body(scene) -> str:
    """Name of the scene's (first) flexible body; ValueError if it has none."""
    for name, body in scene.bodies.items():
        if isinstance(body, FlexibleBody):
            return name
    raise ValueError(f"scene {scene.name!r} has no flexible body: nothing to converge")


@dataclass(frozen=True)
class ModeRun:
    """One simulation of a convergence study (e dimensionless, wall time s)."""
    count: int
    e: float
    wall_time_s: float
    energy_error: float
    steps: int
    source: str
    element: str | None
    elements: int | None
    rtol: float
    method: str
    key: str
    e_spread: float | None = None     # max − min of e read after the last separation
    frame_drift_rad: float | None = None   # rotation stored in the modal coordinates (max)
    cached: bool = False

    def to_dict(self) -> dict:
        return asdict(self)


def _version(package: str = "fem-impact") -> str:
    try:
        return version(package)
    except PackageNotFoundError:          # pragma: no cover - not installed
        return "unknown"


SOURCE_SUFFIXES = (".py", ".toml", ".vtk", ".msh")


def source_roots() -> list:
    """The folders whose files a run's result depends on: modal, fem_impact, meshes."""
    import fem_impact.modal as modal
    import fem_impact
    return [Path(modal.__file__).parent, Path(fem_impact.__file__).parent,
            Path(str(resources.files("fem_impact.meshes")))]


def tree_digest(roots, digest=None):
    """sha256 over the relative names and the contents of the SOURCE_SUFFIXES files."""
    digest = digest or hashlib.sha256()
    for root in roots:
        for path in sorted(p for p in Path(root).rglob("*") if p.is_file()
                           and p.suffix in SOURCE_SUFFIXES):
            name = path.relative_to(root).as_posix().encode()
            content = path.read_bytes()
            # lengths first, so that no two different trees feed the same byte stream
            digest.update(b"%d:%d:" % (len(name), len(content)) + name + content)
    return digest


@functools.lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """Hash of everything a run's result depends on besides the scene."""
    digest = tree_digest(source_roots())
    for package in ("numpy", "scipy", "scikit-fem"):
        digest.update(f"{package} {_version(package)}".encode())
    return digest.hexdigest()[:20]


def scene_key(scene) -> str:
    """Hash of a validated scene (repr of the frozen dataclasses, source excluded) and of
    `code_fingerprint()`."""
    text = repr((scene.bodies, scene.contacts, scene.gravity, scene.effects, scene.solver,
                 code_fingerprint()))
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def record_digest(text: str) -> str:
    """Digest of a record's JSON text (json.dumps, default separators)."""
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def read_records(path, known=()) -> dict:
    """The records of the store at `path` that it can vouch for: {} when the file cannot be
    read or is not {"runs": {key: record}, "digests": {key: digest}} (a file written
    before the digests, too), and without each record that is not an object matching its
    digest (edited, cut, replaced): the caller computes those again instead of crashing on
    them. Keys in `known` are skipped (the caller's own records win)."""
    if not Path(path).is_file():                  # absent; a FIFO would block the read
        return {}
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):       # RecursionError: "[[[[..." nested deep
        return {}
    if not isinstance(data, dict):
        return {}
    runs, digests = data.get("runs"), data.get("digests")
    if not isinstance(runs, dict) or not isinstance(digests, dict):
        return {}
    return {key: record for key, record in runs.items() if key not in known
            and isinstance(record, dict) and digests.get(key) == record_digest(json.dumps(record))}


def store_text(runs: dict) -> str:
    """The store file: each record's JSON on one line (the text its digest is of)."""
    texts = {str(key): json.dumps(record) for key, record in runs.items()}
    digests = {key: record_digest(text) for key, text in texts.items()}
    body = ",\n".join(f"{json.dumps(key)}: {text}" for key, text in texts.items())
    return (f'{{"version": {json.dumps(_version())},\n"digests": {json.dumps(digests)},\n'
            f'"runs": {{\n{body}\n}}}}\n')


class RunCache:
    """Runs by scene key, optionally backed by a JSON file (`path`); `save()` writes it.
    What the file holds is read through `read_records`: a file or record it cannot vouch
    for is dropped (computed again, then overwritten on save)."""

    def __init__(self, path=None):
        self.path = None if path is None else Path(path)
        self.runs = {} if self.path is None else read_records(self.path)

    def get(self, key):
        return self.runs.get(key)

    def put(self, key, record: dict):
        self.runs[key] = record

    def save(self, path=None):
        """Write the runs (merged with what the file holds now, so concurrent studies
        sharing a file keep each other's runs)."""
        target = Path(path) if path is not None else self.path
        if target is None:
            return
        self.runs = {**read_records(target, known=self.runs), **self.runs}
        target.parent.mkdir(parents=True, exist_ok=True)
        with atomic_path(target) as tmp:       # never a half-written cache, Ctrl-C included
            tmp.write_text(store_text(self.runs), encoding="utf-8")


def run_scene(scene, overrides, cache: RunCache | None = None):
    """Simulate `scene` with `overrides` (or reuse the cached run); returns a ModeRun."""
    resolved = load_scene(scene, list(overrides))
    key = scene_key(resolved)
    record = cache.get(key) if cache is not None else None
    if record is not None:
        return ModeRun(**{**record, "cached": True})
    result = simulate(resolved)
    body = resolved.bodies[flexible_body(resolved)]
    spec = body.modes
    element, elements = fe_space(spec) if body.theory != "plane-stress" else ("plane-stress", None)
    run = ModeRun(count=spec.count, e=float(result.e), wall_time_s=float(result.wall_time_s),
                  energy_error=float(result.energy_error), steps=int(result.solver["steps"]),
                  source=spec.source, element=element, elements=elements,
                  rtol=resolved.solver.rtol, method=resolved.solver.method, key=key,
                  e_spread=post_separation_spread(result),
                  frame_drift_rad=max(b["frame_drift_rad"] for b in result.bodies.values()))
    if cache is not None:
        record = run.to_dict()
        record.pop("cached")
        cache.put(key, record)
    return run


def post_separation_spread(result) -> float:
    """max − min of e evaluated at every step state after the last separation (and at the
    end). The rigid-body-equivalent velocities are constant there only if the body's
    momenta and its deformed inertia are: ω_RB = H/I(q) follows the vibration through I(q),
    so e depends on the instant it is read by this much."""
    from fem_impact.results.restitution import kinematic_restitution, rigid_model, rigid_velocities
    system, traj = result.system, result.trajectory
    main = result.main_contact
    ends = [iv[1] for iv in main["intervals"] if iv[1] is not None]
    if not ends:
        return 0.0
    t_first = main["intervals"][0][0]
    y_first = next((y for t, _, _, y in traj.events if t == t_first), traj.states[0])
    model = rigid_model(system, result.impact_index, system.full(y_first)[0])
    before = np.array(main["rigid_model"]["velocity_before"])
    values = [result.e] + [kinematic_restitution(model, before,
                                                 rigid_velocities(system, model, *system.full(y)))
                           for t, y in zip(traj.times, traj.states) if t > ends[-1]]
    return float(max(values) - min(values))


COMPILE_FROM_RUNS = 100        # a cold nonlinear loop is compiled (~1 min CPU) only for this many runs


def _compiled_kernel(runs: int, progress) -> bool:
    """Whether the runs use the compiled kernel for nonlinear scenes too (linear ones run
    compiled wherever numba is installed): numba installed, and the nonlinear loop's cache
    warm or enough runs to pay for compiling it (here, once, before the workers start)."""
    from fem_impact.simulation import warm_up
    from fem_impact.solvers.kernel import jit
    if not jit.numba_available():
        return False
    warm_up()
    if not jit.cache_is_warm("nonlinear"):
        if runs < COMPILE_FROM_RUNS:
            return False
        if progress:
            print(f"compiling the modal kernel's nonlinear loop once (about "
                  f"{jit.COMPILE_SECONDS['nonlinear']} s of CPU; cached for later runs)",
                  file=sys.stderr, flush=True)
    warm_up(nonlinear=True)
    jit.enable()
    return True


@dataclass(frozen=True)
class SideTask:
    """A computation that is not one run, done in the same pool as the runs: its record
    `function(*args)` (JSON-able; `function` at module level, so that it pickles) is put
    into the cache under `key`."""
    key: str
    label: str
    function: Callable
    args: tuple = ()


def _side_worker(task: SideTask, compiled=False):
    return _guarded(task.function, task.args, compiled)


def _worker(scene, overrides, compiled=False):
    return _guarded(_run_record, (scene, overrides), compiled)


def _run_record(scene, overrides) -> dict:
    return run_scene(scene, overrides).to_dict()


def _guarded(function, args, compiled):
    """(function(*args), None) in a pool worker, or (None, the error's message): the parent
    reruns a failed task where it is needed, to raise it there."""
    if compiled:
        from fem_impact.solvers.kernel import jit
        jit.enable()
    try:
        return function(*args), None
    except Exception as exc:
        return None, f"{type(exc).__name__}: {exc}"


def prefetch(tasks, cache: RunCache, jobs: int = 1, progress=True, side=(), computed=None) -> list:
    """Fill `cache` with the runs of `tasks` [(scene, overrides), ...] not yet in it, on
    `jobs` processes; progress: True (a bar), False, or a factory `f(total, label)` like
    `fem_impact.compare.progress.Progress.bar` (BLAS limited to one thread each: two multi-threaded BLAS processes
    on two cores run ~15x slower). Returns the error messages of failed tasks (the caller
    reruns those to raise or handle them). Larger mode counts are started first.

    side: `SideTask`s not yet in the cache, computed in the same pool (started first: each
    is longer than most runs); their keys are added to the set `computed` when given."""
    todo, seen = [], set()
    for scene, overrides in tasks:
        key = scene_key(load_scene(scene, list(overrides)))
        if cache.get(key) is None and key not in seen:
            seen.add(key)
            todo.append((scene, list(overrides)))
    todo.sort(key=lambda t: -max([_count(o) for o in t[1]] + [0]))
    extra = [t for t in {t.key: t for t in side}.values() if cache.get(t.key) is None]
    errors = []
    if not todo and not extra:
        return errors
    label = f"{len(todo)} runs" + (f" and {len(extra)} other items" if extra else "") + \
        f" on {jobs} process(es)"
    compiled = _compiled_kernel(len(todo), progress)
    bar = progress(len(todo) + len(extra), label) if callable(progress) else (
        ProgressBar(len(todo) + len(extra), label) if progress else None)

    def side_done(task, record, error):
        if record is not None:
            cache.put(task.key, record)
            cache.save()
            if computed is not None:
                computed.add(task.key)
        else:
            errors.append(f"{task.label}: {error}")
        if bar:
            bar.update(task.label + ("" if record is not None else " failed"))

    def done(task, record, error):
        if record is not None:
            record.pop("cached", None)
            cache.put(record["key"], record)
            cache.save()
        else:
            errors.append(f"{task[0]} {' '.join(task[1])}: {error}")
        if bar:
            text = f"{task[0]} n={max([_count(o) for o in task[1]] + [0])}"
            bar.update(text + (f" e={record['e']:.9f} ({record['wall_time_s']:.1f} s)"
                               if record else " failed"))

    if jobs <= 1:
        for task in extra:
            side_done(task, *_side_worker(task, compiled))
        for task in todo:
            done(task, *_worker(*task, compiled))
    else:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor
        saved = {k: os.environ.get(k) for k in BLAS_THREADS}
        os.environ.update({k: "1" for k in BLAS_THREADS})
        try:
            with ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
                futures = {pool.submit(_side_worker, task, compiled): (side_done, task) for task in extra}
                futures.update({pool.submit(_worker, *task, compiled): (done, task) for task in todo})
                from concurrent.futures import as_completed
                try:
                    for future in as_completed(futures):
                        finish, task = futures[future]
                        finish(task, *future.result())
                except KeyboardInterrupt:       # Ctrl-C: stop now, not after the queued runs
                    _stop_workers(pool)
                    raise
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
    if bar:
        bar.close()
    return errors


def _stop_workers(pool):
    """Cancel the queued runs and terminate the running ones (Python 3.14 has
    `terminate_workers`; before it the processes are reachable only as `_processes`)."""
    if hasattr(pool, "terminate_workers"):
        pool.terminate_workers()
    else:
        for process in list((getattr(pool, "_processes", None) or {}).values()):
            process.terminate()
    pool.shutdown(wait=False, cancel_futures=True)     # (it forgets the processes)


BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _count(override: str) -> int:
    path, _, value = override.partition("=")
    return int(value) if path.endswith("modes.count") and value.strip().isdigit() else 0


def fe_space(spec):
    """(element name, number of elements) of an FE mode spec; (None, None) if analytic;
    elements None for a mesh file."""
    if spec.source != "fe":
        return None, None
    from fem_impact.modal.fe import default_elements
    from fem_impact.modal.fe_assembly import normalise_element
    element = normalise_element(spec.element, spec.family)
    if spec.mesh:
        return element, None
    return element, int(spec.elements or default_elements(element, spec.count))
