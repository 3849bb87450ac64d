"""The nonlinear loop's modal transform, compiled: its dense block read transposed or not, once for x and ẋ or once each.

    python benchmarks/modal_transform.py [--counts 31 101 301] [--repeats 5]

A forcing's transforms on dense blocks of n coordinates, as the compiled loop runs them
(about 20 times a step of a clamped frame, `collocation.nonlinear_forcing`): x = T η and
ẋ = T η̇, then the accelerations back, T⁻¹ẍ (`form.to_modal_into`, the same in every
row), so that the two blocks share the caches as in the loop. The state's transforms by
`form.to_physical_into` (the block transposed, both states in one pass over it:
`equations.matmul_pair`) against the same block read once a state (`equations.matmul`
twice, the loop before 2026-12-25) and against the products row by row
(`equations.matmul(phi, eta)`, one chain of dependent additions per row, the loop before
2026-12-24). All add the same products in the same order: the last column says so. Best
of `--repeats` alternating rounds, CPU µs a forcing's three transforms (docs/kernel.md §5).
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def _loops():
    """{name: compiled loop of `repeat` state transforms}."""
    import numba

    from fem_impact.model.equations import matmul
    from fem_impact.solvers.kernel import jit
    from fem_impact.solvers.kernel.form import to_modal_into, to_physical_into
    jit._register_jitable()

    def once_each(nr, r_idx, e_idx, phi_r_t, e_scale, eta, vel, x, xd):
        x[r_idx] = matmul(eta[:nr], phi_r_t)
        xd[r_idx] = matmul(vel[:nr], phi_r_t)
        x[e_idx], xd[e_idx] = eta[nr:] * e_scale, vel[nr:] * e_scale

    def row_by_row(nr, r_idx, e_idx, phi_r, e_scale, eta, vel, x, xd):
        x[r_idx] = matmul(phi_r, eta[:nr])
        xd[r_idx] = matmul(phi_r, vel[:nr])
        x[e_idx], xd[e_idx] = eta[nr:] * e_scale, vel[nr:] * e_scale

    def repeated(transform):
        def loop(nr, r_idx, e_idx, block, inverse_t, e_scale, eta, vel, x, xd, f, repeat):
            for _ in range(repeat):
                transform(nr, r_idx, e_idx, block, e_scale, eta, vel, x, xd)
                to_modal_into(nr, r_idx, e_idx, inverse_t, e_scale, xd, f)
                eta[0] = f[0] * 1e-300          # a dependence between repeats
        return numba.njit(loop)

    return {"paired": repeated(to_physical_into), "once each": repeated(numba.njit(once_each)),
            "row by row": repeated(numba.njit(row_by_row))}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--counts", type=int, nargs="*", default=[31, 101, 301])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    loops = _loops()
    rng = np.random.default_rng(0)
    print("x = T η and ẋ = T η̇ (then T⁻¹ẍ), compiled: CPU µs a forcing's transforms, best of alternating rounds")
    print(f"{'coordinates':>11} {'paired':>8} {'once each':>10} {'row by row':>11} {'each/paired':>11} "
          f"{'rows/paired':>11} {'same sums':>10}")
    for n in args.counts:
        phi = rng.standard_normal((n, n))
        blocks = {"paired": np.ascontiguousarray(phi.T), "once each": np.ascontiguousarray(phi.T),
                  "row by row": phi}
        r_idx, e_idx, e_scale = np.arange(n), np.zeros(0, dtype=np.int64), np.zeros(0)
        inverse_t = np.ascontiguousarray(rng.standard_normal((n, n)))
        eta, vel = rng.standard_normal(n), rng.standard_normal(n)
        repeat = max(1, int(1e7 / n ** 2))
        best = dict.fromkeys(loops, np.inf)
        for _ in range(args.repeats + 1):                 # the first round compiles
            for name, loop in loops.items():
                x, xd, f = np.empty(n), np.empty(n), np.empty(n)
                start = time.process_time()
                loop(n, r_idx, e_idx, blocks[name], inverse_t, e_scale, eta.copy(), vel, x, xd, f, repeat)
                best[name] = min(best[name], (time.process_time() - start) / repeat)
        states = {}
        for name, loop in loops.items():
            states[name] = np.empty(n), np.empty(n)
            loop(n, r_idx, e_idx, blocks[name], inverse_t, e_scale, eta.copy(), vel, *states[name], np.empty(n), 1)
        same = all(np.array_equal(a, b) for s in states.values() for a, b in zip(s, states["paired"]))
        print(f"{n:>11} {best['paired'] * 1e6:>8.2f} {best['once each'] * 1e6:>10.2f} "
              f"{best['row by row'] * 1e6:>11.2f} {best['once each'] / best['paired']:>11.2f} "
              f"{best['row by row'] / best['paired']:>11.2f} {same!s:>10}")


if __name__ == "__main__":
    main()
