"""A clamped frame's eigen-solve: its secular equation against the dense solve.

    python benchmarks/clamped_eigen.py [--counts 20 30 60 100 150 300 1000] [--repeats 5]

Per mode count of transverse-rigid, on M(q) at t = 0: the CPU ms of one solve by the
frame's secular equation (`fem_impact.solvers.kernel.arrowhead`, Φ⁻¹ = ΦᵀM included) and
by the dense solve a split made before it (`form._eigen` with the secular path switched
off, LAPACK called directly, ΦᵀM included), their ratio, and each solve's largest
relative Newton correction of the secular equation at its ω² (how far from a root).
Best of alternating rounds (compare.convergence.cost.alternating), BLAS pinned to one
thread (SciPy's OpenBLAS included). `form.ARROWHEAD_FROM` is where the ratio crosses 1.
"""

from __future__ import annotations

import argparse

import numpy as np

import fem_impact
from fem_impact.compare.convergence.cost import alternating, pinned_blas
from fem_impact.model.system import build_system
from fem_impact.solvers.kernel import form
from fem_impact.solvers.kernel.arrowhead import arrowhead_eigen


def dense(M, K):
    """The dense solve of `form._eigen` (ω, Φ, ΦᵀM), whatever the size."""
    threshold, form.ARROWHEAD_FROM = form.ARROWHEAD_FROM, 10 ** 9
    try:
        return form._eigen(M, K, direct=True)
    finally:
        form.ARROWHEAD_FROM = threshold


def newton_correction(M, K, w):
    """Largest |f(ω²)/f′(ω²)|/ω² of the secular equation over the nonzero ω, in extended
    precision, on coefficients formed as `arrowhead` forms them."""
    m, k, b = np.diag(M)[1:], K[1:], M[1:, 0]
    d, c = (k / m).astype(np.longdouble), (b * b * (k / m) / m).astype(np.longdouble)
    s = np.longdouble(M[0, 0] - np.sum(b * b / m))
    lam = np.asarray(w[w > 0], dtype=np.longdouble) ** 2
    gaps = d[None, :] - lam[:, None]
    return float(np.max(np.abs((s + (c / gaps).sum(axis=1)) / (c / gaps ** 2).sum(axis=1) / lam)))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--counts", type=int, nargs="*", default=[20, 30, 60, 100, 150, 300, 1000])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    print(f"transverse-rigid at t = 0: CPU ms of one eigen-solve, best of {args.repeats} alternating "
          "rounds, BLAS on one thread")
    print(f"{'modes':>5} {'secular':>9} {'dense':>9} {'dense/secular':>13} {'root err secular':>17} "
          f"{'root err dense':>15}")
    with pinned_blas():
        for count in args.counts:
            system = build_system(fem_impact.load_scene("transverse-rigid", [f"bodies.beam.modes.count={count}"]))
            M, K, _ = form.reduced_linear_part(system, system.q_base)
            t = alternating({"secular": lambda M=M, K=K: arrowhead_eigen(M, K),
                             "dense": lambda M=M, K=K: dense(M, K)},
                            repeats=args.repeats)
            secular_w = np.sqrt(t["secular"].result[0])
            print(f"{count:5d} {1e3 * t['secular'].cpu:9.2f} {1e3 * t['dense'].cpu:9.2f} "
                  f"{t['dense'].cpu / t['secular'].cpu:13.2f} {newton_correction(M, K, secular_w):17.1e} "
                  f"{newton_correction(M, K, t['dense'].result[0]):15.1e}")


if __name__ == "__main__":
    main()
