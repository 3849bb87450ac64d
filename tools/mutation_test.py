"""Mutation testing of the physics: does the test suite catch each slip in tools/mutations.py?

    python tools/mutation_test.py                      # all mutations, unit + validation tiers
    python tools/mutation_test.py --only "m_Rf sign" --jobs 1 --timeout 600
    python tools/mutation_test.py --list               # the mutations and whether they apply
    python tools/mutation_test.py --json mutants.json  # also write the table as JSON
    python tools/mutation_test.py --no-hints --every-failure --tests tests/unit/test_bodies.py
                                                       # which mutants these tests alone catch

Each mutant is a copy of the repository (without .git, .venv and caches) with one text
replaced, tested by `python -m pytest -x` run in the copy with PYTHONPATH pointing at it
(a preflight checks that fem_impact and its rooms import from the copy, not from the
installed checkout). The mutation's hint files run first (a pytest run of their own), so
a caught mutant stops early.
At most two mutants run at once (each with one BLAS thread), each within `--timeout`
seconds.

Statuses: caught (a test failed on an assertion or an error: the first one is named; all
of them with --every-failure, which runs without -x), missed (all tests passed),
timed out (a test ran past its pytest-timeout limit, or the mutant past --timeout, and no
test failed otherwise: not a catch, since a slow machine times out an unmodified test
alike; rerun quieter or with a larger limit), stale (the old text is no longer in the
file: update the mutation), ambiguous (it occurs more than once), error (the copy could
not be tested). An unmodified copy runs first (--no-baseline skips it): if it fails, no
mutant's result means anything. Exit code 0 when every mutation applies and is caught,
1 otherwise.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from mutations import MUTATIONS  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
IGNORED = shutil.ignore_patterns(".git", ".venv", "venv", "__pycache__", "*.egg-info",
                                 ".pytest_cache", "build", "dist", "fem-impact-report*")
TESTS = ("tests/unit", "tests/validation")
PREFLIGHT = ("import fem_impact, fem_impact.modal, fem_impact.compare, fem_impact.meshes; "
             "print('\\n'.join(m.__file__ for m in (fem_impact, fem_impact.modal, "
             "fem_impact.compare, fem_impact.meshes)))")


def applied(mutation, root: Path):
    """'ok', 'stale' or 'ambiguous': how often the old text occurs in the file."""
    path = root / mutation.file
    count = path.read_text(encoding="utf-8").count(mutation.old) if path.is_file() else 0
    return "ok" if count == 1 else ("stale" if count == 0 else "ambiguous")


def _environment(copy: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(copy), MPLBACKEND="Agg", PYTHONDONTWRITEBYTECODE="1")
    env.update({k: "1" for k in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")})
    return env


def _preflight(copy: Path, env: dict):
    """Raise unless the copy's packages are the ones imported there."""
    out = subprocess.run([sys.executable, "-c", PREFLIGHT], cwd=copy, env=env,
                         capture_output=True, text=True, timeout=120)
    files = out.stdout.split()
    if out.returncode != 0 or len(files) != 4 or not all(
            Path(f).resolve().is_relative_to(copy.resolve()) for f in files):
        raise RuntimeError(f"the copy does not import its own packages: {out.stdout} {out.stderr}")


TIMEOUT_REASON = re.compile(r"Timeout \(>[\d.]+s\) from pytest-timeout")
THREAD_TIMEOUT = re.compile(r"^\+{5,} Timeout \+{5,}$", re.M)   # pytest-timeout's thread method


def _failures(output: str):
    """(failed tests, timed-out tests) of a pytest summary, each comma-separated; the
    summary's last line stands for the failures when no test is named."""
    failed, timed_out = [], []
    for name, reason in re.findall(r"^(?:FAILED|ERROR) (\S+)(?: - (.*))?$", output, re.M):
        (timed_out if TIMEOUT_REASON.search(reason) else failed).append(name)
    if not failed and not timed_out:
        if THREAD_TIMEOUT.search(output):
            return "", "a test (pytest-timeout killed the run)"
        match = re.search(r"^(ERROR collecting.*)$", output, re.M)
        lines = output.strip().splitlines()
        failed = [match.group(1).strip() if match else (lines[-1][:200] if lines else "")]
    return ", ".join(dict.fromkeys(failed)), ", ".join(dict.fromkeys(timed_out))


def run_mutant(mutation, tests, timeout: float, use_hints: bool = True,
               every_failure: bool = False) -> dict:
    """Copy, mutate, test; returns {name, status, test, seconds}."""
    start = time.perf_counter()
    record = {"name": mutation.name if mutation else "(baseline)",
              "file": mutation.file if mutation else "", "status": "error", "test": "",
              "seconds": 0.0}
    status = applied(mutation, ROOT) if mutation else "ok"
    if status != "ok":
        record["status"] = status
        return record
    with tempfile.TemporaryDirectory(prefix="mutant-") as tmp:
        copy = Path(tmp) / "repo"
        shutil.copytree(ROOT, copy, ignore=IGNORED)
        if mutation:
            path = copy / mutation.file
            path.write_text(path.read_text(encoding="utf-8").replace(mutation.old, mutation.new),
                            encoding="utf-8")
        env = _environment(copy)
        try:
            _preflight(copy, env)
        except (RuntimeError, subprocess.TimeoutExpired) as exc:
            record["test"] = str(exc)[:300]
            return record
        hints = [h for h in (mutation.hint if mutation and use_hints else ())
                 if (copy / h).exists()]
        # pytest orders the paths it is given by itself: the hint files get a run of
        # their own first, the whole selection runs only if they all pass
        for stage in ([hints] if hints else []) + [list(tests)]:
            code, output = _pytest(copy, env, stage, start + timeout - time.perf_counter(),
                                   every_failure)
            if code != 0:
                break
    record["seconds"] = time.perf_counter() - start
    record["status"], record["test"] = outcome(code, output, mutation is not None, timeout)
    return record


def outcome(code, output: str, mutant: bool, timeout: float):
    """(status, test) of a pytest run's exit code (None: killed after `timeout` s) and output."""
    if code is None:
        return "timed out", f"> {timeout:.0f} s (--timeout)"
    if code == 0:
        return ("missed" if mutant else "passed"), ""
    failed, timed_out = _failures(output)
    if code not in (1, 2):                           # pytest's internal or usage errors
        return "error", ", ".join(x for x in (failed, timed_out) if x)
    if failed:                                       # failed, or stopped by a collection error
        return ("caught" if mutant else "FAILED"), failed
    return "timed out", timed_out                    # only pytest-timeout's limit was hit


def _pytest(copy: Path, env: dict, paths, timeout: float, every_failure=False):
    """(exit code, output) of `pytest -x paths` in the copy (without -x if every_failure);
    code None after `timeout` s."""
    argv = [sys.executable, "-m", "pytest", *([] if every_failure else ["-x"]), "-q", "-rfE",
            "-p", "no:cacheprovider", "--no-header", *paths]
    process = subprocess.Popen(argv, cwd=copy, env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        output, _ = process.communicate(timeout=max(timeout, 1.0))
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)          # pytest and anything it started
        process.communicate()
        return None, ""
    return process.returncode, output


def _table(records) -> str:
    rows = [(r["name"], r["status"], f"{r['seconds']:.0f}", r["test"]) for r in records]
    widths = [max(len(row[i]) for row in rows + [("mutation", "status", "s", "")])
              for i in range(3)]
    head = f"{'mutation':<{widths[0]}}  {'status':<{widths[1]}}  {'s':>{widths[2]}}  failing test(s)"
    return "\n".join([head] + [f"{a:<{widths[0]}}  {b:<{widths[1]}}  {c:>{widths[2]}}  {d}"
                               for a, b, c, d in rows])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", action="append", default=[], metavar="NAME",
                        help="run only this mutation (repeatable)")
    parser.add_argument("--jobs", type=int, default=2, help="mutants at once (1 or 2)")
    parser.add_argument("--timeout", type=float, default=1800.0, help="seconds per mutant")
    parser.add_argument("--tests", nargs="+", default=list(TESTS), help="test paths")
    parser.add_argument("--no-baseline", action="store_true", help="skip the unmodified run")
    parser.add_argument("--no-hints", action="store_true",
                        help="run only --tests, not the mutations' hint files first")
    parser.add_argument("--every-failure", action="store_true",
                        help="run without -x and list every failing test (slower)")
    parser.add_argument("--list", action="store_true", help="list the mutations and exit")
    parser.add_argument("--json", metavar="FILE", help="also write the results as JSON")
    args = parser.parse_args(argv)
    chosen = [m for m in MUTATIONS if not args.only or m.name in args.only]
    unknown = set(args.only) - {m.name for m in MUTATIONS}
    if unknown:
        parser.error(f"unknown mutation(s): {', '.join(sorted(unknown))}")
    if args.list:
        for m in chosen:
            print(f"{applied(m, ROOT):<9}  {m.name:<40} {m.file}: {m.description}")
        return 0
    records = []
    if not args.no_baseline:
        base = run_mutant(None, args.tests, args.timeout)
        print(_table([base]), flush=True)
        if base["status"] != "passed":
            print("the unmodified suite does not pass: mutants would mean nothing", file=sys.stderr)
            return 1
    with ThreadPoolExecutor(max(1, min(args.jobs, 2))) as pool:
        run = lambda m: run_mutant(m, args.tests, args.timeout, not args.no_hints,  # noqa: E731
                                   args.every_failure)
        for record in pool.map(run, chosen):
            records.append(record)
            print(f"{record['name']}: {record['status']} {record['test']} "
                  f"({record['seconds']:.0f} s)", flush=True)
    print("\n" + _table(records))
    if args.json:
        Path(args.json).write_text(json.dumps(records, indent=1), encoding="utf-8")
    return 0 if all(r["status"] == "caught" for r in records) else 1


if __name__ == "__main__":
    sys.exit(main())
