"""Where one warm `simulate(scene)` spends its CPU: the kernel against everything around it.

    python benchmarks/result_path.py [--repeats 5] [--scenes axial-free ...]

Per built-in scene at its defaults, the CPU time (ms, `time.process_time`) of each stage
of `fem_impact.simulation.simulate_system` run alone on the same inputs: build_system,
time_scales, the cost checks (cost_floor, check_cost, initial_contacts), build_form, the
kernel (`_integrate`), summarise (e and the contacts' figures: a result evaluates the
figures that read the whole run at their first reading), the whole `simulate(scene)` and
the same with every figure read (`to_dict()`, all of `run --json`); then the whole call of
a scene whose structure is new (`build_system` keeps the structures of recent scenes,
keyed on all but their velocities, and what depends on a structure only is built once for
it: in the stages above it is found built, as in a loop over `simulate` or a sweep over
velocities; "simulate, new structure" forgets them first, as a study over mode counts
meets them); and `load_scene` of the scene by name, which a call by name adds. Best of
alternating rounds (compare.convergence.cost.alternating), BLAS pinned to one thread. The
first call compiles or loads the kernel; it is not timed.
"""

from __future__ import annotations

import argparse

from fem_impact.compare.convergence.cost import alternating, pinned_blas

import fem_impact
from fem_impact import simulation as sim
from fem_impact.results.result import summarise
from fem_impact.model import system as system_module
from fem_impact.model.system import build_system

SCENES = ("axial-free", "axial-rigid", "transverse-free", "free-beam")


def stages(scene):
    """{stage: call()} of one scene, each on inputs prepared once."""
    system = build_system(scene)
    speed, duration = sim.time_scales(system)
    form = sim.build_form(system, speed, duration)
    initially, closing = sim.initial_contacts(system)
    solver = scene.solver
    t_end = solver.time_limit or (closing + sim.TIME_LIMIT_CONTACT_TIMES * duration)
    traj = sim._integrate(system, form, solver, initially, t_end, speed, duration)

    def checks():
        if solver.method != sim.MODAL_METHOD:             # as simulate_system
            sim.check_cost(sim.cost_floor(system), solver, duration, floor=True)
        sim.check_cost(form, solver, duration)
        sim.initial_contacts(system)

    def summary():
        # the trajectory's cached views (states, events, ledger) rebuilt, as after a run
        for view in ("times", "states", "events", "ledger"):
            traj.__dict__.pop(view, None)
        if form.linear:             # the linear kernel reads the form only: a run builds the layout here
            system.__dict__.pop("layout", None)
        return summarise(system, form, traj, initially, 0.0)

    return {
        "build_system": lambda: build_system(scene),
        "time_scales": lambda: sim.time_scales(system),
        "checks": checks,
        "build_form": lambda: sim.build_form(system, speed, duration),
        "kernel": lambda: sim._integrate(system, form, solver, initially, t_end, speed, duration),
        "summarise": summary,
        "simulate": lambda: fem_impact.simulate(scene),
        "simulate, every figure read": lambda: fem_impact.simulate(scene).to_dict(),
        "simulate, new structure": lambda: (system_module._STRUCTURES.clear(), fem_impact.simulate(scene)),
        "load_scene": lambda: fem_impact.load_scene(scene.name),
    }, traj.steps


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--scenes", nargs="+", default=list(SCENES))
    args = parser.parse_args(argv)
    with pinned_blas():
        for name in args.scenes:
            scene = fem_impact.load_scene(name)
            fem_impact.simulate(scene)                      # compile or load the kernel
            calls, steps = stages(scene)
            best = {k: t.cpu * 1e3 for k, t in alternating(calls, args.repeats, 0.05).items()}
            print(f"{name} ({steps} steps): CPU ms per call, best of {args.repeats} alternating rounds")
            for stage in ("load_scene", "build_system", "time_scales", "checks", "build_form", "kernel",
                          "summarise", "simulate", "simulate, every figure read", "simulate, new structure"):
                print(f"  {stage:<14} {best[stage]:9.3f}")
            rest = best["simulate"] - best["kernel"]
            print(f"  {'not kernel':<14} {rest:9.3f}  ({rest / best['simulate']:.0%} of simulate)")


if __name__ == "__main__":
    main()
