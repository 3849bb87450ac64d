"""Draw the README's two figures into docs/figures/ with the report's own figure code.

    python tools/docs_figures.py [convergence|cost]   # from the repository root; both by default

* docs/figures/convergence.png: e(n) of the paper's rod, free and rigid attachment,
  analytic modes n = 1…200 at rtol 1e-8, extrapolated to n → ∞ (compare.convergence.study).
* docs/figures/cost.png: |e − e_ref| against CPU time per run at 30 modes, the default
  method against DOP853 over tolerances, e_ref from DOP853 at rtol 1e-12
  (compare.convergence.cost.pareto, the report's "accuracy against CPU time").

Conditions (printed too): the convergence study with the default kernel (the compiled
core; it is no timing), the cost figure with the default (solver.jit = "auto": the linear
axial-free compiled from a warm cache, the nonlinear transverse-free compiled if its loop
is cached, else interpreted: the output says which), BLAS pinned to one thread, CPU time by
time.process_time, best of five repeats.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from fem_impact.compare.convergence import cost
from fem_impact.compare.convergence.study import convergence_study
from fem_impact.compare.report import figures
from fem_impact.simulation import warm_up
from fem_impact.solvers.kernel import jit

OUT = Path("docs/figures")

def kernel(scene) -> str:
    """What "auto" runs for `scene` here (jit.use_compiled)."""
    if scene.startswith("axial"):
        return "compiled core"
    return "compiled loop, cached" if jit.use_compiled("auto", False) else "interpreted"

REPEATS = 5           # best of: a shared machine's load inflates single CPU times


def convergence(out: Path) -> list:
    studies = [convergence_study(scene, n_max=200, overrides=["solver.rtol=1e-8"],
                                 progress=False) for scene in ("axial-free", "axial-rigid")]
    out.write_bytes(figures.convergence_figure(studies))
    return studies


def accuracy_cost(out: Path) -> dict:
    with cost.pinned_blas():
        warm_up()                    # the compiled core compiled or loaded before timing
        fronts = {scene: {f"{method} ({kernel(scene)})" if method == cost.MODAL else method: rows
                          for (method, _), rows in cost.pareto(scene, (30,), (1e-4, 1e-6, 1e-8),
                                                               repeats=REPEATS).items()}
                  for scene in ("axial-free", "transverse-free")}
    out.write_bytes(figures.pareto_figure(fronts))
    return fronts


def main(which=("convergence", "cost")) -> int:
    OUT.mkdir(parents=True, exist_ok=True)
    if "convergence" in which:
        print("e(n), analytic modes, rtol 1e-8, the default kernel (the compiled core):")
        for s in convergence(OUT / "convergence.png"):
            fit = s.extrapolation
            print(f"  {s.label}: e(n={s.counts[-1]}) = {s.e[-1]:.9f}, e∞ = {fit.e_inf:.9f} "
                  f"± {fit.error_estimate:.1e}, fitted p = {fit.rate:.2f}")
        print(f"  wrote {OUT / 'convergence.png'}")
    if "cost" in which:
        load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
        print("|e − e_ref| and CPU time per run, 30 modes, the default solver.jit = \"auto\" (the "
              f"linear axial-free compiled, cache warm; the nonlinear transverse-free {kernel('transverse-free')}), "
              f"BLAS on one thread, best of {REPEATS}; {os.cpu_count()} cores, load "
              f"average {load} (1, 5, 15 min) at the start:")
        for scene, methods in accuracy_cost(OUT / "cost.png").items():
            for method, rows in methods.items():
                cells = ", ".join(f"rtol {r[0]:.0e}: {r[2]:.1e} in {r[1] * 1e3:.0f} ms" for r in rows)
                print(f"  {scene}, {method}: {cells}")
        print(f"  wrote {OUT / 'cost.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(tuple(sys.argv[1:]) or ("convergence", "cost")))
