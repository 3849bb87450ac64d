"""The nonlinear loop's modal transform, compiled: its dense block read transposed or not.

    python benchmarks/modal_transform.py [--counts 31 101 301] [--repeats 5]

x = T η on a dense block of n coordinates, as the compiled loop runs it (about 60 times a
step of a clamped frame): `form.to_physical_into` with the block transposed (its inner
loop runs along a row over independent sums, which vectorises) against the same product
row by row (`equations.matmul(phi, eta)`, one chain of dependent additions per row, the
loop before). Both add the same products in the same order: the last column says so.
Best of `--repeats` alternating rounds, CPU µs a transform (docs/kernel.md §5).
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def _loops():
    """(transposed, row by row): compiled loops of `repeat` transforms each."""
    import numba

    from fem_impact.model.equations import matmul
    from fem_impact.solvers.kernel import jit
    from fem_impact.solvers.kernel.form import to_physical_into
    jit._register_jitable()

    def row_by_row(nr, r_idx, e_idx, phi_r, e_scale, eta, x):
        x[r_idx] = matmul(phi_r, eta[:nr])
        x[e_idx] = eta[nr:] * e_scale

    def repeated(transform):
        def loop(nr, r_idx, e_idx, block, e_scale, eta, x, repeat):
            for _ in range(repeat):
                transform(nr, r_idx, e_idx, block, e_scale, eta, x)
                eta[0] = x[0] * 1e-300          # a dependence between repeats
        return numba.njit(loop)

    return repeated(to_physical_into), repeated(numba.njit(row_by_row))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--counts", type=int, nargs="*", default=[31, 101, 301])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    transposed, rows = _loops()
    rng = np.random.default_rng(0)
    print("x = T η, compiled: CPU µs a transform, best of alternating rounds")
    print(f"{'coordinates':>11} {'transposed':>11} {'row by row':>11} {'ratio':>6} {'same sums':>10}")
    for n in args.counts:
        phi = rng.standard_normal((n, n))
        phi_t = np.ascontiguousarray(phi.T)
        r_idx, e_idx, e_scale = np.arange(n), np.zeros(0, dtype=np.int64), np.zeros(0)
        eta, x, y = rng.standard_normal(n), np.empty(n), np.empty(n)
        repeat = max(1, int(2e7 / n ** 2))
        best = {"transposed": np.inf, "rows": np.inf}
        for _ in range(args.repeats + 1):                 # the first round compiles
            for name, loop, block, out in (("transposed", transposed, phi_t, x), ("rows", rows, phi, y)):
                start = time.process_time()
                loop(n, r_idx, e_idx, block, e_scale, eta.copy(), out, repeat)
                best[name] = min(best[name], (time.process_time() - start) / repeat)
        transposed(n, r_idx, e_idx, phi_t, e_scale, eta.copy(), x, 1)
        rows(n, r_idx, e_idx, phi, e_scale, eta.copy(), y, 1)
        print(f"{n:>11} {best['transposed'] * 1e6:>11.2f} {best['rows'] * 1e6:>11.2f} "
              f"{best['rows'] / best['transposed']:>6.2f} {bool(np.array_equal(x, y))!s:>10}")


if __name__ == "__main__":
    main()
