"""`fem-impact sweep` and `fem-impact plot`: parameter sweeps and restitution maps.

    fem-impact sweep SCENE --vary PATH=V1,V2 [--vary PATH=linspace(a,b,n)] [--set PATH=V]
                     [--out DIR] [--jobs N | --scheduler ADDRESS|local] [--plot] [--strict] [-q]
    fem-impact sweep SCENE --sample N [--seed S] --vary PATH=a:b [--vary PATH=a:b] ...
    fem-impact plot DIR

Ctrl-C stops with exit code 130 once the finished points are stored; the same command
again computes only the missing ones. Points that fail are stored with status error and
the sweep exits 0, or 3 with --strict.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from fem_impact.errors import SceneError

INTERRUPTED = 130       # the shell's code for a run ended by SIGINT


def register(subparsers):
    """Add `sweep` and `plot` to the fem-impact CLI's subparsers."""
    sweep = subparsers.add_parser(
        "sweep", help="e over a grid or a sample of scene fields, stored point by point",
        description="Simulate a scene at every point of a grid (repeated --vary) or of a "
                    "Latin-hypercube sample (--sample), storing each point in DIR/results.csv "
                    "as it finishes; run the same command again to resume.")
    sweep.add_argument("scene", help="built-in scene name (see `fem-impact scenes`) or a .toml file")
    sweep.add_argument("--vary", action="append", default=[], metavar="PATH=VALUES",
                       help="values of a field, TOML as for --set: 0.2,0.3 or linspace(a,b,n), "
                            "logspace(a,b,n), geomspace(a,b,n); with --sample a range a:b. "
                            "Repeat for a full grid; element i of a vector is PATH.i")
    sweep.add_argument("--sample", type=int, metavar="N",
                       help="N points of a Latin-hypercube sample over the --vary ranges")
    sweep.add_argument("--seed", type=int, metavar="S", help="seed of --sample (default 0)")
    sweep.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                       help="fix a field for every point (TOML value)")
    sweep.add_argument("--out", metavar="DIR", help="folder for results.csv, results.parquet "
                       "(with pyarrow) and sweep.toml (default sweep-SCENE)")
    sweep.add_argument("--jobs", type=int, metavar="N",
                       help="local worker processes (default: the cores this process may "
                            "use, as for `fem-impact report`)")
    sweep.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on a Dask cluster (tcp://host:8786), or 'local' for a "
                            "LocalCluster of --jobs processes (pip install 'fem-impact[dask]')")
    sweep.add_argument("--plot", action="store_true",
                       help="also write DIR/map.png and DIR/map.csv (one or two varied paths)")
    sweep.add_argument("--retry-errors", action="store_true",
                       help="recompute the stored points whose status is error")
    sweep.add_argument("--fresh", action="store_true", help="discard the stored results first")
    sweep.add_argument("--strict", action="store_true", help="exit with code 3 when any point "
                       "is stored with status error (as `run --strict` for warnings)")
    # -q as on every subcommand; SUPPRESS keeps a -q given before the subcommand
    sweep.add_argument("-q", "--quiet", action="store_true", default=argparse.SUPPRESS,
                       help="no progress and no summary")
    sweep.set_defaults(handler=sweep_command)
    plot = subparsers.add_parser("plot", help="the restitution map of a sweep folder",
                                 description="Write DIR/map.png and DIR/map.csv from a sweep's "
                                             "results.csv (e against one or two varied paths).")
    plot.add_argument("folder", metavar="DIR", help="a folder written by `fem-impact sweep --out`")
    plot.set_defaults(handler=plot_command)


def sweep_command(args) -> int:
    from fem_impact.sweeps.grid import plan_from_options
    from fem_impact.outputs.history_files import require_matplotlib
    from fem_impact.sweeps.maps import check_plan
    from fem_impact.sweeps.run import SweepInterrupted, run_sweep
    if args.seed is not None and args.sample is None:
        raise SceneError("--seed", "applies to --sample N only")
    plan = plan_from_options(args.vary, args.sample, 0 if args.seed is None else args.seed)
    if not args.quiet:
        _note_repeats(plan)
    if args.plot:                         # refused before a point runs, as `run --plot` is
        check_plan(plan)
        require_matplotlib()
    out = Path(args.out or f"sweep-{Path(args.scene).stem}")
    try:
        outcome = run_sweep(args.scene, plan, overrides=args.set, out=out, jobs=args.jobs,
                            scheduler=args.scheduler, progress="quiet" if args.quiet else "auto",
                            retry_errors=args.retry_errors, fresh=args.fresh, out_option="--out")
    except SweepInterrupted as exc:
        print(f"fem-impact: {exc}", file=sys.stderr)
        return INTERRUPTED
    except KeyboardInterrupt:               # outside the batches' own handling (a pool's start or end)
        print(f"fem-impact: interrupted; the points stored in {out} so far are kept, and the "
              "same command resumes from them", file=sys.stderr)
        return INTERRUPTED
    if not args.quiet:
        stored = ", ".join(str(out / name) for name in ("results.csv", "results.parquet")
                           if (out / name).is_file())
        print(f"{outcome.total} points: {outcome.computed} computed, {outcome.reused} reused, "
              f"{outcome.errors} with status error; {stored}")
    if args.plot:
        _print_maps(out, args.quiet)
    if outcome.errors and args.strict:
        from fem_impact.outputs.exit_codes import strict_failure
        return strict_failure(outcome.errors, "point(s) with status error")
    return 0


def _note_repeats(plan):
    """A sample whose whole-number values repeat a point has fewer points than --sample N
    (each is computed and stored once): say so, before they run."""
    repeats = (plan.n or 0) - len(plan.points)
    if plan.kind == "sample" and repeats > 0:
        print(f"fem-impact sweep: --sample {plan.n} gives {len(plan.points)} distinct points: "
              f"whole-number bounds a:b give whole numbers, and {repeats} point(s) rounded "
              "onto another are computed once (write a.0:b.0 for real values)", file=sys.stderr)


def plot_command(args) -> int:
    _print_maps(Path(args.folder), False, "plot")
    return 0


def _print_maps(folder, quiet, option="--plot"):
    from fem_impact.sweeps.maps import write_maps
    files = write_maps(folder, option)
    if not quiet:
        print("map: " + ", ".join(str(f) for f in files))
