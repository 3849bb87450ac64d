"""End to end: a scene run under another theory with --set, and `fem-impact modes` on a
Timoshenko family."""

import json
import subprocess
import sys

import pytest

pytestmark = pytest.mark.example
CLI = [sys.executable, "-m", "fem_impact.cli"]


def _cli(*args):
    return subprocess.run(CLI + list(args), capture_output=True, text=True, timeout=300)


def test_run_under_timoshenko_lists_its_frequencies():
    out = _cli("run", "transverse-free", "--json", "--set", 'bodies.beam.theory="timoshenko"',
               "--set", "bodies.beam.modes.count=6", "--set", "solver.jit=false")
    assert out.returncode == 0, out.stderr
    beam = json.loads(out.stdout)["modes"]["beam"][0]
    assert beam["family"] == "timoshenko-pinned-free" and beam["theory"] == "timoshenko"
    omega = beam["frequencies_rad_s"]
    assert len(omega) == 6 and all(a < b for a, b in zip(omega, omega[1:]))
    # below the Euler–Bernoulli first frequency (1.065e4 rad/s): shear and rotary inertia
    assert 1.0e4 < omega[0] < 1.065e4


def test_modes_command_on_a_timoshenko_family():
    out = _cli("modes", "timoshenko-cantilever", "--count", "4", "--slenderness", "10", "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["slenderness"] == 10.0 and len(report["frequency_errors"]) == 4
    assert report["frequency_error_max"] < 1e-7
    table = _cli("modes", "timoshenko-free-free", "--count", "3")
    assert table.returncode == 0 and "P4/P3" in table.stdout and "expected 6" in table.stdout


@pytest.mark.parametrize("args, words", [
    (["run", "transverse-free", "--set", 'bodies.beam.theory="kirchhoff"'], "bodies.beam.theory"),
    (["run", "axial-free", "--set", 'bodies.rod.theory="plane-stress"'], "bodies.rod.height"),
    (["modes", "timoshenko-cantilever", "--element", "hermite"], "--element"),
    (["modes", "timoshenko-cantilever", "--slenderness", "0.1"], "--slenderness"),
    (["modes", "beam-cantilever", "--slenderness", "10"], "--slenderness"),
])
def test_bad_theory_input_exits_2(args, words):
    out = _cli(*args)
    assert out.returncode == 2 and words in out.stderr and "Traceback" not in out.stderr


@pytest.mark.timeout(300)
def test_theory_benchmark_quick_prints_its_sections():
    import os
    from pathlib import Path
    root = Path(__file__).resolve().parents[2]
    env = {**os.environ, "PYTHONPATH": str(root)}          # this checkout's fem_impact
    out = subprocess.run([sys.executable, str(root / "benchmarks" / "theory_timing.py"), "--quick"],
                         capture_output=True, text=True, timeout=280, env=env)
    assert out.returncode == 0, out.stderr
    for words in ("e against the mode count", "against slenderness", "converged mode count",
                  "direct FE"):
        assert words in out.stdout


def test_modes_command_on_a_scene_under_timoshenko(tmp_path):
    from fem_impact.scene.text import builtin_scene_text
    text = builtin_scene_text("transverse-free").replace(
        "[bodies.beam]", '[bodies.beam]\ntheory = "timoshenko"')
    path = tmp_path / "thick.toml"
    path.write_text(text)
    out = _cli("modes", str(path), "--count", "3", "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["family"] == "timoshenko-pinned-free"
    assert abs(report["slenderness"] - 0.25 / (2.1e-8 / 1.92e-4) ** 0.5) < 1e-9
