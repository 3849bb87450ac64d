"""Two builds of the compiled linear core, timed in one process on the same arguments.

    python benchmarks/core_versions.py OLD_FOLDER NEW_FOLDER [--scenes axial-free ...] [--repeats 9]

A before/after comparison of a change to the kernel's sources: each FOLDER is a kernel cache
folder (`fem_impact.solvers.kernel.jit.cache_dir()` of a checkout, under
$XDG_CACHE_HOME/fem-impact/numba/STAMP) holding the linear core built ahead of time
(`fem_impact_run_linear-….so`, `aot`). Both modules are loaded side by side and called on
arguments built once per scene by this checkout (`kernel.linear_arguments`, the scene's
initial state), alternating (compare.convergence.cost.alternating, best of `--repeats`
rounds), BLAS pinned to one thread: CPU µs a call and the ratio new/old. A change that
moves a run's steps or end (a round-off in the separation certificate) shows in the steps
and end-time columns.
"""

from __future__ import annotations

import argparse
import importlib.util
from pathlib import Path

import numpy as np

import fem_impact
from fem_impact.compare.convergence.cost import alternating, pinned_blas
from fem_impact import simulation as sim
from fem_impact.model.system import build_system
from fem_impact.solvers.kernel import MAX_STEPS, aot, linear_arguments
from fem_impact.solvers.kernel.form import to_modal
from fem_impact.solvers.kernel.linear import run_linear


def core_arguments(name):
    """The arguments of `linear.run_linear` for the built-in scene `name` at its defaults."""
    scene = fem_impact.load_scene(name)
    system = build_system(scene)
    speed, duration = sim.time_scales(system)
    form = sim.build_form(system, speed, duration)
    initially, closing = sim.initial_contacts(system)
    n = system.nfree
    y0 = system.initial_state()
    return tuple(linear_arguments(form)) + (
        to_modal(form, y0[:n]), to_modal(form, y0[n:2 * n]), np.array(initially, dtype=np.bool_),
        float(closing + sim.TIME_LIMIT_CONTACT_TIMES * duration), float(scene.solver.rtol), MAX_STEPS)


def load_core(folder, args):
    """The linear core built in `folder` for the types of `args`."""
    path = aot.module_path(Path(folder), run_linear, aot.argument_types(args))
    if not path.is_file():
        raise SystemExit(f"no linear core for these arguments in {folder} ({path.name}): run a "
                         "scene with that checkout and XDG_CACHE_HOME first")
    spec = importlib.util.spec_from_file_location(aot.module_name(run_linear), path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.run_linear


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old")
    parser.add_argument("new")
    parser.add_argument("--scenes", nargs="+", default=["axial-free", "axial-rigid"])
    parser.add_argument("--repeats", type=int, default=9)
    args = parser.parse_args(argv)
    print(f"{'scene':<12} {'old µs':>9} {'new µs':>9} {'new/old':>8} {'steps old/new':>14} {'end old/new (ms)':>18}")
    with pinned_blas():
        for name in args.scenes:
            call_args = core_arguments(name)
            cores = {"old": load_core(args.old, call_args), "new": load_core(args.new, call_args)}
            t = alternating({k: (lambda f=f: f(*call_args)) for k, f in cores.items()}, args.repeats)
            steps = "/".join(str(t[k].result[0]) for k in cores)
            ends = "/".join(f"{t[k].result[5] * 1e3:.4g}" for k in cores)
            print(f"{name:<12} {t['old'].cpu * 1e6:>9.1f} {t['new'].cpu * 1e6:>9.1f} "
                  f"{t['new'].cpu / t['old'].cpu:>8.3f} {steps:>14} {ends:>18}")


if __name__ == "__main__":
    main()
