"""What BLAS's threads cost a run: the threads numpy's OpenBLAS starts by itself against one.

    python benchmarks/blas_threads.py [--repeats 3]

Per scene and mode count (compiled as the default runs it, warm): the CPU and wall time of
one `simulate` with BLAS's own threads (the library's pin disabled) and with one thread
(threadpoolctl around the call), best of alternating repeats with a pause before each, their
ratios, and which of the two the library runs by default ("pins": a clamped frame of at
least `blas.PIN_SIZE` reduced coordinates, fem_impact/solvers/blas.py). Unlike the other
benchmarks this one does not pin BLAS for all it times: the threads are what it measures.
The figures of docs/performance.md ("BLAS threads") come from it.
"""

from __future__ import annotations

import argparse
import functools
import os
import time

from threadpoolctl import threadpool_info

import fem_impact
from fem_impact.compare.convergence import cost
from fem_impact.solvers import blas

SETTLE_S = 0.5           # s of pause before each timing (OpenBLAS spins about 0.1 s)
CASES = (("transverse-rigid", "beam", 30), ("transverse-rigid", "beam", 64),
         ("transverse-rigid", "beam", 80), ("transverse-rigid", "beam", 100),
         ("free-beam", "beam", 100), ("transverse-free", "beam", 200), ("axial-rigid", "rod", 1000))


def with_threads(call):
    """`call` with BLAS's own threads: the library's pin disabled."""
    def run():
        kept, blas.PIN_SIZE = blas.PIN_SIZE, 10 ** 9
        try:
            return call()
        finally:
            blas.PIN_SIZE = kept
    return run


def one_thread(call):
    """`call` with BLAS on one thread."""
    def run():
        with blas.one_thread():
            return call()
    return run


def alternating_settled(calls, repeats):
    """Best (CPU, wall) `cost.Timing` of each call, timed in turn `repeats` times, after a
    pause: OpenBLAS's threads keep spinning for a while after their last call, and would
    be counted against the next candidate."""
    best = [None] * len(calls)
    for _ in range(repeats):
        for i, call in enumerate(calls):
            time.sleep(SETTLE_S)
            t = cost.timed_call(call, 1)
            best[i] = t if best[i] is None else cost.Timing(t.result, min(t.cpu, best[i].cpu),
                                                              min(t.wall, best[i].wall))
    return best


def pins(scene, modes):
    """Whether the library runs this case on one thread by default."""
    return scene.startswith("transverse-rigid") and modes + 1 >= blas.PIN_SIZE


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    blas.controller()
    threads = sorted({lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"})
    print(f"{os.cpu_count()} CPUs, OpenBLAS threads by default: {threads}; load average "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}; PIN_SIZE = {blas.PIN_SIZE}")
    print(f"{'scene':<17} {'modes':>5} {'pins':>4} {'threads CPU ms':>14} {'wall ms':>8} "
          f"{'one CPU ms':>10} {'wall ms':>8} {'CPU ratio':>9} {'wall ratio':>10}")
    for scene_name, body, modes in CASES:
        scene = fem_impact.load_scene(scene_name, [f"bodies.{body}.modes.count={modes}"])
        fem_impact.simulate(scene)                       # warm: compiled, forms cached
        call = functools.partial(fem_impact.simulate, scene)
        a, b = alternating_settled([with_threads(call), one_thread(call)], args.repeats)
        print(f"{scene_name:<17} {modes:>5d} {'yes' if pins(scene_name, modes) else 'no':>4} "
              f"{a.cpu * 1e3:>14.1f} {a.wall * 1e3:>8.1f} {b.cpu * 1e3:>10.1f} {b.wall * 1e3:>8.1f} "
              f"{a.cpu / b.cpu:>9.2f} {a.wall / b.wall:>10.2f}")
    print("ratios: threads / one thread (above 1: the threads cost more)")


if __name__ == "__main__":
    main()
