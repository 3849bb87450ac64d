"""Sweep throughput: points per second of `fem_impact.sweep` against a bare simulate loop.

    python benchmarks/sweep_throughput.py [--points 1000] [--modes 30] [--no-dask] [--target 10000]

The scene is axial-free with `--modes` free–free modes; the sweep varies the striker's
velocity over linspace(0.5, 5, points) m/s. Rows, all measured in this run, BLAS pinned
to one thread everywhere (threadpoolctl):

  bare simulate loop       the scenes built beforehand, then simulate() one after another,
                           each result's figures that a sweep's row holds read (`headline()`,
                           `warnings`: a result evaluates them at their first reading)
  sweep --jobs 1           the sweep in this process (results.csv written, fsync'ed)
  sweep --jobs 2           two local worker processes
  sweep --scheduler local  a Dask LocalCluster of two one-thread workers

CPU time counts this process and its (reaped) children: the workers. Ratios are to the
bare loop, so they compare on any machine; on a machine shared with other jobs the wall
times (and so the ratios) move by several per cent between runs, more than the sweep adds.
So the sweep's own cost is also measured apart: --jobs 1 sweeps of N and 5N points with
simulate() replaced by a stored result (scene table copied and validated, row built,
results.csv appended and fsync'ed, batches, the final table and Parquet: everything but
the simulation), split into a cost per point and a cost per sweep. Last, a `--jobs 2`
sweep of `--target` points (issue 11's 10^4 axial points in under 30 s).

The modal kernel runs compiled (numba) everywhere when numba is installed, as a sweep of
≥ 500 points runs it: the bare loop calls `kernel.jit.enable()` first, and the kernel is
compiled (or loaded from its disk cache) before anything is timed.
"""

from __future__ import annotations

import argparse
import resource
import tempfile
import time
from pathlib import Path

import numpy as np

import fem_impact

PATH = "bodies.striker.velocity.0"


def cpu_seconds() -> float:
    """CPU time of this process and of its children that have been waited for."""
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + children.ru_utime + children.ru_stime


def compiled_kernel() -> bool:
    from fem_impact.simulation import warm_up
    from fem_impact.solvers.kernel import jit
    if not jit.numba_available():
        return False
    warm_up()
    jit.enable()
    return True


def bare_loop(values, modes):
    from threadpoolctl import threadpool_limits
    from fem_impact.scene.loading import apply_overrides, read_scene_table, scene_from_table
    table, source = read_scene_table("axial-free")
    base = apply_overrides(table, [f"bodies.rod.modes.count={modes}"])
    scenes = [scene_from_table(apply_overrides(base, [(PATH, v)]), source, "axial-free")
              for v in values]
    with threadpool_limits(limits=1):
        wall, cpu = time.perf_counter(), cpu_seconds()
        for scene in scenes:
            result = fem_impact.simulate(scene)
            result.headline(), result.warnings      # what a sweep's row reads of it
        return time.perf_counter() - wall, cpu_seconds() - cpu


def swept(values, modes, **where):
    with tempfile.TemporaryDirectory() as folder:
        wall, cpu = time.perf_counter(), cpu_seconds()
        table = fem_impact.sweep("axial-free", {PATH: list(values)}, out=Path(folder),
                                 overrides=[f"bodies.rod.modes.count={modes}"], **where)
        wall, cpu = time.perf_counter() - wall, cpu_seconds() - cpu
    assert (table["status"] == "ok").all(), set(table["message"])
    return wall, cpu, table


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=1000)
    parser.add_argument("--modes", type=int, default=30)
    parser.add_argument("--no-dask", action="store_true", help="skip --scheduler local")
    parser.add_argument("--target", type=int, default=10000, help="points of the last --jobs 2 sweep (0: skip)")
    parser.add_argument("--interpreted", action="store_true", help="do not compile the kernel (a smoke run)")
    args = parser.parse_args(argv)
    values = [float(v) for v in np.linspace(0.5, 5.0, args.points)]
    n = args.points
    kernel = ("interpreted kernel" if args.interpreted else
              "compiled kernel" if compiled_kernel() else "interpreted kernel (numba not installed)")
    print(f"sweep throughput: axial-free, {args.modes} modes, {n} points "
          f"({PATH} = linspace(0.5, 5, {n}) m/s), {kernel}, BLAS pinned to 1 thread")
    runs = {"bare simulate loop": bare_loop(values, args.modes)}
    reference = None
    for label, where in (("sweep --jobs 1", {"jobs": 1}), ("sweep --jobs 2", {"jobs": 2}),
                         ("sweep --scheduler local (2)", {"jobs": 2, "scheduler": "local"})):
        if args.no_dask and "scheduler" in where:
            continue
        wall, cpu, table = swept(values, args.modes, **where)
        if reference is None:
            reference = table["e"]
        assert (table["e"] == reference).all(), f"{label}: e differs from --jobs 1"
        runs[label] = (wall, cpu)
    bare_wall, bare_cpu = runs["bare simulate loop"]
    print(f"{'run':<28} {'wall s':>8} {'points/s':>9} {'CPU s':>8} {'wall/bare':>9} {'CPU/bare':>9}")
    for label, (wall, cpu) in runs.items():
        print(f"{label:<28} {wall:>8.2f} {n / wall:>9.1f} {cpu:>8.2f} {wall / bare_wall:>9.3f} "
              f"{cpu / bare_cpu:>9.3f}")
    wall1, cpu1 = runs["sweep --jobs 1"]
    (wall_pt, cpu_pt), (wall_fixed, cpu_fixed) = machinery(args.points, args.modes)
    print(f"\nper point against the bare loop (--jobs 1): wall {(wall1 - bare_wall) / n * 1e3:+.2f} ms, "
          f"CPU {(cpu1 - bare_cpu) / n * 1e3:+.2f} ms (with the kernel's run-to-run noise); "
          f"simulate() {bare_cpu / n * 1e3:.1f} ms CPU a point")
    print(f"sweep machinery (--jobs 1, simulate() replaced by a stored result): "
          f"{wall_pt * 1e6:.0f} µs wall, {cpu_pt * 1e6:.0f} µs CPU a point, plus "
          f"{wall_fixed:.2f} s wall, {cpu_fixed:.2f} s CPU a sweep")
    if args.target:
        wall, cpu, table = swept([float(v) for v in np.linspace(0.5, 5.0, args.target)], args.modes, jobs=2)
        print(f"\n{args.target} points, sweep --jobs 2: {wall:.1f} s wall, {cpu:.1f} s CPU "
              f"({args.target / wall:.0f} points/s)")


def machinery(points, modes):
    """((wall, CPU) s a point, (wall, CPU) s a sweep) of --jobs 1 sweeps whose simulate()
    returns a stored result at once, from sweeps of `points` and 5 x `points` points."""
    real = fem_impact.simulate           # the sweep's workers call fem_impact.simulate
    result = real(fem_impact.load_scene("axial-free", [f"bodies.rod.modes.count={modes}"]))
    fem_impact.simulate = lambda scene: result
    try:
        _, small, large = [swept([float(v) for v in np.linspace(0.5, 5.0, k)], modes, jobs=1)[:2]
                           for k in (points, points, 5 * points)]      # the first warms up
    finally:
        fem_impact.simulate = real
    per_point = [(b - a) / (4 * points) for a, b in zip(small, large)]
    return per_point, [a - p * points for a, p in zip(small, per_point)]

if __name__ == "__main__":
    main()
