"""`fem-impact`: run scenes, compare with the paper, list built-ins.

Further subcommands (`modes`, `report`, ...) come from the entry-point group
"fem_impact.commands": each entry is a `register(subparsers)` function, so packages
above fem_impact (compare/) extend the CLI without fem_impact importing them. Every
subcommand gets `-q/--quiet` (args.quiet: no progress or status messages on stderr).

Exit codes: 0 done, 1 simulation failed, 2 bad input, 130 interrupted (Ctrl-C).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import sys
import time

from fem_impact import __version__
from fem_impact.cli.console import emit, guard_streams, note, status
from fem_impact.outputs.exit_codes import strict_failure
from fem_impact.errors import SceneError


def _print_json(data):
    print(json.dumps(data, indent=2, default=float))


def _check_outputs(args):
    """Refuse unusable output options before the simulation, not after it: also two
    outputs to one file, or an output onto the scene file being read."""
    from fem_impact.outputs.atomic import check_output_dir, check_output_file
    targets = {}
    if args.csv is not None:
        targets["--csv"] = check_output_file(args.csv, "--csv")
    if args.plot is not None:
        from fem_impact.outputs.history_files import check_plot_path
        targets["--plot"] = check_output_file(args.plot, "--plot")
        check_plot_path(args.plot)            # the format of the name given, a link's too
    if args.vtk is not None and _plugin("fem_impact.exporters", "vtk") is None:
        raise SceneError("--vtk", "VTK export needs the compare package (pip install fem-impact[report])")
    if args.vtk is not None:
        check_output_dir(args.vtk, "--vtk")
    _check_distinct(targets, args.scene)


def _check_distinct(targets, scene):
    """Refuse an output file that is another's, or the scene file itself."""
    from pathlib import Path
    seen = {}
    if Path(scene).is_file():
        seen[os.path.realpath(scene)] = f"the scene file {scene!r}"
    for option, target in targets.items():
        real = os.path.realpath(target)
        if real in seen:
            raise SceneError(option, f"{str(target)!r} is also {seen[real]}: it would be overwritten; "
                             "give another file name")
        seen[real] = f"the file of {option}"


def _mode_summary(scene) -> str:
    counts = [b.modes.count + (b.axial_modes.count if b.axial_modes else 0)
              for b in scene.bodies.values() if getattr(b, "modes", None)]
    return f", {sum(counts)} modes" if counts else ""


def _write_vtk(result, directory, quiet):
    from pathlib import Path
    pvd = Path(_plugin("fem_impact.exporters", "vtk")(result, directory))
    folders = sorted(pvd.parent.glob(f"{pvd.stem}.frames-*"))
    frames = sum(1 for _ in folders[-1].glob("*.vtu")) if folders else 0
    where = f" in {folders[-1].name}/" if folders else ""
    note(f"wrote {pvd}: ParaView collection of {frames} frames{where} (open the .pvd)", quiet)


def _written(path) -> str:
    """`path` as the status line names it: a link with the file it points at (written)."""
    from fem_impact.outputs.atomic import follow_link
    target = follow_link(path)
    return str(path) if str(target) == str(path) else f"{path} (a link to {target})"


def _write_series(result, args):
    from fem_impact.results.history import history
    from fem_impact.outputs.history_files import plot_history, write_csv
    hist = history(result)
    if args.csv:
        write_csv(hist, args.csv)
        note(f"wrote {_written(args.csv)}: {len(hist.t)} time samples", args.quiet)
    if args.plot:
        plot_history(hist, args.plot, title=f"{result.scene}: e = {result.e:.6f}")
        note(f"wrote {_written(args.plot)}", args.quiet)


def run_command(args) -> int:
    from fem_impact import load_scene, simulate
    from fem_impact.cli.result_text import format_result
    _check_outputs(args)
    scene = load_scene(args.scene, args.set)
    with status(f"simulating {scene.name}{_mode_summary(scene)}", args.quiet):
        result = simulate(scene)
    if args.vtk:
        _write_vtk(result, args.vtk, args.quiet)
    if args.csv or args.plot:
        _write_series(result, args)
    if args.json:
        _print_json(result.to_dict())
    else:
        emit(format_result(result))
    if result.warnings and args.strict:
        return strict_failure(len(result.warnings), "warning(s)")
    return 0


def paper_command(args) -> int:
    from fem_impact.paper import format_table, paper_comparison
    rows = paper_comparison(args.set, progress=lambda s: note(f"running {s} ...",
                                                              args.quiet or args.json))
    if args.json:
        _print_json(rows)
    else:
        emit(format_table(rows))
    return 0


def compile_command(args) -> int:
    from fem_impact.simulation import warm_up
    from fem_impact.solvers.kernel import jit
    if not jit.numba_available():
        raise SceneError("compile", "numba is not installed: the kernel runs interpreted "
                         "(pip install numba, a core dependency, to compile it)")
    why = jit.cache_unwritable()
    if why:
        raise SceneError("compile", f"the kernel compiles into its cache folder, and {why}: set "
                         "XDG_CACHE_HOME to a writable folder (the cache goes under it)")
    from fem_impact.solvers.kernel import aot
    aot.forget_failure(jit.cache_dir())         # a build that failed before is tried again
    for kind in ["linear", "nonlinear"] if args.nonlinear else ["linear"]:
        # the nonlinear warm-up also compiles a clamped frame's split modes (`arrowhead`)
        cold = not jit.cache_is_warm(kind) or (
            kind == "nonlinear" and not jit.piece_is_warm(*jit.CLAMPED_MODES))
        start = time.process_time()
        warm_up(nonlinear=kind == "nonlinear")
        spent = time.process_time() - start
        print(f"modal kernel, {kind} core: {'compiled' if cold else 'loaded from the cache'} in "
              f"{spent:.{1 if spent >= 1 else 3}f} s CPU ({jit.cache_dir()})")
    from fem_impact.solvers.kernel.notices import prune_stale_versions
    prune_stale_versions()                      # done at a cold compile too; here, warm or not
    return 0


def scenes_command(args) -> int:
    from fem_impact.scene.loading import builtin_scene_text, builtin_scenes
    if args.show:
        _write_toml(builtin_scene_text(args.show))
    elif args.json:
        _print_json([{"name": n, "description": d} for n, d in builtin_scenes().items()])
    else:
        for name, description in builtin_scenes().items():
            emit(f"{name:<18} {description}")
    return 0


def _write_toml(text):
    """A scene redirected to a file stays UTF-8 (TOML's encoding) whatever the console's;
    on a terminal it is shown like any other text."""
    if sys.stdout.isatty() or not hasattr(sys.stdout, "buffer"):
        emit(text.rstrip("\n"))
        return
    sys.stdout.flush()
    sys.stdout.buffer.write(text.encode("utf-8"))
    sys.stdout.buffer.flush()


def entry_points(group):
    from importlib.metadata import entry_points as read
    return read(group=group)


def _plugin(group, name):
    for ep in entry_points(group=group):
        if ep.name == name:
            return ep.load()
    return None


def _add_quiet(parser, default):
    parser.add_argument("-q", "--quiet", action="store_true", default=default,
                        help="no progress or status messages on stderr (errors still shown)")


BUILT_IN = ("run", "paper", "scenes", "sweep", "plot")


def _needs_plugins(argv) -> bool:
    """Whether the command line needs the plugin commands (modes, report): reading the
    package metadata for them costs ~30 ms a run otherwise spent for nothing."""
    words = [a for a in (sys.argv[1:] if argv is None else argv)]
    if any(a in ("-h", "--help") for a in words):
        return True
    command = next((a for a in words if not a.startswith("-")), None)
    return command not in BUILT_IN


def build_parser(plugins=True) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="fem-impact", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"fem-impact {__version__}")
    _add_quiet(parser, False)
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="simulate a scene and print e and the post-impact state")
    run.add_argument("scene", help="built-in scene name (see `fem-impact scenes`) or a .toml file")
    run.add_argument("--json", action="store_true", help="print one JSON object")
    run.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                     help="override a scene field, e.g. bodies.rod.modes.count=60 (TOML value)")
    run.add_argument("--vtk", metavar="DIR", help="also write the impact as VTK frames + .pvd")
    run.add_argument("--csv", metavar="FILE", help="also write the time series (t, contact force "
                     "and indentation, velocities, energies) as CSV")
    run.add_argument("--plot", metavar="FILE.png", help="also plot force, velocities and energy "
                     "against time (needs matplotlib: the 'plot' extra)")
    run.add_argument("--strict", action="store_true", help="exit with code 3 when the result "
                     "carries warnings (a mode count that does not resolve the contact, an "
                     "energy error above its tolerance)")
    run.set_defaults(handler=run_command)
    paper = sub.add_parser("paper", help="the paper's reported figures beside ours")
    paper.add_argument("--json", action="store_true", help="print the rows as a JSON list")
    paper.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                       help="override a field in all four paper scenes (e.g. solver.rtol=1e-10; "
                            "the axial body is 'rod', the transverse one 'beam')")
    paper.set_defaults(handler=paper_command)
    scenes = sub.add_parser("scenes", help="list the built-in scenes")
    scenes.add_argument("--json", action="store_true", help="print a JSON list of {name, description}")
    scenes.add_argument("--show", metavar="NAME", help="print the built-in scene NAME as TOML, "
                        "to start a scene of one's own from (fem-impact scenes --show axial-free > mine.toml)")
    scenes.set_defaults(handler=scenes_command)
    compile_ = sub.add_parser("compile", help="compile the modal kernel now (once per version; "
                              "later runs load it from the disk cache) and remove other versions' "
                              "stale cache folders")
    compile_.add_argument("--nonlinear", action="store_true", help="also the time loop of scenes "
                          "with turning bodies (the pendulum and free-beam scenes)")
    compile_.set_defaults(handler=compile_command)
    from fem_impact.sweeps.cli import register as register_sweeps    # sweep, plot
    register_sweeps(sub)
    for ep in (entry_points(group="fem_impact.commands") if plugins else ()):
        ep.load()(sub)
    for subparser in sub.choices.values():
        try:     # after the subcommand too; SUPPRESS keeps the value given before it
            _add_quiet(subparser, argparse.SUPPRESS)
        except argparse.ArgumentError:      # the subcommand defines its own
            pass
    return parser


def _parse(argv):
    """The parsed command line. A built-in command is parsed without the plugin commands;
    if that fails, the error is given by the full parser, whose usage names every command."""
    if _needs_plugins(argv):
        return build_parser(True).parse_args(argv)
    try:
        with contextlib.redirect_stderr(io.StringIO()):
            return build_parser(False).parse_args(argv)
    except SystemExit as exc:
        if exc.code == 0:
            raise
    return build_parser(True).parse_args(argv)


def _quiet_kernel(quiet):
    """-q silences the kernel's compile lines too."""
    if not quiet:
        return contextlib.nullcontext()
    from fem_impact.solvers.kernel.notices import quiet_announcements
    return quiet_announcements()


def _main(argv) -> int:
    from numpy.linalg import LinAlgError
    try:
        args = _parse(argv)
        with _quiet_kernel(getattr(args, "quiet", False)):
            code = args.handler(args)
        sys.stdout.flush()            # a full disk shows here, not at exit
        return code
    except SceneError as exc:
        emit(f"fem-impact: error: {exc}", sys.stderr)
        return 2
    except (RuntimeError, LinAlgError) as exc:
        emit(f"fem-impact: simulation failed: {exc}", sys.stderr)
        return 1
    except MemoryError:
        emit("fem-impact: out of memory: reduce the mode count or the mesh", sys.stderr)
        return 1


def main(argv=None) -> int:
    guard_streams(sys.stdout, sys.stderr)
    try:
        return _main(argv)
    except KeyboardInterrupt:
        emit("fem-impact: interrupted", sys.stderr)
        # A Ctrl-C that lands inside an exec() of an import (scipy's array-API shim does
        # one) leaves CPython's "unhandled KeyboardInterrupt" flag set although it was
        # handled here, and the interpreter would then end itself by SIGINT instead of
        # exiting with 130; every exec() of a string clears that flag first.
        exec("pass")
        return 130
    except BrokenPipeError:          # output piped into `head` and the like
        sys.stderr.close()
        return 0
    except OSError as exc:           # e.g. stdout on a full disk or /dev/full
        _drop_stdout()
        where = f"{exc.filename}: " if exc.filename else "cannot write the output: "
        print(f"fem-impact: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 1


def _drop_stdout():
    """Point stdout at /dev/null, so the interpreter's own flush at exit cannot fail again."""
    try:
        sys.stdout = open(os.devnull, "w")
    except OSError:
        pass


if __name__ == "__main__":
    sys.exit(main())
