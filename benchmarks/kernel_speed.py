"""The modal kernel against SciPy's DOP853 and a hand-written model: error in e and CPU time.

    python benchmarks/kernel_speed.py [--quick] [--repeats 3] [--scenes ...] [--json FILE]

Prints, in one run (BLAS pinned to one thread, CPU times best of alternating repeats):

1. per built-in scene at 30 modes: |e − e_ref| (e_ref: DOP853 at rtol 1e-12) and CPU time of
   the default (modal-collocation, interpreted and compiled) against DOP853 at rtol 1e-9,
   as ratios measured in the same run; for axial-free also against `axial_by_hand.py`;
2. the fastest kernel setting with |e − e_ref| ≤ 1e-6 (the issue's accuracy target);
3. time against mode count (axial-free 30…1000, transverse-free 30…200), fitted exponent;
4. the kernel's compile time (cold, in a fresh cache) and its load time (warm);
5. accuracy against cost: |e − e_ref| and CPU time over a range of tolerances for both
   methods and two mode counts (the points of the report's Pareto figure).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from axial_by_hand import axial_impact  # noqa: E402

from fem_impact.compare.convergence import cost  # noqa: E402
from fem_impact.kernel import jit  # noqa: E402

SCENES = ("axial-free", "axial-rigid", "transverse-free", "transverse-rigid", "free-beam")


def hand_time(repeats, modes=30, rtol=1e-10):
    best = float("inf")
    for _ in range(repeats):
        c = time.process_time()
        e, _ = axial_impact(modes, rtol)
        best = min(best, time.process_time() - c)
    return e, best


def scene_rows(scene, repeats, compiled):
    ref = cost.run_once(scene, cost.method_settings("DOP853", 1e-12))[0].e
    dop = cost.timed(scene, cost.method_settings("DOP853", 1e-9), repeats)
    rows = [("DOP853 rtol 1e-9", dop)]
    for rtol in (1e-6, 1e-4):
        rows.append((f"modal rtol {rtol:g} interpreted",
                     cost.timed(scene, cost.method_settings(cost.MODAL, rtol, jit=False), repeats)))
        if compiled:
            rows.append((f"modal rtol {rtol:g} compiled",
                         cost.timed(scene, cost.method_settings(cost.MODAL, rtol, jit=True), repeats)))
    print(f"\n{scene}, 30 modes: e_ref = {ref:.10f} (DOP853 rtol 1e-12)")
    print(f"{'setting':<34} {'|e - e_ref|':>11} {'steps':>6} {'CPU ms':>9} {'DOP853/this':>11}")
    out = []
    for label, t in rows:
        ratio = dop.cpu / t.cpu
        print(f"{label:<34} {abs(t.result.e - ref):>11.2e} {t.result.solver['steps']:>6d} "
              f"{t.cpu * 1e3:>9.3f} {ratio:>11.1f}")
        out.append({"setting": label, "error": abs(t.result.e - ref), "cpu_s": t.cpu, "speedup": ratio})
    if scene == "axial-free":
        e_hand, t_hand = hand_time(repeats)
        print(f"{'hand-written solve_ivp, rtol 1e-10':<34} {abs(e_hand - ref):>11.2e} {'':>6} "
              f"{t_hand * 1e3:>9.3f} {dop.cpu / t_hand:>11.1f}")
        best = min((r for r in out if r["error"] <= 1e-6), key=lambda r: r["cpu_s"])
        print(f"fastest kernel within 1e-6: {best['setting']}: {t_hand / best['cpu_s']:.1f}x the "
              f"hand-written model, {best['speedup']:.0f}x DOP853 rtol 1e-9")
        out.append({"setting": "hand", "error": abs(e_hand - ref), "cpu_s": t_hand})
    return out


def build_time(scene, modes, repeats):
    """CPU s of building the scene's system and its modal form (part of the run's time)."""
    import fem_impact
    from fem_impact.kernel.form import build_form
    from fem_impact.simulation import time_scales
    from fem_impact.system import build_system
    loaded = fem_impact.load_scene(scene, [f"bodies.{cost.FLEXIBLE[scene]}.modes.count={modes}"])
    best = float("inf")
    for _ in range(repeats):
        c = time.process_time()
        system = build_system(loaded)
        build_form(system, *time_scales(system))
        best = min(best, time.process_time() - c)
    return best


def scaling(scene, counts, repeats, compiled):
    print(f"\n{scene}: CPU time against modes (modal rtol 1e-6, {'compiled' if compiled else 'interpreted'})")
    print(f"{'modes':>6} {'e':>14} {'steps':>6} {'CPU ms':>9} {'build ms':>9}")
    times = []
    for n in counts:
        t = cost.timed(scene, cost.method_settings(cost.MODAL, 1e-6, n, scene, compiled), repeats)
        times.append(t.cpu)
        print(f"{n:>6d} {t.result.e:>14.10f} {t.result.solver['steps']:>6d} {t.cpu * 1e3:>9.2f} "
              f"{build_time(scene, n, repeats) * 1e3:>9.2f}")
    slope = cost.fitted_exponent(counts, times)
    print(f"fitted exponent {slope:.2f}; time({counts[-1]}) / time({counts[0]}) = {times[-1] / times[0]:.1f}")
    return {"counts": list(counts), "cpu_s": times, "exponent": slope}


def pareto_table(scene, counts, repeats, compiled):
    rtols = (1e-3, 1e-4, 1e-5, 1e-6, 1e-8)
    data = cost.pareto(scene, counts, rtols, (cost.MODAL, "DOP853"), repeats=repeats,
                       jit=compiled)
    print(f"\n{scene}: accuracy against cost (e_ref: DOP853 rtol 1e-12, same mode count)")
    print(f"{'method':<18} {'modes':>5} {'rtol':>7} {'|e - e_ref|':>11} {'CPU ms':>9}")
    for (method, n), rows in data.items():
        for rtol, cpu, err, _ in rows:
            print(f"{method:<18} {n:>5d} {rtol:>7.0e} {err:>11.2e} {cpu * 1e3:>9.2f}")
    return {f"{m}/{n}": rows for (m, n), rows in data.items()}


def compile_times():
    """(cold s, warm s) CPU of compiling the kernel into an empty cache and loading it."""
    code = ("import time; c = time.process_time(); import fem_impact; from fem_impact.kernel import jit;"
            "jit.enable(); fem_impact.simulate(fem_impact.load_scene('axial-free', ['solver.jit=true']));"
            "print(time.process_time() - c)")
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, XDG_CACHE_HOME=cache)
        cold = float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                                    text=True, check=True).stdout)
        warm = float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                                    text=True, check=True).stdout)
    return cold, warm


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", nargs="*", default=list(SCENES))
    parser.add_argument("--quick", action="store_true", help="fewer settings (a smoke run)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", help="also write the figures as JSON")
    args = parser.parse_args(argv)
    compiled = jit.numba_available() and not args.quick
    if compiled:
        cold, warm = compile_times()
        print(f"kernel compile (cold, fresh cache): {cold:.1f} s CPU; load (warm, cached): {warm:.2f} s "
              "CPU for the whole process (imports included)")
        jit.enable()
    data = {"compiled": compiled}
    with cost.pinned_blas():
        data["scenes"] = {s: scene_rows(s, args.repeats, compiled) for s in args.scenes}
        axial = (30, 100) if args.quick else (30, 100, 300, 1000)
        pendulum = (30, 60) if args.quick else (30, 60, 100, 200)
        data["scaling"] = {"axial-free": scaling("axial-free", axial, args.repeats, compiled),
                           "transverse-free": scaling("transverse-free", pendulum, args.repeats, compiled)}
        counts = (30,) if args.quick else (30, 100)
        data["pareto"] = {s: pareto_table(s, counts, 1 if args.quick else args.repeats, compiled)
                          for s in ("axial-free", "transverse-free")}
    if args.json:
        Path(args.json).write_text(json.dumps(data, indent=1))


if __name__ == "__main__":
    main()
