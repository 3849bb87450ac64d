"""The secular solve's passes over the poles, compiled with `arrowhead.VECTORISED` or with numba's defaults.

    python benchmarks/secular_sums.py [--counts 100 300 1000] [--repeats 5]

Per mode count of transverse-rigid, on M at t = 0 (its poles dⱼ and weights cⱼ, as
`arrowhead.arrowhead_eigen` forms them): one pass of `arrowhead.pole_sums` for every root
(the poles below its interval and above, at the middle of the interval: what each
iteration of `secular_root` does), compiled twice in this process, once with the
function's own options (sums reassociated, numpy's error model: SIMD lanes) and once
with numba's defaults (Python's error model, sums in order: scalar), timed alternately
(compare.convergence.cost.alternating, CPU time, best of `--repeats`; no BLAS is called).
The last column is the largest relative difference of the sums: rounding only
(docs/kernel.md §5).
"""

from __future__ import annotations

import argparse

import numpy as np

import fem_impact
from fem_impact.compare.convergence.cost import alternating
from fem_impact.model.system import build_system
from fem_impact.solvers.kernel import arrowhead, form


def poles(count):
    """(d, c) ascending: the secular equation's poles and weights of the frame at t = 0."""
    system = build_system(fem_impact.load_scene("transverse-rigid", [f"bodies.beam.modes.count={count}"]))
    M, K, _ = form.reduced_linear_part(system, system.q_base)
    m, k, b = np.diag(M)[1:], K[1:], M[1:, 0]
    d, c = k / m, b * b * (k / m) / m
    order = np.argsort(d)
    return np.ascontiguousarray(d[order]), np.ascontiguousarray(c[order])


def _passes(sums):
    """A compiled loop of one pass for every root with the compiled `sums`."""
    import numba

    @numba.njit
    def passes(d, c, g, out):
        N = d.shape[0]
        for i in range(N - 1):
            origin, tau = d[i], 0.5 * (d[i + 1] - d[i])
            psi, dpsi = sums(d[:i + 1], c[:i + 1], origin, tau, g[:i + 1])
            phi, dphi = sums(d[i + 1:], c[i + 1:], origin, tau, g[i + 1:])
            out[i, 0], out[i, 1] = psi + phi, dpsi + dphi
        return out
    return passes


def main(argv=None):
    import numba
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--counts", type=int, nargs="*", default=[100, 300, 1000])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    loops = {"vectorised": _passes(numba.njit(**arrowhead.VECTORISED)(arrowhead.pole_sums)),
             "scalar": _passes(numba.njit(arrowhead.pole_sums))}
    print(f"transverse-rigid at t = 0: CPU ms of one pass over the poles for every root, best of "
          f"{args.repeats} alternating rounds, in one process")
    print(f"{'modes':>5} {'vectorised':>10} {'scalar':>9} {'scalar/vectorised':>17} {'largest rel. diff':>17}")
    for count in args.counts:
        d, c = poles(count)
        g = np.empty_like(d)
        outs = {name: np.empty((d.shape[0] - 1, 2)) for name in loops}
        for name, loop in loops.items():                 # compiled before it is timed
            loop(d, c, g, outs[name])
        t = alternating({name: (lambda loop=loop, out=outs[name]: loop(d, c, g, out))
                         for name, loop in loops.items()}, repeats=args.repeats)
        diff = np.max(np.abs(outs["vectorised"] - outs["scalar"]) / np.abs(outs["scalar"]))
        print(f"{count:5d} {1e3 * t['vectorised'].cpu:10.3f} {1e3 * t['scalar'].cpu:9.3f} "
              f"{t['scalar'].cpu / t['vectorised'].cpu:17.2f} {diff:17.1e}")


if __name__ == "__main__":
    main()
