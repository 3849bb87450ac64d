"""What the direct FE reference's step solve costs: banded Cholesky against SuperLU.

    python benchmarks/reference_solve.py [--repeats 3]

In one process, BLAS pinned to one thread (threadpoolctl), alternating: the full FE model
of each problem (`compare.references.direct_fe`, default Δt) run with its step matrix
solved banded in reverse Cuthill–McKee order (`newmark._factorised`, the default) and by
SuperLU (as before 2026-12-25), best CPU time of `--repeats`, their ratio and both e.
The figures of docs/reports.md ("The full FE references solve banded") come from it.
"""

from __future__ import annotations

import argparse
import time

from scipy.sparse.linalg import splu
from threadpoolctl import threadpool_limits

from fem_impact.compare.references import newmark
from fem_impact.compare.references.direct_fe import direct_fe_axial, direct_fe_transverse

CASES = (("axial", direct_fe_axial, 400), ("transverse", direct_fe_transverse, 200))
SOLVES = {"banded": newmark._factorised, "SuperLU": lambda S: splu(S.tocsc()).solve}


def timed(run, elements, factorised):
    """(CPU s, e) of one reference run with `factorised` as its step solve."""
    kept, newmark._factorised = newmark._factorised, factorised
    try:
        start = time.process_time()
        e = run(elements).e
        return time.process_time() - start, e
    finally:
        newmark._factorised = kept


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    print("direct FE reference: CPU s of one run, best of alternating repeats, BLAS on one thread")
    print(f"{'problem':<11}{'elements':>9}{'banded':>9}{'SuperLU':>9}{'ratio':>7}  e banded / e SuperLU")
    with threadpool_limits(1):
        for name, run, elements in CASES:
            best, e = {}, {}
            for _ in range(args.repeats):
                for label, factorised in SOLVES.items():
                    cpu, e[label] = timed(run, elements, factorised)
                    best[label] = min(best.get(label, cpu), cpu)
            print(f"{name:<11}{elements:>9}{best['banded']:>9.3f}{best['SuperLU']:>9.3f}"
                  f"{best['banded'] / best['SuperLU']:>7.2f}  {e['banded']:.12f} / {e['SuperLU']:.12f}")


if __name__ == "__main__":
    main()
