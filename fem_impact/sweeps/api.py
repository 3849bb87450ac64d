"""`fem_impact.sweep`: e and the run's figures over a grid or a sample of scene fields."""

from __future__ import annotations

from fem_impact.sweeps.grid import grid_plan, sample_plan
from fem_impact.sweeps.run import run_sweep


def sweep(scene, vary: dict, *, overrides=(), sample: int | None = None, seed: int = 0,
          out=None, jobs: int | None = None, scheduler: str | None = None,
          progress: str = "quiet", retry_errors: bool = False, fresh: bool = False):
    """Simulate `scene` at every point of a grid (or a Latin-hypercube sample) of fields.

        table = fem_impact.sweep("axial-free", vary={
            "bodies.striker.velocity.0": "linspace(0.5, 5, 10)",       # m/s
            "contacts.impact.stiffness": [3e9, 6.4875e9, 1e10]})      # N/m^1.5
        table["e"]                       # 30 values, the first path varying slowest
        pandas.DataFrame(table)          # if you want a DataFrame

    scene: a built-in name, a .toml file, or a scene table (dict). overrides: `--set`
    assignments ("PATH=VALUE" or (path, value)) applied to every point.
    vary: {path: values}; values a list, or a string as for `--vary` ("0.2,0.3",
    "linspace(a,b,n)", "logspace(a,b,n)", "geomspace(a,b,n)"); a path's element i of a
    vector is PATH.i. With `sample=N`: {path: (low, high)} ranges and N points of a Latin
    hypercube drawn with `seed` (a whole number ≥ 0). Whole-number bounds give whole
    numbers, and a point that rounds onto another is computed and returned once, so such
    a sample can have fewer than N points.
    out: a folder for results.csv, results.parquet and sweep.toml; a second call with the
    same arguments computes only the points it lacks (`retry_errors` recomputes failed
    ones, `fresh` discards what is stored). Without `out` nothing is written.
    jobs: local worker processes (default: the cores; 1 runs here). scheduler: a Dask
    scheduler address, or "local" for a LocalCluster of `jobs` processes.
    progress: "quiet", "auto" (a bar on a terminal, lines otherwise), "bar" or "lines".

    Returns a numpy structured array, one record per point in plan order: a field per
    varied path, then e, e_reference_velocities, impacts, contact_duration_s,
    peak_force_N, energy_error, wall_time_s (floats, NaN where a point has none; impacts
    0 for a failed point), status ("ok" or "error") and message. A structured array and
    not a pandas DataFrame, so that the return type is the same on every installation
    and pandas stays optional (`pandas.DataFrame(table)` converts it in one call).
    Ctrl-C raises SweepInterrupted (a KeyboardInterrupt) after storing what is finished.
    """
    plan = grid_plan(vary) if sample is None else sample_plan(vary, sample, seed)
    return run_sweep(scene, plan, overrides=overrides, out=out, jobs=jobs, scheduler=scheduler,
                     progress=progress, retry_errors=retry_errors, fresh=fresh).table
