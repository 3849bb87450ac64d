"""The default rtol against the documented accuracy of e (issue 16, item 4).

    python benchmarks/rtol_calibration.py [--rtols 1e-6 2e-6 3e-6 5e-6 1e-5] [--accuracy 1e-8]

For every built-in scene at its defaults, the modal kernel at each rtol: |e − e_golden|
(e_golden: DOP853 at rtol 1e-12, tests/validation/golden.json, itself within 3e-11) and
the steps taken. The verdict names the loosest rtol whose error on every scene is within
the documented accuracy: the default should be that one (fewer steps would miss it
somewhere; more would be spent for nothing). Errors are not monotone in rtol (the error
estimate's cancellations), so only the scanned values are claimed. The kernel runs
compiled where numba is installed (`jit.enable()`), BLAS on one thread.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import fem_impact
from fem_impact.compare.convergence.cost import pinned_blas
from fem_impact.scene.description import DEFAULT_RTOL, MODAL_METHOD
from fem_impact.solvers.kernel import jit

GOLDEN = Path(__file__).resolve().parents[1] / "tests" / "validation" / "golden.json"


def scan(rtols) -> dict:
    """{scene: [(rtol, |Δe|, steps)]} against the golden values."""
    golden = json.loads(GOLDEN.read_text())["scenes"]
    out = {}
    for scene, g in golden.items():
        rows = []
        for rtol in rtols:
            result = fem_impact.simulate(fem_impact.load_scene(scene, [f"solver.rtol={rtol!r}"]))
            rows.append((rtol, abs(result.e - g["e"]), result.solver["steps"]))
        out[scene] = rows
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rtols", type=float, nargs="*", default=[1e-6, 2e-6, 3e-6, 5e-6, 1e-5])
    parser.add_argument("--accuracy", type=float, default=1e-8,
                        help="the documented accuracy of e at the default (docs/kernel.md §3)")
    args = parser.parse_args(argv)
    default = DEFAULT_RTOL[MODAL_METHOD]
    jit.enable()
    with pinned_blas():
        table = scan(sorted(args.rtols))
    print(f"|e - e_golden| / steps per rtol (modal kernel; e_golden DOP853 rtol 1e-12); default rtol {default:g}")
    print(f"{'scene':<17}" + "".join(f"{r:>17.0e}" for r in sorted(args.rtols)))
    for scene, rows in table.items():
        print(f"{scene:<17}" + "".join(f"{err:>10.1e} / {steps:>4d}" for _, err, steps in rows))
    worst = {r: max(rows[i][1] for rows in table.values()) for i, r in enumerate(sorted(args.rtols))}
    print("largest error: " + ", ".join(f"{r:.0e}: {w:.1e}" for r, w in worst.items()))
    meeting = [r for r, w in worst.items() if w <= args.accuracy]
    loosest = max(meeting) if meeting else None
    verdict = ("none of the scanned rtols" if loosest is None else f"rtol {loosest:g}")
    print(f"loosest scanned rtol within {args.accuracy:g} on every built-in scene: {verdict}"
          + ("" if loosest is None else
             f" ({'the default' if loosest == default else 'not the default'})"))


if __name__ == "__main__":
    main()
