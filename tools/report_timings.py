"""Measure how long `fem-impact report` takes, fresh and re-run from its cache.

    python tools/report_timings.py            # --quick: fresh, then cached
    python tools/report_timings.py --full     # also the full report (minutes)
    python tools/report_timings.py --full --keep DIR   # and keep the full report in DIR

Each report is written to a temporary directory; the fresh run uses `--fresh` (nothing
reused), the second run the first one's cache. Prints, per run, the wall time, the CPU
time of the process and its workers, and what was computed (from report.json), plus the
machine's core count and load, since wall times on a shared machine vary with its load.
The README quotes this output (tools/readme_outputs.py refreshes it): re-run it after
any change of the integrator or the report.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def measure(args, out: Path) -> dict:
    """Run `fem-impact report ARGS --out OUT -q`; wall and CPU seconds, computed items."""
    cpu, start = _cpu(), time.perf_counter()
    subprocess.run([sys.executable, "-m", "fem_impact.cli", "report", *args, "--out", str(out),
                    "-q"], check=True)
    wall, cpu = time.perf_counter() - start, _cpu() - cpu
    cache = json.loads((out / "report.json").read_text())["cache"]
    return {"wall": wall, "cpu": cpu, "simulated": cache["simulations"]["computed"],
            "runs": sum(cache["simulations"].values()),
            "computed": sum(v["computed"] for k, v in cache.items() if k != "simulations")}


def _kernel_condition() -> str:
    """Whether the runs can use the compiled kernel: the timings depend on it."""
    from fem_impact.solvers.kernel import jit
    if not jit.numba_available():
        return "numba not installed: every run interpreted"
    states = [f"{kind} {'warm (loaded, not compiled)' if jit.cache_is_warm(kind) else 'cold (compiled by the first run that needs it)'}"
              for kind in ("linear", "nonlinear")]
    return f"numba installed; compiled-kernel cache at the start: {', '.join(states)}"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--full", action="store_true", help="also time the full report")
    parser.add_argument("--jobs", type=int, default=2, help="--jobs of the reports (default 2)")
    parser.add_argument("--keep", help="copy the last report (its folder) to this directory")
    args = parser.parse_args(argv)
    variants = [("--quick", ["--quick"])] + ([("", [])] if args.full else [])
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    print(f"{os.cpu_count()} cores, load average {load} (1, 5, 15 min) at the start")
    print(_kernel_condition())
    print(f"{'fem-impact report':<34} {'wall (s)':>9} {'CPU (s)':>8}  simulated / runs, "
          "other items computed")
    with tempfile.TemporaryDirectory(prefix="report-timings-") as tmp:
        for name, extra in variants:
            out = Path(tmp) / (name.strip("-") or "full")
            for flags in (["--fresh"], []):               # fresh, then from its cache
                r = measure([*extra, "--jobs", str(args.jobs), *flags], out)
                command = " ".join(filter(None, [name, f"--jobs {args.jobs}", *flags]))
                print(f"{command:<34} {r['wall']:>9.1f} {r['cpu']:>8.1f}  "
                      f"{r['simulated']} / {r['runs']}, {r['computed']}")
        if args.keep:
            shutil.rmtree(args.keep, ignore_errors=True)
            shutil.copytree(out, args.keep)
    return 0


if __name__ == "__main__":
    sys.exit(main())
