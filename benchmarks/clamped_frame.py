"""What the clamped frame costs the modal kernel: transverse-rigid against its mode count.

    python benchmarks/clamped_frame.py [--counts 30 100 300] [--repeats 3] [--jit]
                                       [--steps-per-split 1 2 3]

Per mode count (BLAS pinned to one thread): the frame's coupled frequency ω_c and scaled
reference inertia S/I_O, the CPU time of one split's rebuild, the kernel's steps and CPU
time at the default rtol (best of `--repeats`, interpreted unless --jit), |e − e_ref|
with e_ref from DOP853 at rtol 1e-12 (1e-10 above 100 modes, where rtol 1e-12 takes too
long), and the energy error; then time(last)/time(first). With --steps-per-split, one
row per count and value, every split serving that many steps whatever the frame's margin
(the default serves two down to S/I_O = 1e-7, one below: `relinearised.steps_per_split`). The figures of docs/kernel.md §5 come
from it. The kernel re-splits a clamped frame at its own configuration as it goes
(`fem_impact.solvers.kernel.relinearised`), so its steps do not follow ω_c; DOP853's do
(300 modes: minutes).
"""

from __future__ import annotations

import argparse

import fem_impact
from fem_impact.compare.convergence import cost
from fem_impact.solvers.kernel.form import build_form
from fem_impact.simulation import time_scales
from fem_impact.model.system import build_system, reference_inertia_margins
from fem_impact.solvers.kernel import relinearised

SCENE = "transverse-rigid"
UNCAPPED = "solver.max_steps=10000000"        # the default refuses the largest runs up front


def frame_figures(modes):
    """(ω_c rad/s, S/I_O) of the scene's clamped frame with `modes` cantilever modes."""
    system, form = _frame(modes)
    return 1.0 / form.coupled_period, min(reference_inertia_margins(system).values())


def rebuild_seconds(modes):
    """CPU s of one split's rebuild (`relinearised.split_form`) at t = 0's configuration."""
    system, form = _frame(modes)
    x0 = system.initial_state()[:system.nfree]
    return cost.timed_call(lambda: relinearised.split_form(system, x0, form)).cpu


def _frame(modes):
    system = build_system(fem_impact.load_scene(SCENE, [f"bodies.beam.modes.count={modes}"]))
    return system, build_form(system, *time_scales(system))


def reference_rtol(modes):
    return 1e-12 if modes <= 100 else 1e-10


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--counts", type=int, nargs="*", default=[30, 100, 300])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--jit", action="store_true", help="run the kernel compiled")
    parser.add_argument("--steps-per-split", type=int, nargs="*", default=[],
                        help="steps every split serves (default: the kernel's own choice)")
    args = parser.parse_args(argv)
    print(f"{SCENE}: modal-collocation rtol 1e-6 ({'compiled' if args.jit else 'interpreted'}), "
          "e_ref from DOP853")
    print(f"{'modes':>5} {'w_c rad/s':>10} {'S/I_O':>8} {'rebuild ms':>10} {'split':>5} {'steps':>6} "
          f"{'CPU s':>8} {'|e - e_ref|':>11} {'energy err':>10} {'ref rtol':>8}")
    times = []
    with cost.pinned_blas():
        for n in args.counts:
            w_c, margin = frame_figures(n)
            rebuild = rebuild_seconds(n)
            ref = cost.run_once(SCENE, cost.method_settings("DOP853", reference_rtol(n), n, SCENE)
                                + [UNCAPPED])[0]
            for per in args.steps_per_split or [None]:
                kernel = _timed_kernel(n, args, per)
                shown = per or relinearised.steps_per_split(kernel.result.system)
                print(f"{n:>5d} {w_c:>10.3e} {margin:>8.1e} {rebuild * 1e3:>10.2f} {shown:>5d} "
                      f"{kernel.result.solver['steps']:>6d} {kernel.cpu:>8.3f} "
                      f"{abs(kernel.result.e - ref.e):>11.1e} {kernel.result.energy_error:>10.1e} "
                      f"{reference_rtol(n):>8.0e}")
            times.append(kernel.cpu)
    if len(times) > 1 and not args.steps_per_split:
        print(f"time({args.counts[-1]}) / time({args.counts[0]}) = {times[-1] / times[0]:.1f}")


def _timed_kernel(n, args, per):
    """The kernel's timed run at n modes, every split serving `per` steps (None: its own choice)."""
    kept = relinearised.STEPS_PER_SPLIT, relinearised.SHARED_SPLIT_MARGIN
    if per is not None:
        relinearised.STEPS_PER_SPLIT, relinearised.SHARED_SPLIT_MARGIN = per, 0.0
    try:
        return cost.timed(SCENE, cost.method_settings(cost.MODAL, 1e-6, n, SCENE, args.jit)
                          + [UNCAPPED], args.repeats)
    finally:
        relinearised.STEPS_PER_SPLIT, relinearised.SHARED_SPLIT_MARGIN = kept


if __name__ == "__main__":
    main()
