"""What the clamped frame costs the modal kernel: transverse-rigid against its mode count.

    python benchmarks/clamped_frame.py [--counts 30 100 300] [--repeats 3] [--jit]

Per mode count (BLAS pinned to one thread): the frame's coupled frequency ω_c and scaled
reference inertia S/I_O, the kernel's steps and CPU time at the default rtol (best of
`--repeats`, interpreted unless --jit) and |e − e_ref|, with e_ref from DOP853 at rtol
1e-12 (1e-10 above 100 modes, where rtol 1e-12 takes too long); then time(last)/time(first).
The figures of docs/kernel.md §5 come from it. The kernel splits every step of a clamped
frame at its own configuration (`fem_impact.solvers.kernel.relinearised`), so its steps do
not follow ω_c; DOP853's do (300 modes: minutes).
"""

from __future__ import annotations

import argparse

import fem_impact
from fem_impact.compare.convergence import cost
from fem_impact.solvers.kernel.form import build_form
from fem_impact.simulation import time_scales
from fem_impact.model.system import build_system, reference_inertia_margins

SCENE = "transverse-rigid"
UNCAPPED = "solver.max_steps=10000000"        # the default refuses the largest runs up front


def frame_figures(modes):
    """(ω_c rad/s, S/I_O) of the scene's clamped frame with `modes` cantilever modes."""
    system = build_system(fem_impact.load_scene(SCENE, [f"bodies.beam.modes.count={modes}"]))
    form = build_form(system, *time_scales(system))
    return 1.0 / form.coupled_period, min(reference_inertia_margins(system).values())


def reference_rtol(modes):
    return 1e-12 if modes <= 100 else 1e-10


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--counts", type=int, nargs="*", default=[30, 100, 300])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--jit", action="store_true", help="run the kernel compiled")
    args = parser.parse_args(argv)
    print(f"{SCENE}: modal-collocation rtol 1e-6 ({'compiled' if args.jit else 'interpreted'}), "
          "e_ref from DOP853")
    print(f"{'modes':>5} {'w_c rad/s':>10} {'S/I_O':>8} {'steps':>6} {'CPU s':>8} "
          f"{'|e - e_ref|':>11} {'ref rtol':>8}")
    times = []
    with cost.pinned_blas():
        for n in args.counts:
            w_c, margin = frame_figures(n)
            kernel = cost.timed(SCENE, cost.method_settings(cost.MODAL, 1e-6, n, SCENE, args.jit)
                                + [UNCAPPED], args.repeats)
            ref = cost.run_once(SCENE, cost.method_settings("DOP853", reference_rtol(n), n, SCENE)
                                + [UNCAPPED])[0]
            times.append(kernel.cpu)
            print(f"{n:>5d} {w_c:>10.3e} {margin:>8.1e} {kernel.result.solver['steps']:>6d} "
                  f"{kernel.cpu:>8.2f} {abs(kernel.result.e - ref.e):>11.1e} {reference_rtol(n):>8.0e}")
    if len(times) > 1:
        print(f"time({args.counts[-1]}) / time({args.counts[0]}) = {times[-1] / times[0]:.1f}")


if __name__ == "__main__":
    main()
