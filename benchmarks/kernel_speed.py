"""fem-impact beside its peers, in one run: the targets of issue 16, measured.

    python benchmarks/kernel_speed.py [--quick] [--interpreted] [--repeats 3]
                                      [--scenes ...] [--json FILE]

Prints (docs/benchmarks.md): a header (time, load average, numba, BLAS pinned to one thread
with threadpoolctl, Exudyn's version); the process costs (cold compile in an empty cache: the
linear core by `simulate('axial-free')`, the nonlinear loop alone by
`simulate('transverse-free')` with solver.jit=true; warm load, `fem-impact run axial-free` as a whole process against `python -c "import
numpy"`); per call, warm, the default `simulate(scene)` against the interpreted path, DOP853
rtol 1e-9, the hand-written `solve_ivp` model (axial_by_hand.py) and Exudyn
(axial_exudyn.py) at their best settings within 1e-6 of e_ref; time against mode count;
error and steps for each rtol of each scene (e_ref: DOP853 rtol 1e-12); last, every target
as a ratio with PASS or MISS. CPU time (time.process_time) and wall time, best of
alternating repeats (cost.alternating), ratios only between figures of this run.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

import axial_exudyn  # noqa: E402
from axial_by_hand import axial_impact  # noqa: E402
from result_path import stages  # noqa: E402

import fem_impact  # noqa: E402
from fem_impact.outputs.atomic import atomic_path, check_output_file  # noqa: E402
from fem_impact.compare.convergence import cost  # noqa: E402
from fem_impact.solvers.kernel import jit  # noqa: E402

KERNEL_ALONE = "the kernel alone (inputs prepared)"
EVERY_FIGURE = "default, every figure read (to_dict())"
SCENES = ("axial-free", "axial-rigid", "transverse-free", "transverse-rigid", "free-beam")
TOLERANCE = 1e-6                        # |e − e_ref| the peers' best settings must meet
RTOLS = (1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3)
HAND_RTOLS = (1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
# (scene, modes of the target, modes under --quick, target ratio time(n)/time(30))
SCALING = (("axial-free", 1000, 100, 40), ("transverse-free", 200, 60, 20),
           ("transverse-rigid", 300, 60, 10))


def header(args) -> dict:
    from threadpoolctl import threadpool_info
    blas = ", ".join(f"{i['internal_api']} {i.get('version')}" for i in threadpool_info()
                     if i["user_api"] == "blas") or "none found"
    exudyn = "not installed: skipped (pip install fem-impact[bench])"
    if axial_exudyn.available():
        import exudyn
        exudyn = exudyn.__version__
    out = {"date_utc": time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime()), "host": platform.node(),
           "cpus": os.cpu_count(), "load_average": list(os.getloadavg()),
           "python": platform.python_version(), "numba": jit.numba_available(),
           "default_call": "interpreted (--interpreted)" if args.interpreted else
           ("solver.jit=\"auto\" (compiled linear core; nonlinear loop "
            + ("cached: compiled too)" if jit.cache_is_warm("nonlinear") else "not cached: interpreted)"))
           if jit.numba_available() else
           "interpreted (numba not installed)",
           "blas": f"{blas}, pinned to 1 thread with threadpoolctl while timing", "exudyn": exudyn,
           "repeats": args.repeats, "quick": args.quick}
    print(f"fem-impact benchmark {out['date_utc']} UTC on {out['host']} ({out['cpus']} CPUs), "
          f"load average {' '.join(f'{x:.2f}' for x in out['load_average'])}")
    print(f"python {out['python']}; default call: {out['default_call']}; BLAS: {out['blas']}; "
          f"Exudyn: {exudyn}; CPU times best of {args.repeats} alternating repeats")
    return out


def default_overrides(args):
    return ["solver.jit=false"] if args.interpreted else []


def fem_call(scene, overrides, every_figure=False):
    """A zero-argument call of load + simulate, returning (e, steps); `every_figure`: the
    result's figures that read the whole run (energy balance, conservation, ledger, warnings,
    bodies), evaluated at their first reading, read too (`to_dict()`, all of `run --json`)."""
    def call():
        result = fem_impact.simulate(fem_impact.load_scene(scene, list(overrides)))
        if every_figure:
            result.to_dict()
        return result.e, result.solver["steps"]
    return call


def reference(scene, modes=None):
    return cost.run_once(scene, cost.method_settings("DOP853", 1e-12, modes, scene if modes else None))[0].e


# --- process costs -------------------------------------------------------------------------

def process_costs(args, repeats) -> dict:
    """Cold compile, warm load and whole process, each the CPU of a fresh child process."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    # the processes as an installed package runs them, its modules byte-compiled (pip compiles
    # them at install; a checkout's are written at their first import): where
    # PYTHONDONTWRITEBYTECODE forbids that (this machine sets it), every child compiled each
    # module changed since its .pyc from source (five such modules: about 2 ms of a 0.38 s
    # `run axial-free`, best of 6; the first child writes them)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    run = [sys.executable, "-c", "import fem_impact; fem_impact.simulate('axial-free')"]
    # solver.jit=true: "auto" runs a nonlinear scene interpreted while its loop is not cached
    run_nonlinear = [sys.executable, "-c", "import fem_impact; fem_impact.simulate("
                     "fem_impact.load_scene('transverse-free', ['solver.jit=true']))"]
    # the load alone, measured inside the child after an interpreted run has imported the
    # rest: the compiled core's load (the module built ahead, or numba and its cache where
    # that build failed: then numba's import is timed first) and a 2-mode compiled run
    load = [sys.executable, "-c", "import time, fem_impact; from fem_impact.simulation import warm_up; "
            "from fem_impact.solvers.kernel import jit; "
            "fem_impact.simulate(fem_impact.load_scene('axial-free', ['bodies.rod.modes.count=2', "
            "'solver.jit=false'])); c = time.process_time(); aot = jit.ahead_of_time(); "
            "__import__('numba') if not aot else None; i = time.process_time() - c; "
            "warm_up(); import sys; print(time.process_time() - c, i, float('numba' in sys.modules))"]
    whole = [sys.executable, "-m", "fem_impact", "run", "axial-free"] + (
        ["--set", "solver.jit=false"] if args.interpreted else [])
    numpy = [sys.executable, "-c", "import numpy"]
    imports = [sys.executable, "-c", "import fem_impact.simulation"]
    out = {}
    with tempfile.TemporaryDirectory() as cache:
        if not args.quick and not args.interpreted and jit.numba_available():
            env["XDG_CACHE_HOME"] = cache          # empty: the compile, then warm for the rest
            out["cold_compile_cpu_s"], out["cold_compile_wall_s"] = cost.child_cost(run, env)
            print(f"cold compile (empty cache, {' '.join(run[1:])!r}): "
                  f"{out['cold_compile_cpu_s']:.1f} s CPU, {out['cold_compile_wall_s']:.1f} s wall")
            with tempfile.TemporaryDirectory() as alone:     # the nonlinear loop alone, cold
                nonlinear = dict(env, XDG_CACHE_HOME=alone)
                out["cold_compile_nonlinear_cpu_s"], out["cold_compile_nonlinear_wall_s"] = \
                    cost.child_cost(run_nonlinear, nonlinear)
            print(f"cold compile of the nonlinear loop alone (empty cache, "
                  f"{' '.join(run_nonlinear[1:])!r}): {out['cold_compile_nonlinear_cpu_s']:.1f} s CPU, "
                  f"{out['cold_compile_nonlinear_wall_s']:.1f} s wall")
        else:                                      # the user's own cache: warm, or compiled once
            print("cold compile: not measured (--quick or --interpreted, or numba missing)")
        if jit.numba_available() and not args.interpreted:
            cost.child_cost(run, env)                       # warm the cache if it is not
            rows = [(cost.child_cost(run, env), _child_seconds(load, env)) for _ in range(repeats)]
            out["warm_process_cpu_s"] = min(r[0][0] for r in rows)
            out["warm_load_cpu_s"] = min(r[1][0] for r in rows)
            out["numba_import_cpu_s"] = min(r[1][1] for r in rows)
            out["numba_imported"] = bool(rows[0][1][2])
            core = ("the extension module built ahead of time, numba not imported" if not out["numba_imported"]
                    else f"numba's cached dispatcher, numba's import {out['numba_import_cpu_s']:.3f} s of it")
            print(f"warm load (the compiled core's load + a 2-mode run, inside a fresh process): "
                  f"{out['warm_load_cpu_s']:.3f} s CPU ({core}); the whole warm process "
                  f"{out['warm_process_cpu_s']:.2f} s CPU")
        rounds = [[cost.child_cost(argv, env) for argv in (numpy, imports, whole)] for _ in range(repeats)]
    out["numpy_import_cpu_s"], out["fem_impact_import_cpu_s"], out["whole_process_cpu_s"] = (
        min(r[i][0] for r in rounds) for i in range(3))
    out["whole_process_wall_s"] = min(r[2][1] for r in rounds)
    print(f"whole process `{' '.join(whole[1:])}`: {out['whole_process_cpu_s']:.2f} s CPU "
          f"({out['whole_process_wall_s']:.2f} s wall); `python -c \"import numpy\"`: "
          f"{out['numpy_import_cpu_s']:.3f} s CPU; `python -c \"import fem_impact.simulation\"`: "
          f"{out['fem_impact_import_cpu_s']:.3f} s CPU")
    return out


def _child_seconds(argv, env) -> list:
    """The numbers a child process prints (its own CPU measurements)."""
    import subprocess
    out = subprocess.run(argv, env=env, capture_output=True, text=True, check=True).stdout
    return [float(x) for x in out.split()]


# --- per call -----------------------------------------------------------------------------

def hand_best(e_ref, attachment):
    """The hand model's loosest rtol within TOLERANCE (and every tighter one too)."""
    rows = [(r, *axial_impact(30, r, attachment=attachment)) for r in HAND_RTOLS]
    trusted = [r for i, (r, e, _) in enumerate(rows) if all(abs(q[1] - e_ref) <= TOLERANCE for q in rows[i:])]
    return (trusted[0] if trusted else HAND_RTOLS[-1]), rows


def exudyn_candidates(e_ref, data, scene, attachment):
    """Calls of Exudyn's best setting (build + solve, and solve only), or {} if missing."""
    out = data.setdefault("exudyn", {})
    if not axial_exudyn.available():
        out[scene] = {"available": False, "why": "exudyn is not installed"}
        print("Exudyn: not installed, skipped (pip install fem-impact[bench])")
        return {}
    rows, best = axial_exudyn.best_setting(e_ref, 30, TOLERANCE, attachment)
    out[scene] = {"available": True, "settings": rows, "best": best}
    print(f"Exudyn settings tried (build + solve, e_ref {e_ref:.10f}):")
    for r in rows:
        control = f"rtol {r['rtol']:.0e}" if r["rtol"] else "fixed step"
        print(f"  {r['solver']:<7} step {r['step_s']:.0e} {control:<10} "
              f"|e - e_ref| {r['error']:.2e} {r['steps']:>5d} steps {r['cpu_s'] * 1e3:8.3f} ms")
    if best is None:
        print("Exudyn: no setting tried is within the tolerance")
        return {}
    label = f"Exudyn {best['solver']} step {best['step_s']:.0e}" + (
        f" rtol {best['rtol']:.0e}" if best["rtol"] else "")
    setting = (best["solver"], best["step_s"], best["rtol"])
    _, mbs, b = model = axial_exudyn.build(30, **axial_exudyn.SCENE, attachment=attachment)
    return {f"{label}, build + solve": lambda: axial_exudyn.coefficient(30, *setting, attachment),
            # `model` keeps the system container alive for the solve-only calls
            f"{label}, solve only": lambda m=model: axial_exudyn.solve(m[1], m[2], *setting)}


def per_call(scene, args, data) -> dict:
    e_ref = reference(scene)
    calls = {"default simulate(scene)": fem_call(scene, default_overrides(args))}
    calls[KERNEL_ALONE] = kernel_alone(scene, args, calls["default simulate(scene)"]()[0])
    calls[EVERY_FIGURE] = fem_call(scene, default_overrides(args), every_figure=True)
    calls["interpreted (solver.jit=false)"] = fem_call(scene, ["solver.jit=false"])
    if not scene.startswith("axial") and jit.numba_available() and not args.interpreted:
        # the nonlinear loop compiled (what "auto" runs after jit.enable() or once it is cached)
        calls["compiled (solver.jit=true)"] = fem_call(scene, ["solver.jit=true"])
    calls["DOP853 rtol 1e-9"] = fem_call(scene, cost.method_settings("DOP853", 1e-9))
    if scene.startswith("axial"):
        attachment = "free" if scene == "axial-free" else "rigid"
        rtol, rows = hand_best(e_ref, attachment)
        data.setdefault("hand", {})[scene] = {
            "rtols": [{"rtol": r, "e": e, "error": abs(e - e_ref), "evaluations": n}
                      for r, e, n in rows], "best_rtol": rtol}
        calls[f"hand-written solve_ivp, rtol {rtol:.0e}"] = lambda: axial_impact(30, rtol, attachment=attachment)
        calls.update(exudyn_candidates(e_ref, data, scene, attachment))
    for call in calls.values():                 # warm: imports, caches, the compiled core loaded
        call()
    timings = cost.alternating(calls, args.repeats)
    base = timings["default simulate(scene)"].cpu
    print(f"\n{scene}, 30 modes, warm: e_ref = {e_ref:.10f} (DOP853 rtol 1e-12)")
    print(f"{'candidate':<44} {'|e - e_ref|':>11} {'steps':>6} {'CPU ms':>9} {'wall ms':>9} {'CPU/default':>12}")
    rows = []
    for name, t in timings.items():
        e, steps = t.result
        rows.append({"name": name, "e": float(e), "error": float(abs(e - e_ref)), "steps": int(steps),
                     "cpu_s": t.cpu, "wall_s": t.wall, "ratio_to_default": t.cpu / base})
        print(f"{name:<44} {rows[-1]['error']:>11.2e} {steps:>6d} {t.cpu * 1e3:>9.3f} "
              f"{t.wall * 1e3:>9.3f} {t.cpu / base:>12.1f}")
    if scene.startswith("axial"):
        print("(hand model: steps column is its right-hand-side evaluations)")
    return {"e_ref": e_ref, "candidates": rows}


def kernel_alone(scene, args, e):
    """The default call's kernel (`kernel.run`) alone, on inputs prepared once (the stage of
    benchmarks/result_path.py): what the default call would cost with nothing around the
    kernel, the floor of its per-call targets; (e, steps), e being the whole call's."""
    kernel = stages(fem_impact.load_scene(scene, default_overrides(args)))[0]["kernel"]
    return lambda: (e, kernel().steps)


# --- scaling and accuracy ------------------------------------------------------------------

def scaling(args) -> dict:
    out = {}
    print("\ntime against mode count (default call, warm, alternating with 30 modes)")
    for scene, target_modes, quick_modes, limit in SCALING:
        if scene not in args.scenes:
            continue
        n = quick_modes if args.quick else target_modes
        key = f"bodies.{cost.FLEXIBLE[scene]}.modes.count"
        calls = {m: fem_call(scene, default_overrides(args) + [f"{key}={m}"]) for m in (30, n)}
        calls[30]()                                   # warm: the compiled pieces a size
        calls[n]()                                    # needs are loaded (or compiled) first
        t = cost.alternating(calls, args.repeats)
        ratio = t[n].cpu / t[30].cpu
        out[scene] = {"modes": [30, n], "cpu_s": [t[30].cpu, t[n].cpu], "steps": [t[30].result[1], t[n].result[1]],
                      "ratio": ratio, "target_modes": target_modes, "limit": limit}
        print(f"{scene:<17} time({n})/time(30) = {t[n].cpu:.3f} s / {t[30].cpu:.4f} s = {ratio:.1f} "
              f"(steps {t[30].result[1]} -> {t[n].result[1]})")
    return out


def accuracy(scene, args) -> dict:
    """Error and steps for each rtol, kernel and DOP853, against DOP853 rtol 1e-12."""
    e_ref = reference(scene)
    rtols = (1e-8, 1e-6, 1e-4) if args.quick else RTOLS
    rows = []
    for method in (cost.MODAL, "DOP853"):
        for rtol in rtols:
            overrides = cost.method_settings(method, rtol) + (default_overrides(args) if method == cost.MODAL else [])
            t = cost.timed(scene, overrides, 1 if args.quick else args.repeats)
            rows.append({"method": method, "rtol": rtol, "e": t.result.e, "error": abs(t.result.e - e_ref),
                         "steps": t.result.solver["steps"], "cpu_s": t.cpu, "wall_s": t.wall})
    print(f"\n{scene}: error and steps per rtol (e_ref {e_ref:.10f}, DOP853 rtol 1e-12)")
    print(f"{'method':<18} {'rtol':>6} {'|e - e_ref|':>11} {'error/rtol':>10} {'steps':>6} {'CPU ms':>9}")
    for r in rows:
        print(f"{r['method']:<18} {r['rtol']:>6.0e} {r['error']:>11.2e} {r['error'] / r['rtol']:>10.1e} "
              f"{r['steps']:>6d} {r['cpu_s'] * 1e3:>9.2f}")
    return {"e_ref": e_ref, "rows": rows}


# --- targets ------------------------------------------------------------------------------

def targets(data) -> list:
    """Every target of issue 16 that this benchmark measures: (what, measured, limit, pass)."""
    out = []

    def check(name, measured, limit, at_least, beside=None):
        ok = None if measured is None else (measured >= limit if at_least else measured <= limit)
        out.append({"target": name, "measured": measured, "limit": limit,
                    "at_least": at_least, "pass": ok})
        out[-1].update({k: v for k, v in (beside or {}).items() if v is not None})

    def speedups(scene, prefix):
        """(peer / default, {"kernel_alone": peer / the kernel alone, "every_figure": peer /
        the default call with every figure read}), CPU."""
        rows = {r["name"]: r for r in data["per_call"].get(scene, {}).get("candidates", [])}
        row = next((r for name, r in rows.items() if name.startswith(prefix)), None)
        if row is None:
            return None, None
        return row["ratio_to_default"], {key: row["cpu_s"] / rows[name]["cpu_s"] if name in rows else None
                                         for key, name in (("kernel_alone", KERNEL_ALONE),
                                                           ("every_figure", EVERY_FIGURE))}

    peers = [("Exudyn", "Exudyn best (build + solve)", 3), ("DOP853", "DOP853 rtol 1e-9", 100),
             ("hand", "hand-written model", 5)]
    per_call = [(scene, peer) for scene in ("axial-free", "axial-rigid") for peer in peers]
    per_call += [(scene, ("DOP853", "DOP853 rtol 1e-9", 30)) for scene in ("transverse-free", "transverse-rigid")]
    for scene, (prefix, peer, limit) in per_call:
        ratio, beside = speedups(scene, prefix)
        check(f"{scene}: {peer} / default", ratio, limit, True, beside)
    for scene, target_modes, _, limit in SCALING:
        row = data["scaling"].get(scene)
        measured = row["ratio"] if row and row["modes"][1] == target_modes else None
        check(f"{scene}: time({target_modes})/time(30)", measured, limit, False)
    proc = data["process"]
    check("cold compile, s CPU", proc.get("cold_compile_cpu_s"), 30, False)
    check("cold compile of the nonlinear loop, s CPU", proc.get("cold_compile_nonlinear_cpu_s"), 30, False)
    check("warm load, s CPU", proc.get("warm_load_cpu_s"), 0.3, False)
    run = next((r["cpu_s"] for r in data["per_call"].get("axial-free", {}).get("candidates", [])
                if r["name"] == "default simulate(scene)"), None)
    whole = proc.get("whole_process_cpu_s")
    check("`fem-impact run axial-free` / (import numpy + the run)", None if run is None or whole is None
          else whole / (proc["numpy_import_cpu_s"] + run), 2, False)
    return out


def print_targets(rows, header):
    print("\ntargets (issue 16; ratios of CPU times measured in this run)")
    if not header["default_call"].startswith("solver.jit"):
        print(f"  (the default call ran {header['default_call']}: the targets are for the compiled one)")
    for r in rows:
        verdict = "not measured" if r["pass"] is None else "PASS" if r["pass"] else "MISS"
        sign = ">=" if r["at_least"] else "<="
        shown = "-" if r["measured"] is None else f"{r['measured']:.3g}"
        floor = "".join(f"; {what} {r[key]:.3g}" for key, what in (
            ("every_figure", "every figure read"), ("kernel_alone", "the kernel alone")) if r.get(key))
        print(f"  {verdict:<12} {r['target']:<58} {shown:>8} (target {sign} {r['limit']:g}{floor})")
    print("  not measured here: the 10^5-point sweep and the full report "
          "(benchmarks/sweep_throughput.py, `report --jobs 2 --fresh`)")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", nargs="*", default=list(SCENES))
    parser.add_argument("--quick", action="store_true",
                        help="fewer settings and smaller mode counts, no cold compile (a smoke run)")
    parser.add_argument("--interpreted", action="store_true",
                        help="the default call with solver.jit=false (where compiling is unwanted)")
    parser.add_argument("--no-process", action="store_true", help="skip the process costs")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", help="also write every figure as JSON (docs/benchmarks.md)")
    args = parser.parse_args(argv)
    if args.json:
        check_output_file(args.json, "--json")
    start = time.perf_counter()
    data = {"header": header(args)}
    data["process"] = {} if args.no_process else process_costs(args, args.repeats)
    with cost.pinned_blas():
        data["per_call"] = {s: per_call(s, args, data) for s in args.scenes if s != "free-beam"}
        data["scaling"] = scaling(args)
        data["accuracy"] = {s: accuracy(s, args) for s in args.scenes}
    data["targets"] = targets(data)
    print_targets(data["targets"], data["header"])
    data["wall_time_s"] = time.perf_counter() - start
    print(f"\nbenchmark wall time {data['wall_time_s']:.0f} s; load average now "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    if args.json:
        with atomic_path(args.json) as tmp:
            Path(tmp).write_text(json.dumps(data, indent=1, default=float))


if __name__ == "__main__":
    main()
