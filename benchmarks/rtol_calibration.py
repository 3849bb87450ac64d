"""The default rtol against the documented accuracy of e (issue 16, item 4).

    python benchmarks/rtol_calibration.py [--rtols 1e-6 2e-6 3e-6 5e-6 1e-5] [--accuracy 1e-8]

For every built-in scene at its defaults, the modal kernel at each rtol: |e − e_golden|
(e_golden: DOP853 at rtol 1e-12, tests/validation/golden.json, itself within 3e-11) and
the steps taken; then the VARIANTS (a built-in scene at another mode count, which the
mode-count studies run; e_ref from DOP853 at rtol 1e-12 computed here). The verdict names
the loosest rtol whose error on every row is within the documented accuracy: the default
should be that one (fewer steps would miss it somewhere; more would be spent for nothing). Errors are not monotone in rtol (the error
estimate's cancellations), so only the scanned values are claimed. Each row's error is
the larger of the interpreted and (where numba is installed) compiled runs, BLAS on one
thread.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

import fem_impact
from fem_impact.compare.convergence.cost import pinned_blas
from fem_impact.scene.description import DEFAULT_RTOL, MODAL_METHOD
from fem_impact.solvers.kernel import jit

GOLDEN = Path(__file__).resolve().parents[1] / "tests" / "validation" / "golden.json"
# (scene, flexible body, modes): the clamped frame at the counts of
# tests/validation/test_clamped_frame.py, where the kernel at 2e-6 missed at 40 modes
VARIANTS = (("transverse-rigid", "beam", 10), ("transverse-rigid", "beam", 40))


def paths():
    """The kernel's paths a user's runs take: interpreted, and compiled where numba runs."""
    compiled = jit.numba_available() and os.environ.get("FEM_IMPACT_JIT") != "0"
    return ("solver.jit=false", "solver.jit=true") if compiled else ("solver.jit=false",)


def rows_of(scene, overrides, e_ref, rtols):
    """[(rtol, |e − e_ref|, steps)] of the kernel on `scene` with `overrides`: the larger
    error of its paths (their round-off differs, and near a step-size decision that moves
    e by more than round-off), the steps of the last."""
    rows = []
    for rtol in rtols:
        error, steps = 0.0, 0
        for path in paths():
            result = fem_impact.simulate(fem_impact.load_scene(scene, overrides + [
                f"solver.rtol={rtol!r}", path]))
            error, steps = max(error, abs(result.e - e_ref)), result.solver["steps"]
        rows.append((rtol, error, steps))
    return rows


def scan(rtols) -> dict:
    """{row name: [(rtol, |Δe|, steps)]} against the golden values, then the variants."""
    golden = json.loads(GOLDEN.read_text())["scenes"]
    out = {scene: rows_of(scene, [], g["e"], rtols) for scene, g in golden.items()}
    for scene, body, modes in VARIANTS:
        count = [f"bodies.{body}.modes.count={modes}"]
        e_ref = fem_impact.simulate(fem_impact.load_scene(scene, count + [
            'solver.method="DOP853"', "solver.rtol=1e-12"])).e
        out[f"{scene}@{modes}"] = rows_of(scene, count, e_ref, rtols)
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rtols", type=float, nargs="*", default=[1e-6, 2e-6, 3e-6, 5e-6, 1e-5])
    parser.add_argument("--accuracy", type=float, default=1e-8,
                        help="the documented accuracy of e at the default (docs/kernel.md §3)")
    args = parser.parse_args(argv)
    default = DEFAULT_RTOL[MODAL_METHOD]
    with pinned_blas():
        table = scan(sorted(args.rtols))
    print(f"|e - e_golden| / steps per rtol (modal kernel, the larger of {len(paths())} path(s); e_golden "
          f"DOP853 rtol 1e-12); default rtol {default:g}")
    print(f"{'scene(@modes)':<20}" + "".join(f"{r:>17.0e}" for r in sorted(args.rtols)))
    for scene, rows in table.items():
        print(f"{scene:<20}" + "".join(f"{err:>10.1e} / {steps:>4d}" for _, err, steps in rows))
    worst = {r: max(rows[i][1] for rows in table.values()) for i, r in enumerate(sorted(args.rtols))}
    print("largest error: " + ", ".join(f"{r:.0e}: {w:.1e}" for r, w in worst.items()))
    meeting = [r for r, w in worst.items() if w <= args.accuracy]
    loosest = max(meeting) if meeting else None
    verdict = ("none of the scanned rtols" if loosest is None else f"rtol {loosest:g}")
    print(f"loosest scanned rtol within {args.accuracy:g} on every built-in scene and variant: {verdict}"
          + ("" if loosest is None else
             f" ({'the default' if loosest == default else 'not the default'})"))


if __name__ == "__main__":
    main()
