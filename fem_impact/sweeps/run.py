"""Running a sweep: reuse what the store holds, compute the rest in batches, store each.

The scene is read and its --set overrides applied once; each batch carries that table
and its points to a worker. Batches grow until one takes about BATCH_SECONDS, so the
cost of scheduling one (pickling, a round trip to a process or a Dask worker: about a
millisecond) stays near 0.1 % of the work even when a point takes a millisecond, while
the first results (and a Ctrl-C) still come within a second or so.
"""

from __future__ import annotations

import contextlib
import sys
from collections import deque
from dataclasses import dataclass
from pathlib import Path

from fem_impact.errors import SceneError
from fem_impact.scene.fields import clip
from fem_impact.sweeps import store
from fem_impact.sweeps.backends import open_backend
from fem_impact.sweeps.lock import locked
from fem_impact.sweeps.progress import reporter
from fem_impact.sweeps.table import row_cells, structured, typed_columns
from fem_impact.sweeps.text import cell, toml_document, toml_text
from fem_impact.sweeps.worker import COLUMNS, BaseScene, failed_row, run_batch

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

BATCH_SECONDS = 1.0
MAX_BATCH = 10_000
STATUS = COLUMNS.index("status")


@dataclass(frozen=True)
class Outcome:
    table: object            # numpy structured array, one record per point in plan order
    total: int
    reused: int
    computed: int
    errors: int
    folder: Path | None


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C: the points finished so far are stored; the same sweep again resumes."""

    def __init__(self, stored: int, total: int, folder: Path | None):
        self.stored, self.total, self.folder = stored, total, folder
        where = (f"stored in {folder / store.RESULTS}; the same command computes the other "
                 f"{total - stored}") if folder else "computed (nothing stored: no out folder)"
        super().__init__(f"interrupted: {stored} of {total} points {where}")


def base_scene(scene, overrides) -> BaseScene:
    """The scene's table with `overrides` applied, validated once (bad --set: SceneError)."""
    from fem_impact.scene.loading import apply_overrides, read_scene_table, scene_from_table
    if isinstance(scene, dict):
        table, source, name = scene, "table", str(scene.get("name", "scene"))
    else:
        (table, source), name = read_scene_table(scene), Path(str(scene)).stem
    table = apply_overrides(table, list(overrides))
    scene_from_table(table, source, name)
    return BaseScene(table, source, name)


def check_points(base: BaseScene, plan):
    """A misspelt path makes every point invalid: refuse when no point is a valid scene.
    (A point that is invalid on its own is stored as an error, like a failed run.)"""
    from fem_impact.scene.loading import apply_overrides, scene_from_table
    first = None
    for values in plan.points:
        try:
            scene_from_table(apply_overrides(base.table, list(zip(plan.paths, values))),
                             base.source, base.name)
            return
        except SceneError as exc:
            first = first or exc
    message = str(first)[len(first.field) + 2:]
    raise SceneError(first.field, f"{message} (at every point of the sweep)")


def manifest(scene, base, plan, overrides) -> dict:
    """sweep.toml's content, as it reads back from TOML (so two can be compared)."""
    vary = {}
    for path, values, spacing in zip(plan.paths, plan.values, plan.spacing):
        vary[path] = {"spacing": spacing, ("range" if plan.kind == "sample" else "values"): list(values)}
    data = {"scene": scene if isinstance(scene, str) else str(base.source), "source": base.source,
            "set": [o if isinstance(o, str) else f"{o[0]}={toml_text(o[1])}" for o in overrides],
            "kind": plan.kind, "paths": list(plan.paths), "points": len(plan.points)}
    if plan.kind == "sample":
        data.update(sample=plan.n, seed=plan.seed)
    data.update(vary=vary, versions=store.software_versions(), table=base.table)
    return tomllib.loads(toml_document(data))


class BatchSizer:
    """Batch sizes: 1 point until a time per point is known, then about BATCH_SECONDS
    of work, but never so many that the last points leave workers idle. The time per
    point is the least of the last `slots` batches': a worker's first batch also pays
    its imports and warm-up, which would make later batches too small."""

    def __init__(self, slots: int, seconds: float = BATCH_SECONDS):
        self.slots, self.seconds = slots, seconds
        self.recent = deque(maxlen=slots)

    def observe(self, points: int, seconds):
        if seconds is not None and points:
            self.recent.append(seconds / points)

    def size(self, remaining: int) -> int:
        if not self.recent:
            return 1
        per_point = min(self.recent)
        by_time = int(self.seconds / per_point) if per_point > 0 else MAX_BATCH
        return max(1, min(by_time, -(-remaining // self.slots), MAX_BATCH))


def _batch_rows(batch, future, sizer):
    from concurrent.futures.process import BrokenProcessPool
    try:
        rows, seconds = future.result()
    except BrokenProcessPool:
        raise RuntimeError("a worker process died (killed, or out of memory); the points "
                           "finished so far are stored: run the same command to go on") from None
    except Exception as exc:      # the batch failed on its worker (e.g. Dask lost it)
        rows, seconds = [(i, failed_row(f"{type(exc).__name__}: {exc}")) for i, _ in batch], None
    sizer.observe(len(batch), seconds)
    return rows


def compute(base, paths, todo, backend, compiled=False):
    """Yield [(index, row), ...] batch by batch as they finish."""
    from concurrent.futures import FIRST_COMPLETED, wait
    sizer = BatchSizer(backend.slots)
    pending, inflight = deque(todo), {}
    while pending or inflight:
        while pending and len(inflight) < backend.slots:
            batch = [pending.popleft() for _ in range(min(sizer.size(len(pending)), len(pending)))]
            inflight[backend.executor.submit(run_batch, base, paths, batch, compiled)] = batch
        finished, _ = wait(list(inflight), timeout=0.5, return_when=FIRST_COMPLETED)
        for future in finished:
            yield _batch_rows(inflight.pop(future), future, sizer)


def _stored_rows(folder: Path, meta: dict, paths, fresh: bool) -> dict:
    """The rows `folder` holds by point (their varied cells), after checking that they
    belong to this sweep; nothing is written yet."""
    if fresh or not folder.is_dir():
        return {}
    store.check_resumable(folder, meta)
    return {tuple(r[:len(paths)]): r for r in store.load_rows(folder, paths)}   # later wins


def _prepare_folder(folder: Path, meta: dict, fresh: bool):
    folder.mkdir(parents=True, exist_ok=True)
    if fresh:
        for name in (store.RESULTS, store.PARQUET, store.MAP_CSV, store.MAP_PNG):
            (folder / name).unlink(missing_ok=True)
    store.write_manifest(folder, meta)


def _sort_store(folder, paths, keys) -> dict:
    """Rewrite results.csv from what is on disk (a Ctrl-C may fall between a write and
    its bookkeeping): the planned points in plan order, then rows of earlier sweeps into
    the same folder; write results.parquet. Returns the planned rows by index."""
    rows = store.read_rows(folder, paths)
    on_disk = {tuple(r[:len(paths)]): r for r in rows}
    planned = {key: i for i, key in enumerate(keys)}
    done = {planned[k]: r for k, r in on_disk.items() if k in planned}
    ordered = [done[i] for i in sorted(done)] + [r for k, r in on_disk.items() if k not in planned]
    if ordered != rows:
        store.rewrite(folder, paths, ordered)
    store.write_parquet(folder, typed_columns(paths, ordered))
    return done


def _reusable(stored: dict, keys, width: int, retry_errors: bool) -> dict:
    """Stored rows of the planned points by index (failed ones too, unless retried)."""
    done = {}
    for i, key in enumerate(keys):
        row = stored.get(key)
        if row is not None and not (retry_errors and row[width + STATUS] != "ok"):
            done[i] = row
    return done


def _store_batches(base, plan, todo, backend, folder, done, report, compiled=False) -> bool:
    """Compute `todo`, append each batch to results.csv before reporting it, record the
    rows in `done`; False when Ctrl-C stopped it."""
    appender = store.Appender(folder, plan.paths) if folder is not None else None
    report.start(len(plan.points), len(done), backend.description if backend else
                 "no worker (all stored)")
    try:
        for rows in compute(base, plan.paths, todo, backend, compiled) if backend else ():
            cells = [row_cells(plan.points[i], row) for i, row in rows]
            if appender is not None:
                appender.write(cells)           # on disk before the points are reported
            done.update((i, c) for (i, _), c in zip(rows, cells))
            report.advance(len(rows), sum(row["status"] != "ok" for _, row in rows))
        return True
    except KeyboardInterrupt:
        return False
    finally:
        if appender is not None:
            appender.close()
        report.close()


COMPILE_FROM_POINTS = 500      # below this many points compiling the nonlinear loop does not pay


def _compile_for(base, points, progress) -> bool:
    """Whether the workers run a nonlinear scene compiled too. What they will run compiled
    is compiled (or loaded from the disk cache) here first, so the workers only load it: a
    linear scene's core always ("auto" runs it compiled; seconds, once), a nonlinear
    scene's time loop from COMPILE_FROM_POINTS points on (about a minute, once)."""
    from fem_impact.simulation import warm_up
    from fem_impact.solvers.kernel import jit
    if points == 0 or not jit.numba_available():
        return False
    if _is_linear(base):
        warm_up()
        return False
    if points < COMPILE_FROM_POINTS:
        return False
    if not jit.cache_is_warm("nonlinear") and progress != "quiet":
        print(f"fem-impact sweep: compiling the modal kernel's nonlinear loop once (about "
              f"{jit.COMPILE_SECONDS['nonlinear']} s of CPU; cached for later runs)",
              file=sys.stderr, flush=True)
    warm_up(nonlinear=True)
    return True


def _is_linear(base) -> bool:
    """Whether the sweep's base scene is linear (docs/kernel.md §1)."""
    from fem_impact.solvers.kernel.form import is_linear
    from fem_impact.scene.loading import scene_from_table
    from fem_impact.model.system import build_system
    return is_linear(build_system(scene_from_table(base.table, base.source, base.name)))


def run_sweep(scene, plan, *, overrides=(), out=None, jobs=None, scheduler=None,
              progress="quiet", retry_errors=False, fresh=False, out_option="out") -> Outcome:
    """Compute `plan` (grid.Plan) on `scene`; see fem_impact.sweep (sweeps.api).
    out_option: how messages name `out` (the CLI's "--out")."""
    base = base_scene(scene, overrides)
    check_points(base, plan)
    folder = None if out is None else store.check_folder(out, out_option)
    with contextlib.nullcontext() if folder is None else locked(folder):
        return _run(scene, base, plan, overrides, folder, jobs, scheduler, progress,
                    retry_errors, fresh, out_option)


def _run(scene, base, plan, overrides, folder, jobs, scheduler, progress, retry_errors,
         fresh, out_option) -> Outcome:
    """run_sweep once the scene is checked and the folder (if any) is locked."""
    paths, n = plan.paths, len(plan.points)
    meta = None if folder is None else manifest(scene, base, plan, overrides)
    stored = {} if folder is None else _stored_rows(folder, meta, paths, fresh)
    keys = [tuple(cell(v) for v in values) for values in plan.points]
    done = _reusable(stored, keys, len(paths), retry_errors)
    reused = len(done)
    todo = [(i, plan.points[i]) for i in range(n) if i not in done]
    if folder is not None:
        try:
            _prepare_folder(folder, meta, fresh)        # before compiling or starting workers
        except OSError as exc:                          # what check_folder cannot foresee
            raise SceneError(out_option, f"cannot write the store in {clip(str(folder))}: "
                             f"{exc.strerror or exc}; give a folder you can write to") from None
    compiled = _compile_for(base, len(todo), progress)
    backend = open_backend(jobs, scheduler, len(todo)) if todo else None
    finished = False
    try:
        finished = _store_batches(base, plan, todo, backend, folder, done, reporter(progress), compiled)
    finally:
        if backend is not None:
            backend.close(cancel=not finished)
    if folder is not None:
        done = _sort_store(folder, paths, keys)
    if not finished:
        raise SweepInterrupted(len(done), n, folder)
    rows = [done[i] for i in range(n)]
    errors = sum(r[len(paths) + STATUS] != "ok" for r in rows)
    return Outcome(structured(paths, plan.points, rows), n, reused, n - reused, errors, folder)
