"""CLI manners: --version, python -m fem_impact, -q, Ctrl-C, non-UTF-8 consoles, scenes
--json/--show, run --csv/--plot/--vtk messages, status on terminals only."""

import argparse
import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from child_signals import default_sigint

import fem_impact
from fem_impact.cli import main

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

pytestmark = pytest.mark.example
MODULE = [sys.executable, "-m", "fem_impact"]
SMALL = ["--set", "bodies.rod.modes.count=4"]


def _run(*args, env=None, timeout=120):
    return subprocess.run(MODULE + list(args), capture_output=True, timeout=timeout,
                          env=None if env is None else {**os.environ, **env})


def test_version(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"fem-impact {fem_impact.__version__}"


def test_python_dash_m_runs_the_cli():
    out = _run("run", "axial-free", *SMALL)
    assert out.returncode == 0, out.stderr
    assert out.stdout.decode().startswith("scene axial-free: e = ")
    assert out.stderr == b""           # no status line when stderr is not a terminal


def test_scenes_json(capsys):
    assert main(["scenes", "--json"]) == 0
    listed = json.loads(capsys.readouterr().out)
    assert {s["name"]: s["description"] for s in listed} == fem_impact.builtin_scenes()


def test_scenes_show_is_the_scene_as_utf8_toml_on_any_console():
    out = _run("scenes", "--show", "transverse-rigid", env={"PYTHONIOENCODING": "cp1252"})
    assert out.returncode == 0, out.stderr
    shown = tomllib.loads(out.stdout.decode("utf-8"))
    builtin = tomllib.loads((Path(fem_impact.__file__).parent / "scene" / "builtin" / "transverse-rigid.toml")
                            .read_text(encoding="utf-8"))
    assert shown == builtin and "ρA L³/3" in out.stdout.decode("utf-8")   # comments kept


def test_scenes_show_unknown(capsys):
    assert main(["scenes", "--show", "nope"]) == 2
    assert "unknown built-in scene 'nope'" in capsys.readouterr().err


def test_cp1252_console_gets_ascii_names():
    out = _run("paper", env={"PYTHONIOENCODING": "cp1252"})
    assert out.returncode == 0 and b"Traceback" not in out.stderr, out.stderr
    text = out.stdout.decode("cp1252")
    for name in ("V1+ striker", "X_dot2+ reference", "omega+ (rad/s)", "theta_dot+ reference",
                 "docs/model.md §4"):
        assert name in text
    rows = [line for line in text.splitlines()[2:] if line.strip()]
    assert len(rows) == 14 and len({line.index("%") for line in rows}) == 1   # columns kept
    run = _run("run", "transverse-rigid", "--set", "bodies.beam.modes.count=4",
               env={"PYTHONIOENCODING": "cp1252"})
    assert run.returncode == 0 and "[vx, vy, omega]" in run.stdout.decode("cp1252")


def test_quiet_before_or_after_the_subcommand(tmp_path, capsys):
    csv = tmp_path / "a.csv"
    args = ["run", "axial-rigid", *SMALL, "--csv", str(csv)]
    assert main(args) == 0
    rows = len(csv.read_text().splitlines()) - 1
    assert capsys.readouterr().err.strip() == f"wrote {csv}: {rows} time samples"
    for quiet in (["-q"] + args, args + ["--quiet"]):
        assert main(quiet) == 0
        captured = capsys.readouterr()
        assert captured.err == "" and "e = " in captured.out


def test_run_csv_and_plot(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    csv, png = tmp_path / "run.csv", tmp_path / "run.png"
    assert main(["run", "axial-rigid", *SMALL, "--csv", str(csv), "--plot", str(png), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    names = csv.read_text().splitlines()[0].split(",")
    data = dict(zip(names, np.loadtxt(csv, delimiter=",", skiprows=1).T))
    assert np.all(np.diff(data["t_s"]) > 0)
    assert data["striker.vx_m_s"][-1] == pytest.approx(result["bodies"]["striker"]["velocity_after"][0], abs=1e-9)
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_bad_output_path_is_refused_before_the_run(tmp_path, capsys):
    assert main(["run", "axial-free", "--csv", str(tmp_path / "no" / "a.csv")]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "--csv" in captured.err and "does not exist" in captured.err


def test_vtk_says_what_it_wrote(tmp_path, capsys):
    assert main(["run", "axial-rigid", *SMALL, "--vtk", str(tmp_path / "vtk")]) == 0
    message = capsys.readouterr().err.strip()
    pvd = tmp_path / "vtk" / "axial-rigid.pvd"
    frames = list((tmp_path / "vtk").glob("axial-rigid.frames-*/*.vtu"))
    assert message.startswith(f"wrote {pvd}: ParaView collection of {len(frames)} frames")
    assert pvd.is_file() and len(frames) > 100


def _wait_for_numpy(proc, limit=30.0):
    """Until the child has imported numpy (it is then inside main's try), or a time limit."""
    maps, start = Path(f"/proc/{proc.pid}/maps"), time.monotonic()
    while time.monotonic() - start < limit and proc.poll() is None:
        if not maps.exists():
            time.sleep(2.0)
            return
        if "_multiarray_umath" in maps.read_text(errors="replace"):
            return
        time.sleep(0.05)


def test_ctrl_c_one_line_exit_130_no_files(tmp_path):
    csv = tmp_path / "long.csv"
    # the clamped pendulum at 1000 modes, interpreted: every step re-solves the frame's
    # dense 1001² eigenproblem (docs/kernel.md §5), about a minute of steps, so the run is
    # surely still going (a compiled loop would not see the signal until it returned).
    # FEM_IMPACT_JIT=0: nothing compiled, not even the split modes' piece, whose first
    # build would say so on stderr
    proc = subprocess.Popen(MODULE + ["run", "transverse-rigid", "--set", "bodies.beam.modes.count=1000",
                                      "--set", "solver.jit=false", "--csv", str(csv)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, preexec_fn=default_sigint,
                            env={**os.environ, "FEM_IMPACT_JIT": "0"})
    try:
        _wait_for_numpy(proc)
        time.sleep(0.3)
        assert proc.poll() is None, "the 400-mode run ended before the interrupt: pick a longer one"
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130
    assert err == b"fem-impact: interrupted\n" and out == b""
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(not hasattr(os, "openpty"), reason="needs a pseudo-terminal")
@pytest.mark.parametrize("quiet", [False, True])
def test_status_on_a_terminal_only(quiet):
    import pty  # noqa: F401  (POSIX)
    import select
    master, slave = os.openpty()
    args = ["run", "axial-rigid", *SMALL] + (["-q"] if quiet else [])
    proc = subprocess.Popen(MODULE + args, stdout=subprocess.DEVNULL, stderr=slave,
                            env={**os.environ, "TERM": "xterm", "COLUMNS": "100"})
    os.close(slave)
    seen = b""
    try:
        while select.select([master], [], [], 60)[0]:
            try:
                chunk = os.read(master, 4096)
            except OSError:             # the child closed the terminal
                break
            if not chunk:
                break
            seen += chunk
        proc.wait(timeout=60)
    finally:
        proc.kill()
        os.close(master)
    assert proc.returncode == 0
    assert (b"simulating axial-rigid, 4 modes" in seen) is not quiet



def test_cp1252_console_other_writers_fall_back_too(monkeypatch):
    """main() guards the streams, so text fem-impact does not format itself (argparse,
    subcommands from other packages) falls back too instead of raising UnicodeEncodeError."""
    raw = io.BytesIO()
    monkeypatch.setattr(sys, "stdout", io.TextIOWrapper(raw, encoding="cp1252"))
    assert main(["scenes"]) == 0
    sys.stdout.write("e∞ of θ̇\n")          # as a plugin's print would
    sys.stdout.flush()
    text = raw.getvalue().decode("cp1252")
    assert "axial-free" in text and text.endswith("einf of theta_dot\n")


@pytest.mark.timeout(30)
def test_every_subcommand_takes_quiet_after_it_and_keeps_it_before():
    """`-q` after any subcommand (sweep defines its own, with its own help), and a `-q`
    before the subcommand is not reset by the subcommand's default."""
    from fem_impact.cli.commands import build_parser
    parser = build_parser(plugins=True)
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, subparser in sub.choices.items():
        assert "-q" in subparser._option_string_actions, name
    assert parser.parse_args(["sweep", "axial-free", "-q"]).quiet is True
    assert parser.parse_args(["-q", "sweep", "axial-free"]).quiet is True
    assert parser.parse_args(["sweep", "axial-free"]).quiet is False


@pytest.mark.timeout(30)
def test_a_bad_built_in_command_line_names_every_command_in_its_usage(capsys):
    """A built-in command is parsed without the plugin commands (modes, report); its
    error still shows the usage of them all, once."""
    with pytest.raises(SystemExit) as exit_:
        main(["sweep", "axial-free", "--no-such-option"])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert err.count("usage:") == 1 and "modes" in err and "report" in err
    assert "unrecognized arguments: --no-such-option" in err
