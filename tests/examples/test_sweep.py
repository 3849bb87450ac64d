"""End-to-end sweeps: `fem-impact sweep` rows against `fem-impact run`, Ctrl-C and resume,
failed points, the restitution map, Parquet, the Python API, and Dask (a real scheduler
and workers started on 127.0.0.1 here, and a LocalCluster) against local processes.

Scenes run with few modes (8) so that a point costs tens of milliseconds.
"""

import csv
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from child_signals import default_sigint

import fem_impact
from fem_impact.sweeps.worker import RESULT_FIELDS

pytestmark = pytest.mark.example
CLI = [sys.executable, "-m", "fem_impact.cli"]
FEW_MODES = "bodies.rod.modes.count=8"
COMPARED = [k for k in RESULT_FIELDS if k != "wall_time_s"]


def _cli(*args, timeout=300):
    return subprocess.run(CLI + list(args), capture_output=True, text=True, timeout=timeout)


def read_table(folder):
    with open(folder / "results.csv", newline="") as fh:
        return list(csv.DictReader(fh))


def without_times(rows):
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]


def test_grid_rows_equal_fem_impact_run(tmp_path):
    out = _cli("sweep", "axial-free", "--vary", "bodies.striker.mass=0.2,0.35",
               "--vary", "bodies.striker.velocity.0=1.0,2.0,3.5", "--set", FEW_MODES,
               "--out", str(tmp_path), "--jobs", "2")
    assert out.returncode == 0, out.stderr
    assert "6 points: 6 computed, 0 reused" in out.stdout
    rows = read_table(tmp_path)
    assert [(r["bodies.striker.mass"], r["bodies.striker.velocity.0"]) for r in rows] == [
        (m, v) for m in ("0.2", "0.35") for v in ("1.0", "2.0", "3.5")]
    for row in rows:
        run = _cli("run", "axial-free", "--json", "--set", FEW_MODES,
                   "--set", f"bodies.striker.mass={row['bodies.striker.mass']}",
                   "--set", f"bodies.striker.velocity.0={row['bodies.striker.velocity.0']}")
        assert run.returncode == 0, run.stderr
        expected = json.loads(run.stdout)
        assert row["status"] == "ok" and row["message"] == "; ".join(expected["warnings"])
        assert int(row["impacts"]) == expected["impacts"]
        for key in COMPARED:
            if key != "impacts":
                assert float(row[key]) == expected[key], key        # exactly: repr round trip


# enough points that the interrupt lands mid-sweep: a point of the 8-mode rod costs ~1 ms
# (structures built once), so 40 points were all stored before a Ctrl-C could arrive
POINTS = 2000


def test_interrupted_sweep_resumes_to_the_same_table(tmp_path):
    args = ["sweep", "axial-free", "--vary", f"bodies.striker.velocity.0=linspace(0.5,5,{POINTS})",
            "--set", FEW_MODES, "--out", str(tmp_path / "cut")]
    proc = subprocess.Popen(CLI + args + ["--jobs", "2"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=default_sigint)
    results = tmp_path / "cut" / "results.csv"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None and (
            not results.is_file() or results.read_text().count("\n") < 3):
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGINT)          # as Ctrl-C does: parent and workers
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    stored = len(read_table(tmp_path / "cut"))
    assert 2 <= stored < POINTS
    assert f"interrupted: {stored} of {POINTS} points stored" in err and "Traceback" not in err
    again = _cli(*args, "--jobs", "1")
    assert again.returncode == 0, again.stderr
    assert f"{POINTS - stored} computed, {stored} reused" in again.stdout
    fem_impact.sweep("axial-free", {"bodies.striker.velocity.0": f"linspace(0.5,5,{POINTS})"},
                     overrides=[FEW_MODES], out=tmp_path / "whole", jobs=1)
    assert without_times(read_table(tmp_path / "cut")) == without_times(read_table(tmp_path / "whole"))


def test_failed_points_are_stored_and_the_others_complete(tmp_path):
    out = _cli("sweep", "axial-free", "--vary", "bodies.striker.velocity.0=2.0,-1.0,1.0",
               "--vary", "bodies.striker.mass=0.2,-1", "--set", FEW_MODES,
               "--out", str(tmp_path), "--jobs", "2")
    assert out.returncode == 0, out.stderr
    rows = {(r["bodies.striker.velocity.0"], r["bodies.striker.mass"]): r for r in read_table(tmp_path)}
    assert len(rows) == 6 and "4 with status error" in out.stdout
    assert rows[("-1.0", "0.2")]["status"] == "error"          # fails in the run
    assert "no contact is approaching" in rows[("-1.0", "0.2")]["message"]
    assert rows[("2.0", "-1")]["status"] == "error"            # fails validation
    assert rows[("2.0", "-1")]["message"].startswith("bodies.striker.mass: must be positive")
    assert rows[("2.0", "-1")]["e"] == ""
    for v in ("2.0", "1.0"):
        ok = rows[(v, "0.2")]
        assert ok["status"] == "ok"
        expected = fem_impact.simulate(fem_impact.load_scene(
            "axial-free", [FEW_MODES, f"bodies.striker.velocity.0={v}"]))
        assert float(ok["e"]) == expected.e
    # --strict: the same sweep again reuses every point and exits 3 for the failed ones
    strict = _cli("sweep", "axial-free", "--vary", "bodies.striker.velocity.0=2.0,-1.0,1.0",
                  "--vary", "bodies.striker.mass=0.2,-1", "--set", FEW_MODES,
                  "--out", str(tmp_path), "--jobs", "1", "--strict")
    assert strict.returncode == 3 and "6 reused" in strict.stdout
    assert "4 point(s) with status error and --strict" in strict.stderr


def test_strict_sweep_without_failed_points_exits_0(tmp_path):
    out = _cli("sweep", "axial-free", "--vary", "bodies.striker.velocity.0=2.0,1.0", "--set",
               FEW_MODES, "--out", str(tmp_path), "--jobs", "1", "--strict", "-q")
    assert out.returncode == 0 and out.stderr == "", out.stderr


def test_a_path_wrong_at_every_point_is_refused_before_running(tmp_path):
    out = _cli("sweep", "axial-free", "--vary", "bodies.striker.velocty.0=1.0,2.0",
               "--out", str(tmp_path / "s"))
    assert out.returncode == 2 and "bodies.striker.velocty" in out.stderr
    assert not (tmp_path / "s" / "results.csv").exists()


def test_map_of_a_grid_reads_into_regular_grid_interpolator(tmp_path):
    from scipy.interpolate import RegularGridInterpolator
    out = _cli("sweep", "axial-free", "--vary", "contacts.impact.stiffness=3e9,6.4875e9",
               "--vary", "bodies.striker.velocity.0=linspace(1,3,3)", "--set", FEW_MODES,
               "--out", str(tmp_path), "--plot", "--quiet")
    assert out.returncode == 0 and out.stdout == "", out.stderr
    m = np.loadtxt(tmp_path / "map.csv", delimiter=",", ndmin=2)       # docs/sweeps.md's lines
    e = RegularGridInterpolator((m[1:, 0], m[0, 1:]), m[1:, 1:])
    rows = read_table(tmp_path)
    points = [(float(r["contacts.impact.stiffness"]), float(r["bodies.striker.velocity.0"])) for r in rows]
    assert list(e(points)) == [float(r["e"]) for r in rows]
    assert (tmp_path / "map.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    (tmp_path / "map.csv").unlink()
    again = _cli("plot", str(tmp_path))
    assert again.returncode == 0 and (tmp_path / "map.csv").is_file(), again.stderr


def test_plot_refuses_three_paths_before_running(tmp_path):
    out = _cli("sweep", "axial-free", "--vary", "bodies.striker.mass=0.2", "--vary",
               "bodies.striker.velocity.0=1.0", "--vary", "contacts.impact.stiffness=6e9",
               "--out", str(tmp_path), "--plot")
    assert out.returncode == 2 and "--plot" in out.stderr and not (tmp_path / "results.csv").exists()


def test_plot_without_matplotlib_is_refused_before_running(tmp_path):
    """As `run --plot`: the missing extra is named before the first point, not after the
    whole sweep (and the extra is `plot`, matplotlib alone)."""
    blocked = ("import sys; sys.modules['matplotlib'] = sys.modules['matplotlib.backend_bases'] = None; "
               "from fem_impact.cli import main; sys.exit(main())")
    out = subprocess.run([sys.executable, "-c", blocked, "sweep", "axial-free", "--vary",
                          "bodies.striker.velocity.0=1.0,2.0", "--set", FEW_MODES, "--out",
                          str(tmp_path / "s"), "--plot"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 2 and 'pip install "fem-impact[plot]"' in out.stderr, out.stderr
    assert "Traceback" not in out.stderr and not (tmp_path / "s").exists()


def test_parquet_and_python_api_hold_the_csv_values(tmp_path):
    pq = pytest.importorskip("pyarrow.parquet", reason="needs pyarrow: the test or parquet extra")
    table = fem_impact.sweep("axial-free", {"bodies.striker.velocity.0": [1.0, 2.5]},
                             overrides=[FEW_MODES], out=tmp_path, jobs=1)
    assert table.dtype.names[:2] == ("bodies.striker.velocity.0", "e")
    rows = read_table(tmp_path)
    assert list(table["e"]) == [float(r["e"]) for r in rows]
    parquet = pq.read_table(tmp_path / "results.parquet").to_pydict()
    assert parquet["e"] == list(table["e"]) and parquet["impacts"] == list(table["impacts"])
    assert parquet["bodies.striker.velocity.0"] == [1.0, 2.5]
    again = fem_impact.sweep("axial-free", {"bodies.striker.velocity.0": [1.0, 2.5]},
                             overrides=[FEW_MODES], out=tmp_path, jobs=1)
    assert list(again["e"]) == list(table["e"])
    assert list(again["wall_time_s"]) == list(table["wall_time_s"])     # reused, not rerun


# Dask

START_S = 90          # bound on starting a scheduler or worker on a busy machine
GRID = ["--vary", "bodies.striker.velocity.0=linspace(0.5,4,3)", "--vary",
        "contacts.impact.stiffness=4e9,8e9", "--set", FEW_MODES]


def _stop(process):
    if process.poll() is None:
        process.send_signal(signal.SIGTERM)
        try:
            process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(timeout=30)


@pytest.fixture
def dask_scheduler(tmp_path):
    """The address of a dask scheduler with two one-thread workers, all on 127.0.0.1."""
    pytest.importorskip("distributed", reason="needs Dask: the test or dask extra")            # the test extra installs it
    file = tmp_path / "scheduler.json"
    log = open(tmp_path / "dask.log", "w")
    processes = [subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
         "--port", "0", "--no-dashboard", "--scheduler-file", str(file)],
        stdout=log, stderr=subprocess.STDOUT)]
    try:
        deadline = time.monotonic() + START_S
        while not file.is_file() and time.monotonic() < deadline:
            assert processes[0].poll() is None, (tmp_path / "dask.log").read_text()
            time.sleep(0.1)
        address = json.loads(file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        processes.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nworkers", "2",
             "--nthreads", "1", "--host", "127.0.0.1", "--no-dashboard"],
            stdout=log, stderr=subprocess.STDOUT))
        yield address
    finally:
        for process in reversed(processes):
            _stop(process)
        log.close()


def test_dask_cluster_gives_the_local_table(tmp_path, dask_scheduler):
    local = subprocess.run(CLI + ["sweep", "axial-free", *GRID, "--out", str(tmp_path / "local"),
                                  "--jobs", "1"], capture_output=True, text=True, timeout=300)
    assert local.returncode == 0, local.stderr
    dask = subprocess.run(CLI + ["sweep", "axial-free", *GRID, "--out", str(tmp_path / "dask"),
                                 "--scheduler", dask_scheduler], capture_output=True, text=True,
                          timeout=300)
    assert dask.returncode == 0, dask.stderr
    assert f"on Dask at {dask_scheduler}" in dask.stderr
    assert len(read_table(tmp_path / "dask")) == 6
    assert without_times(read_table(tmp_path / "dask")) == without_times(read_table(tmp_path / "local"))


def test_local_cluster_gives_the_local_table(tmp_path):
    pytest.importorskip("distributed", reason="needs Dask: the test or dask extra")
    vary = {"bodies.striker.velocity.0": [1.0, 2.0, 3.0]}
    here = fem_impact.sweep("axial-free", vary, overrides=[FEW_MODES], jobs=1)
    on_dask = fem_impact.sweep("axial-free", vary, overrides=[FEW_MODES], jobs=2,
                               scheduler="local", out=tmp_path)
    for key in ("e", "e_reference_velocities", "peak_force_N", "energy_error", "impacts"):
        assert list(on_dask[key]) == list(here[key]), key


def test_latin_hypercube_sweep_is_stored_and_plotted_as_a_scatter(tmp_path):
    import tomllib
    out = _cli("sweep", "axial-free", "--sample", "5", "--seed", "2", "--vary",
               "bodies.striker.velocity.0=0.5:4.0", "--vary", "contacts.impact.stiffness=3e9:9e9",
               "--set", FEW_MODES, "--out", str(tmp_path), "--plot")
    assert out.returncode == 0, out.stderr
    rows = read_table(tmp_path)
    assert len(rows) == 5 and all(r["status"] == "ok" for r in rows)
    meta = tomllib.loads((tmp_path / "sweep.toml").read_text())
    assert (meta["kind"], meta["sample"], meta["seed"]) == ("sample", 5, 2)
    assert meta["vary"]["contacts.impact.stiffness"]["range"] == [3e9, 9e9]
    assert (tmp_path / "map.png").is_file() and not (tmp_path / "map.csv").exists()


def test_paper_maps_vary_the_field_that_sets_the_impact_velocity():
    from fem_impact.sweeps.paper_maps import impact_velocity_field, restitution_maps
    from fem_impact.scene.loading import read_scene_table
    assert impact_velocity_field(read_scene_table("axial-rigid")[0]) == ("bodies.striker.velocity.0", 1.0)
    assert impact_velocity_field(read_scene_table("free-beam")[0]) == ("bodies.striker.velocity.1", -1.0)
    assert impact_velocity_field(read_scene_table("transverse-free")[0]) == \
        ("bodies.beam.angular_velocity", 0.19)
    few = ["bodies.beam.modes.count=4"]
    maps = restitution_maps("transverse-free", velocities=(1.5,), positions=(0.6, 1.0),
                            overrides=few, jobs=1)
    speed, where = maps["impact_velocity"], maps["contact_position"]
    run = fem_impact.simulate(fem_impact.load_scene(
        "transverse-free", few + [f"bodies.beam.angular_velocity={1.5 / 0.19!r}"]))
    assert speed.e == (run.e,) and speed.x == (1.5,)
    at_tip = fem_impact.simulate(fem_impact.load_scene("transverse-free", few + ["contacts.impact.position=0.25"]))
    assert where.x == (0.15, 0.25) and where.e[1] == at_tip.e
    assert restitution_maps("axial-free", velocities=(2.0,), overrides=["bodies.rod.modes.count=4"],
                            jobs=1)["contact_position"] is None


def test_paper_maps_cover_the_papers_scenes_and_are_reused(tmp_path):
    from fem_impact.sweeps.paper_maps import paper_restitution_maps
    options = dict(velocities=(2.0,), positions=(1.0,), jobs=1, out=tmp_path)
    axial = paper_restitution_maps(("axial-free",), overrides=["bodies.rod.modes.count=4"], **options)
    stored = (tmp_path / "axial-free" / "impact-velocity" / "results.csv").read_text()
    again = paper_restitution_maps(("axial-free",), overrides=["bodies.rod.modes.count=4"], **options)
    assert again == axial
    assert (tmp_path / "axial-free" / "impact-velocity" / "results.csv").read_text() == stored
    from fem_impact.sweeps import paper_maps
    calls = []
    real = paper_maps.restitution_maps
    paper_maps.restitution_maps = lambda scene, **kw: calls.append(scene) or {}
    try:
        paper_restitution_maps()
    finally:
        paper_maps.restitution_maps = real
    assert calls == ["axial-free", "axial-rigid", "transverse-free", "transverse-rigid"]


def test_paper_maps_figure(tmp_path):
    pytest.importorskip("matplotlib")
    from fem_impact.sweeps.paper_maps import RestitutionCurve, restitution_maps_figure
    curve = RestitutionCurve("s", "impact velocity", "m/s", "p", (1.0, 2.0), (1.0, 2.0),
                             (0.6, 0.55), ("ok", "ok"))
    target = restitution_maps_figure({"s": {"impact_velocity": curve, "contact_position": None}},
                                     tmp_path / "maps.png")
    assert target.read_bytes()[:4] == b"\x89PNG"


def test_throughput_benchmark_prints_its_table():
    from pathlib import Path
    script = Path(__file__).resolve().parents[2] / "benchmarks" / "sweep_throughput.py"
    out = subprocess.run([sys.executable, str(script), "--points", "3", "--modes", "4", "--no-dask",
                          "--target", "0", "--interpreted"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    for row in ("bare simulate loop", "sweep --jobs 1", "sweep --jobs 2", "sweep machinery"):
        assert row in out.stdout
