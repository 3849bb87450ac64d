"""What accuracy costs: CPU time of runs, measured fairly, against their error in e.

Times are CPU seconds (`time.process_time`) and wall seconds, best of `repeats` runs, the
candidates of a comparison timed in turn (`alternating`) in the same process so that a
machine that slows down or speeds up scales both sides of a ratio alike; `child_cost` gives
the CPU of a whole child process. BLAS runs on one thread while timing
(`pinned_blas`): OpenBLAS threads only add overhead to these small dense problems.

`pareto(scene, ...)` gives, per method and mode count, points (CPU time, |e − e_ref|) over a
range of tolerances; `benchmarks/kernel_speed.py` prints them and the report draws them.
"""

from __future__ import annotations

import contextlib
import time
from dataclasses import dataclass

import numpy as np

import fem_impact

FLEXIBLE = {"axial-free": "rod", "axial-rigid": "rod", "transverse-free": "beam",
            "transverse-rigid": "beam", "free-beam": "beam"}
MODAL = "modal-collocation"


@contextlib.contextmanager
def pinned_blas():
    """BLAS on one thread while timing: every BLAS library of the process, SciPy's own
    OpenBLAS included, which a clamped frame's splits call (`fem_impact.solvers.blas`)."""
    from fem_impact.solvers.blas import one_thread
    with one_thread():
        yield


@dataclass
class Timing:
    result: object
    cpu: float                  # best CPU time, s
    wall: float                 # best wall time, s


def run_once(scene: str, overrides) -> tuple:
    """(result, CPU s, wall s) of load + simulate (modes and forms are built each time)."""
    c, w = time.process_time(), time.perf_counter()
    result = fem_impact.simulate(fem_impact.load_scene(scene, list(overrides)))
    return result, time.process_time() - c, time.perf_counter() - w


def timed(scene, overrides, repeats=3, min_time=0.05) -> Timing:
    """Best of `repeats` timings of load + simulate, each repeating the run until it lasts
    `min_time`."""
    return timed_call(lambda: run_once(scene, overrides)[0], repeats, min_time)


def timed_call(call, repeats=3, min_time=0.05) -> Timing:
    """Best of `repeats` timings of `call()` (no arguments; its last return value is kept),
    each repeating the call until it lasts `min_time` s of CPU."""
    result, best_cpu, best_wall = None, np.inf, np.inf
    for _ in range(repeats):
        count, cpu, wall = 0, 0.0, 0.0
        while cpu < min_time or count == 0:
            c, w = time.process_time(), time.perf_counter()
            result = call()
            count, cpu, wall = count + 1, cpu + time.process_time() - c, wall + time.perf_counter() - w
        best_cpu, best_wall = min(best_cpu, cpu / count), min(best_wall, wall / count)
    return Timing(result, best_cpu, best_wall)


def alternating(calls: dict, repeats=3, min_time=0.05) -> dict:
    """{name: Timing} of each `calls[name]()`, timed in turn and the round repeated
    `repeats` times (best of each): a machine that slows down or speeds up during the run
    scales every candidate alike, so their ratios hold."""
    rounds = [{name: timed_call(call, 1, min_time) for name, call in calls.items()}
              for _ in range(repeats)]
    return {name: Timing(rounds[-1][name].result, min(r[name].cpu for r in rounds),
                         min(r[name].wall for r in rounds)) for name in calls}


def paired(scene, overrides, baseline, repeats=3, min_time=0.05):
    """(timing of `overrides`, timing of `baseline`), measured alternately."""
    out = alternating({"base": lambda: run_once(scene, baseline)[0],
                       "run": lambda: run_once(scene, overrides)[0]}, repeats, min_time)
    return out["run"], out["base"]


def child_cost(argv, env=None) -> tuple:
    """(CPU s, wall s) of running `argv` as a child process to its end (user + system CPU
    of the child, from getrusage(RUSAGE_CHILDREN)); raises if it fails."""
    import resource
    import subprocess
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    wall = time.perf_counter()
    subprocess.run(argv, env=env, check=True, capture_output=True, text=True)
    wall = time.perf_counter() - wall
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime, wall


def method_settings(method, rtol, modes=None, scene=None, jit=None):
    out = [f'solver.method="{method}"', f"solver.rtol={rtol!r}"]
    if modes is not None:
        out.append(f"bodies.{FLEXIBLE[scene]}.modes.count={modes}")
    if jit is not None and method == MODAL:
        out.append(f"solver.jit={'true' if jit else 'false'}")
    return out


def pareto(scene, counts=(30,), rtols=(1e-4, 1e-6, 1e-8), methods=(MODAL, "DOP853"),
           reference_rtol=1e-12, repeats=2, jit=None):
    """Per (method, modes): list of (rtol, CPU s, |e − e_ref|, e), e_ref from DOP853 at
    `reference_rtol` with the same mode count (the integrator's share of the error)."""
    out = {}
    for n in counts:
        ref = run_once(scene, method_settings("DOP853", reference_rtol, n, scene))[0].e
        for method in methods:
            rows = []
            for rtol in rtols:
                t = timed(scene, method_settings(method, rtol, n, scene, jit), repeats)
                rows.append((rtol, t.cpu, abs(t.result.e - ref), t.result.e))
            out[(method, n)] = rows
    return out


def fitted_exponent(counts, times):
    """Slope of log(time) against log(modes) over the points given."""
    return float(np.polyfit(np.log(counts), np.log(times), 1)[0])
