"""Where Euler–Bernoulli stops, and what each theory costs: the pendulum (transverse-free)
under EB and Timoshenko (docs/timoshenko.md §6, §7).

    python benchmarks/theory_timing.py [--quick] [--repeats 1] [--json FILE]

Prints (interpreted modal kernel, BLAS on one thread, CPU/wall best of `repeats`):

1. e against the mode count under both theories at the paper's settings (L/r = 23.9), the
   EB e∞ and the Timoshenko e∞ (Richardson in 1/n over 160 and 320 modes) against the direct
   FE time integrations of both theories;
2. e∞ of both theories against slenderness (r scaled at fixed ρA and EI), the difference
   and the fitted exponent of its fall with r/L;
3. the cost of each theory at its converged mode count: EB 100 modes (|e(100) − e(150)| =
   7e-7), Timoshenko the two runs of its extrapolation; the direct FE references.
--quick: fewer counts and scales (a smoke run; its numbers are not converged).
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from fem_impact.compare.convergence import cost
from fem_impact.compare.references.direct_fe import direct_fe_transverse
from fem_impact.compare.references.direct_timoshenko import direct_fe_timoshenko
from fem_impact.compare.references.problems import PendulumImpact
from fem_impact.compare.theories import converged_e, format_study, theory_overrides, theory_study
from fem_impact import load_scene

SCENE = "transverse-free"
EB_CONVERGED = 100
TIMOSHENKO_PAIR = (160, 320)


def _direct(theory, scale, shear_ratio):
    problem = PendulumImpact(area=PendulumImpact().area / scale ** 2)
    start = time.process_time()
    result = (direct_fe_transverse(100, parameters=problem) if theory == "euler-bernoulli"
              else direct_fe_timoshenko(40, shear_ratio, parameters=problem))
    return result.e, time.process_time() - start


def _timing(theory, count, repeats):
    base = load_scene(SCENE)
    overrides = {"solver.jit": False, "solver.rtol": 1e-8, **theory_overrides(base, theory, count)}
    with cost.pinned_blas():
        t = cost.timed(SCENE, [f"{k}={json.dumps(v)}" for k, v in overrides.items()], repeats, 0.0)
    return t.cpu, t.wall, t.result.e


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--json", default=None)
    args = parser.parse_args(argv)
    counts = (10, 20) if args.quick else (10, 20, 40, 80, 160, 320)
    scales = (1.0, 0.1) if args.quick else (1.0, 0.5, 1 / 3, 0.2, 0.1, 1 / 30)
    pair = (10, 20) if args.quick else TIMOSHENKO_PAIR
    shear_ratio = load_scene(SCENE).bodies["beam"].shear_ratio
    out = {"counts": {}, "slenderness": [], "timing": {}}

    print("1. e against the mode count at the paper's settings (rtol 1e-8)")
    runs = theory_study(SCENE, counts=counts, rtol=1e-8)
    print(format_study(runs))
    out["counts"] = [r.__dict__ for r in runs]

    print("\n2. converged e against slenderness (ρA, EI fixed; r scaled)")
    print(f"{'L/r':>8} {'e_EB':>11} {'e_T (1/n)':>11} {'e_T direct':>11} {'e_T - e_EB':>11}")
    rows = []
    eb = converged_e(SCENE, "euler-bernoulli", 1.0, (EB_CONVERGED // 2, EB_CONVERGED))["e"]
    for scale in scales:
        t = converged_e(SCENE, "timoshenko", scale, pair)
        direct, _ = _direct("timoshenko", scale, shear_ratio)
        rows.append({"slenderness": t["slenderness"], "e_eb": eb, "e_timoshenko": t["e"],
                     "e_timoshenko_direct": direct})
        print(f"{t['slenderness']:>8.1f} {eb:>11.8f} {t['e']:>11.8f} {direct:>11.8f} "
              f"{t['e'] - eb:>11.2e}")
    slender = [r for r in rows if r["slenderness"] > 200]
    if len(slender) >= 2:
        x = np.log([1 / r["slenderness"] for r in slender])
        y = np.log([r["e_timoshenko"] - r["e_eb"] for r in slender])
        print(f"fitted exponent of e_T − e_EB against r/L (L/r > 200): {np.polyfit(x, y, 1)[0]:.3f}")
    out["slenderness"] = rows

    print("\n3. cost at the converged mode count (interpreted kernel, CPU s)")
    eb_cpu, eb_wall, eb_e = _timing("euler-bernoulli", EB_CONVERGED, args.repeats)
    t_runs = [_timing("timoshenko", n, args.repeats) for n in pair]
    d_eb = _direct("euler-bernoulli", 1.0, shear_ratio)
    d_t = _direct("timoshenko", 1.0, shear_ratio)
    print(f"  Euler–Bernoulli, {EB_CONVERGED} modes: {eb_cpu:.2f} s (wall {eb_wall:.2f}), e = {eb_e:.8f}")
    for n, (c, w, e) in zip(pair, t_runs):
        print(f"  Timoshenko, {n} modes: {c:.2f} s (wall {w:.2f}), e = {e:.8f}")
    print(f"  Timoshenko e∞ from both: {sum(c for c, _, _ in t_runs):.2f} s in all, "
          f"{sum(c for c, _, _ in t_runs) / eb_cpu:.1f}x EB")
    print(f"  direct FE, EB (100 Hermite): {d_eb[1]:.2f} s, e = {d_eb[0]:.8f}; "
          f"Timoshenko (40 P4/P3): {d_t[1]:.2f} s, e = {d_t[0]:.8f}")
    out["timing"] = {"eb": [eb_cpu, eb_wall, eb_e], "timoshenko": t_runs,
                     "direct_eb": d_eb, "direct_timoshenko": d_t}
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=2, default=float)
    return 0


if __name__ == "__main__":
    sys.exit(main())
