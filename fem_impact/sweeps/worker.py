"""What a worker does with a batch of points: scene table + overrides -> simulate -> row.

The base table (the scene with its --set overrides, read and parsed once by the parent)
travels with each batch; a point only sets its varied paths on a copy and validates it,
so no TOML is read or parsed per point. BLAS runs on one thread for the batch: several
multi-threaded BLAS processes on few cores run many times slower than one thread each.
A sweep of many points runs the modal kernel compiled (`kernel.jit.enable` in each worker;
the parent compiles it, or loads it from the disk cache, before the workers start); a small
one runs it as `fem-impact run` does ("auto": compiled once cached, same results bit for
bit).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from fem_impact.errors import SceneError

# The columns of results.csv after the varied paths, in order (the `run --json` keys).
RESULT_FIELDS = ("e", "e_reference_velocities", "impacts", "contact_duration_s",
                 "peak_force_N", "energy_error", "wall_time_s")
COLUMNS = RESULT_FIELDS + ("status", "message")


@dataclass(frozen=True)
class BaseScene:
    """The table every point starts from, with what `load_scene` would call it."""
    table: dict
    source: str
    name: str


def simulate_point(base: BaseScene, paths, values) -> dict:
    """One point's row (RESULT_FIELDS, status, message); a failure is a row too."""
    from fem_impact import simulate      # the package's (the benchmark replaces it there)
    from fem_impact.scene.loading import apply_overrides, scene_from_table
    try:
        scene = scene_from_table(apply_overrides(base.table, list(zip(paths, values))),
                                 base.source, base.name)
        result = simulate(scene)
    except SceneError as exc:
        return failed_row(str(exc))
    except Exception as exc:          # a solver failure must not stop the other points
        return failed_row(f"{type(exc).__name__}: {exc}")
    data = {**result.headline(), "wall_time_s": result.wall_time_s}   # not the figures a row omits
    row = {key: None if data[key] is None else float(data[key]) for key in RESULT_FIELDS}
    row["impacts"] = int(data["impacts"])
    row["status"] = "ok"
    row["message"] = "; ".join(result.warnings)
    return row


def failed_row(message: str) -> dict:
    return {**{key: None for key in RESULT_FIELDS}, "status": "error", "message": message}


def run_batch(base: BaseScene, paths, batch, compiled=False) -> tuple[list, float]:
    """Rows of `batch` [(index, values), ...] as [(index, row), ...], and the seconds the
    batch took here (the parent sizes its next batches from it)."""
    from threadpoolctl import threadpool_limits
    from fem_impact.solvers.kernel.jit import enable
    start = time.perf_counter()
    if compiled:
        enable()
    with threadpool_limits(limits=1):
        rows = [(index, simulate_point(base, paths, values)) for index, values in batch]
    return rows, time.perf_counter() - start
