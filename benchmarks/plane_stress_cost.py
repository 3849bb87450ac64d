"""What a plane-stress body costs against its 1D twin, and where their e part ways.

For each scene (the rod: axial-free with h = 2 cm, symmetric modes; the pendulum:
transverse-free, h = √(12 I/A)) and mode count: e and the wall time of `fem_impact.simulate`
(the FE mesh, the eigen-solve and the run; the 1D bodies' modes are closed forms), under
the 1D theory and plane stress, at the depth scales given (compare.convergence.theories).

    python benchmarks/plane_stress_cost.py --scene axial-free --counts 30 60 122 240
    python benchmarks/plane_stress_cost.py --scene transverse-free --counts 30 60 --scales 1 0.5 0.25
"""

from __future__ import annotations

import argparse
import time

import fem_impact
from fem_impact.compare.convergence.theories import reference_depth, theory_overrides


def measure(scene, theory, scale, count, rtol, extra):
    overrides = theory_overrides(scene, theory, scale, count) + [f"solver.rtol={rtol!r}"]
    if theory == "plane-stress":
        overrides += extra
    start = time.perf_counter()
    result = fem_impact.simulate(fem_impact.load_scene(scene, overrides))
    return result.e, time.perf_counter() - start


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default="axial-free")
    parser.add_argument("--counts", type=int, nargs="+", default=[30, 60, 122])
    parser.add_argument("--scales", type=float, nargs="+", default=[1.0])
    parser.add_argument("--rtol", type=float, default=1e-8)
    args = parser.parse_args(argv)
    # the axial impact loads the mid-line along x: the symmetric modes are its whole response
    extra = ["bodies.rod.modes.symmetric=true"] if args.scene.startswith("axial") else []
    body = next(b for b in fem_impact.load_scene(args.scene).bodies.values() if hasattr(b, "length"))
    print(f"{args.scene}: L = {body.length} m, h0 = {reference_depth(body):.4g} m, rtol {args.rtol:g}")
    print(f"{'L/h':>6} {'modes':>6} {'e 1D':>10} {'t 1D s':>7} {'e plane':>10} {'t plane s':>9} {'difference':>11}")
    for scale in args.scales:
        for count in args.counts:
            e1, t1 = measure(args.scene, "1d", scale, count, args.rtol, extra)
            e2, t2 = measure(args.scene, "plane-stress", scale, count, args.rtol, extra)
            slender = body.length / (scale * reference_depth(body))
            print(f"{slender:6.1f} {count:6d} {e1:10.6f} {t1:7.2f} {e2:10.6f} {t2:9.2f} {e2 - e1:+11.2e}", flush=True)


if __name__ == "__main__":
    main()
