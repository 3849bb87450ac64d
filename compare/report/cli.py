"""`fem-impact report [SCENES...] [--out DIR] [--quick] [--jobs N] [--cache FILE] [--fresh] [-q]`

Writes DIR/report.html (self-contained) and DIR/report.md (figures in DIR/figures/), plus
report.json and the cache runs.json. Default scenes: the paper's four. Registered
through the entry-point group "fem_impact.commands" (`register`). Bad input (unknown
scene, unusable --out such as a folder holding files the report did not write, bad
--jobs, a --cache inside --out) or a missing optional dependency (matplotlib, jinja2:
the `report` extra): a message naming the argument or the extra, exit code 2, before
anything is simulated. Progress goes to stderr (nothing with -q/--quiet).
"""

from __future__ import annotations

import argparse
import sys

DEFAULT_OUT = "fem-impact-report"


def register(subparsers) -> argparse.ArgumentParser:
    """Add the `report` subcommand to the fem-impact CLI's subparsers."""
    parser = subparsers.add_parser(
        "report", help="write the validation report (HTML + Markdown)",
        description="Paper figures, mode comparison, convergence in n and h with "
                    "extrapolated e∞, continuum references, time histories; HTML with "
                    "embedded figures and a Markdown twin. Needs the 'report' extra "
                    "(matplotlib, jinja2); renders need the 'render' extra (pyvista). "
                    "Measured run times: docs/reports.md, section 'What it costs'.")
    parser.add_argument("scenes", nargs="*", metavar="SCENE",
                        help="built-in scene names or .toml files (default: axial-free "
                             "axial-rigid transverse-free transverse-rigid)")
    parser.add_argument("--out", default=DEFAULT_OUT, metavar="DIR",
                        help=f"output directory (default {DEFAULT_OUT}): new, empty, or a previous "
                             "report's holding nothing else; replaced atomically as a whole")
    parser.add_argument("--quick", action="store_true",
                        help="reduced sizes (fewer and smaller mode counts, coarser meshes): a "
                             "smoke test, not a validation")
    parser.add_argument("--jobs", type=int, default=None, metavar="N",
                        help="parallel simulation processes (default: the cores this "
                             "process may use, as for `fem-impact sweep`)")
    parser.add_argument("--cache", default=None, metavar="FILE",
                        help="cache of runs and report artefacts to read and extend "
                             "(default DIR/runs.json); keyed by inputs and code, so an edit "
                             "of the code recomputes what it affects")
    parser.add_argument("--fresh", action="store_true",
                        help="ignore cached runs and recompute everything")
    # SUPPRESS: a top-level -q (fem-impact -q report) is not overwritten by this default
    parser.add_argument("-q", "--quiet", action="store_true", default=argparse.SUPPRESS,
                        help="no progress output")
    parser.set_defaults(handler=run_report)
    return parser


def _error(argument, message) -> int:
    print(f"fem-impact report: error: {argument}: {message}", file=sys.stderr)
    return 2


def _scene_error(exc) -> int:
    return _error(exc.field, str(exc)[len(exc.field) + 2:])      # without SceneError's "FIELD: "


def run_report(args) -> int:
    """Handler of `fem-impact report`: 0 on success, 2 on bad input."""
    from fem_impact.compare.report.build import PAPER_SCENES, check_out_dir, generate_report
    from fem_impact.compare.report.data import scene_data
    from fem_impact.compare.report.deps import MissingDependency, require
    from fem_impact.errors import SceneError

    from fem_impact.sweeps.backends import default_jobs
    if args.jobs is None:
        args.jobs = default_jobs()
    if args.jobs < 1:
        return _error("--jobs", f"must be a positive integer, got {args.jobs}")
    try:
        require()
    except MissingDependency as exc:
        return _error("missing dependency", str(exc))
    try:
        check_out_dir(args.out)
    except SceneError as exc:
        return _scene_error(exc)
    if args.cache:
        from fem_impact.outputs.atomic import check_output_file
        try:
            check_output_file(args.cache, "--cache")
        except SceneError as exc:
            return _scene_error(exc)
    scenes = list(args.scenes) or list(PAPER_SCENES)
    for name in scenes:
        try:
            scene_data(name)
        except (SceneError, ValueError) as exc:
            return _error(f"SCENE {name!r}", str(exc))
    command = "fem-impact report " + " ".join(sys.argv[2:] if sys.argv[1:2] == ["report"]
                                              else scenes)
    quiet = bool(getattr(args, "quiet", False))
    try:
        paths = generate_report(scenes, args.out, quick=args.quick, jobs=args.jobs,
                                cache_path=args.cache, reuse=not args.fresh, command=command,
                                progress=not quiet)
    except SceneError as exc:           # --cache inside --out; --out changed during the run
        return _scene_error(exc)
    if not quiet:
        print(f"wrote {paths['html']} and {paths['markdown']} in {paths['wall_time_s']:.1f} s")
    return 0
