"""The benchmark beside the peers runs end to end and reports every figure; its peer models
are the same physics as fem-impact (nothing is timed here: speed is never asserted)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.example
ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))

SECTIONS = {"header", "process", "per_call", "scaling", "accuracy", "targets", "wall_time_s"}
TARGETS = 15          # issue 16's targets that the benchmark measures (sweep and report apart)


@pytest.mark.timeout(240)
def test_benchmark_quickest_run_reports_every_figure(tmp_path):
    """--quick --interpreted: no compile at all (no cold compile, the default call
    interpreted), one repeat, axial-free only; Exudyn in when installed."""
    out_json = tmp_path / "bench.json"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "kernel_speed.py"), "--quick",
                          "--interpreted", "--repeats", "1", "--scenes", "axial-free",
                          "--json", str(out_json)], capture_output=True, text=True, timeout=230, env=env)
    assert out.returncode == 0, out.stderr
    text = out.stdout
    assert "load average" in text and "pinned to 1 thread with threadpoolctl" in text
    assert "DOP853 rtol 1e-9" in text and "hand-written solve_ivp" in text
    assert "error and steps per rtol" in text and "time(100)/time(30)" in text
    data = json.loads(out_json.read_text())
    assert SECTIONS <= set(data)
    assert len(data["targets"]) == TARGETS
    assert all(t["pass"] in (True, False, None) for t in data["targets"])
    names = [c["name"] for c in data["per_call"]["axial-free"]["candidates"]]
    assert names[0] == "default simulate(scene)" and any(n.startswith("hand-written") for n in names)
    # the floor of the per-call targets: the same kernel with nothing around it
    default, alone = data["per_call"]["axial-free"]["candidates"][:2]
    assert alone["name"].startswith("the kernel alone") and alone["steps"] == default["steps"]
    floors = [t for t in data["targets"] if "kernel_alone" in t]
    assert [t["target"] for t in floors] == [f"axial-free: {peer} / default" for peer in (
        ["Exudyn best (build + solve)"] if "Exudyn" in " ".join(names) else []) + [
        "DOP853 rtol 1e-9", "hand-written model"]]
    assert all(t["kernel_alone"] > 0 for t in floors) and "the kernel alone" in text
    # and the default call with every figure of the result read (evaluated at first reading)
    full = data["per_call"]["axial-free"]["candidates"][2]
    assert full["name"].startswith("default, every figure read") and full["e"] == default["e"]
    assert all(t["every_figure"] > 0 for t in floors) and "every figure read" in text
    peers_within = [c for c in data["per_call"]["axial-free"]["candidates"] if c["name"] != "DOP853 rtol 1e-9"]
    assert all(c["error"] <= 1e-6 for c in peers_within)       # every peer at its best setting within 1e-6
    rows = data["accuracy"]["axial-free"]["rows"]
    assert {(r["method"], r["rtol"]) for r in rows} >= {("modal-collocation", 1e-6), ("DOP853", 1e-8)}
    assert all(r["steps"] > 0 and r["error"] >= 0 for r in rows)
    assert data["process"]["whole_process_cpu_s"] > 0 and "cold_compile_cpu_s" not in data["process"]
    if data["header"]["exudyn"][0].isdigit():
        assert any(n.startswith("Exudyn") for n in names)
    else:
        assert "Exudyn: not installed, skipped" in text


ATTACHMENTS = [("axial-free", "free"), ("axial-rigid", "rigid")]


@pytest.mark.parametrize("scene, attachment", ATTACHMENTS)
def test_hand_written_model_agrees_with_the_kernel(scene, attachment):
    """The reference model of benchmarks/axial_by_hand.py is the same physics: its e agrees
    with fem-impact's to its own integration error (DOP853 rtol 1e-10, event location on
    the step interpolant; measured 4.4e-9 free, 2.2e-10 rigid): bound 1e-7. The rigid
    attachment's frame–mode coupling b is what a wrong factor would break (b = 0, tried:
    e = 1.0)."""
    from axial_by_hand import axial_impact
    import fem_impact
    e, _ = axial_impact(30, 1e-10, attachment=attachment)
    assert e == pytest.approx(fem_impact.simulate(fem_impact.load_scene(scene)).e, abs=1e-7)


@pytest.mark.parametrize("scene, attachment", ATTACHMENTS)
def test_exudyn_model_agrees_with_the_kernel(scene, attachment):
    """The Exudyn model of benchmarks/axial_exudyn.py is the same physics: at RK44 with
    steps of 5e-7 s its e agrees with fem-impact's default (itself ≤ 2e-9 from DOP853 rtol
    1e-12) to the fixed step's error (measured 2.3e-8 free, 3.3e-9 rigid): bound 1e-7."""
    pytest.importorskip("exudyn")
    import axial_exudyn
    import fem_impact
    e, steps = axial_exudyn.coefficient(30, "RK44", 5e-7, attachment=attachment)
    assert steps == round(axial_exudyn.END_TIME / 5e-7)
    assert e == pytest.approx(fem_impact.simulate(fem_impact.load_scene(scene)).e, abs=1e-7)


@pytest.mark.timeout(300)
def test_rtol_calibration_finds_the_default():
    """benchmarks/rtol_calibration.py on the default and the next looser rtol: the default
    meets the documented 1e-8 on every built-in scene and variant and 2e-6 does not
    (transverse-rigid at 40 modes 1.5e-8, measured), so the verdict names the default. Interpreted (FEM_IMPACT_JIT=0:
    the same results to 1e-12), so that it never waits for a compile."""
    env = dict(os.environ, PYTHONPATH=str(ROOT), FEM_IMPACT_JIT="0")
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "rtol_calibration.py"),
                          "--rtols", "1e-6", "2e-6"], capture_output=True, text=True, timeout=280,
                         env=env)
    assert out.returncode == 0, out.stderr
    assert "within 1e-08 on every built-in scene and variant: rtol 1e-06 (the default)" in out.stdout


@pytest.mark.timeout(120)
def test_core_versions_times_two_builds_side_by_side():
    """`benchmarks/core_versions.py` on this checkout's own linear core given as both builds
    (built ahead where numba is installed: the session compiled it): a row per scene with
    both times, their ratio, and the same steps and end time twice. Shape only, never a
    speed."""
    from fem_impact.solvers.kernel import jit
    if not jit.numba_available() or not jit.ahead_of_time() or not jit.cache_is_warm("linear"):
        pytest.skip("no linear core built ahead here")
    folder = str(jit.cache_dir())
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "core_versions.py"), folder, folder,
                          "--scenes", "axial-free", "--repeats", "1"], capture_output=True,
                         text=True, timeout=110, env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert out.returncode == 0, out.stderr
    row = out.stdout.splitlines()[1].split()
    assert row[0] == "axial-free" and float(row[1]) > 0 and float(row[2]) > 0 and float(row[3]) > 0
    steps, ends = row[4].split("/"), row[5].split("/")
    assert steps[0] == steps[1] and ends[0] == ends[1]


@pytest.mark.timeout(120)
def test_reference_solve_times_both_solves():
    """`benchmarks/reference_solve.py --repeats 1`: a row per problem with both CPU times,
    their ratio and both e, which agree to the reference's round-off floor (1e-9: the two
    solves' e differ by 3e-10 and 7e-10, docs/validation.md). Shape only, never a speed."""
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "reference_solve.py"), "--repeats", "1"],
                         capture_output=True, text=True, timeout=110, env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert out.returncode == 0, out.stderr
    rows = [line.split() for line in out.stdout.splitlines()[2:]]
    assert [r[0] for r in rows] == ["axial", "transverse"]
    for row in rows:
        assert all(float(x) > 0 for x in row[2:5])
        assert abs(float(row[5]) - float(row[7])) < 1e-9


@pytest.mark.timeout(120)
def test_secular_sums_times_both_compilations():
    """`benchmarks/secular_sums.py --counts 30 --repeats 1`: both CPU times, their ratio,
    and sums that agree to rounding (1e-12: reassociating sums of one sign moves them by a
    few ε). Shape only, never a speed."""
    pytest.importorskip("numba")
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "secular_sums.py"), "--counts", "30",
                          "--repeats", "1"], capture_output=True, text=True, timeout=110,
                         env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert out.returncode == 0, out.stderr
    rows = [line.split() for line in out.stdout.splitlines()[2:]]
    assert [r[0] for r in rows] == ["30"]
    assert all(float(x) > 0 for x in rows[0][1:4]) and float(rows[0][4]) < 1e-12
