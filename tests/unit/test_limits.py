"""What is refused or warned, and why (docs/limits.md): messages that name the real cause,
sizes and costs checked before the work, and warnings where the contact model stops
holding. Each case is cheap: a refusal before any work, or a run of a few hundred steps."""

import copy
import dataclasses
import math
import os
import re
import socket
import sys
import threading
from pathlib import Path

import pytest

import fem_impact
from fem_impact import SceneError, load_scene
from fem_impact.cli import main
from fem_impact.scene.loading import scene_from_table
from fem_impact.sweeps import backends

sys.path.insert(0, str(Path(__file__).parent))
from test_law_scene import BALL_ON_BAR  # noqa: E402

SWEEP = ["sweep", "axial-free", "--vary", "contacts.impact.stiffness=6e9,7e9", "--quiet",
         "--jobs", "1", "--set", "bodies.rod.modes.count=5"]


def _error(scene, overrides):
    with pytest.raises(SceneError) as info:
        load_scene(scene, overrides)
    return info.value


# --- messages that name the real cause ---------------------------------------------------

class _PlainServer:
    """A TCP server on 127.0.0.1 that is not a Dask scheduler: it answers what it reads
    with an HTTP error ("http"), echoes it ("echo": Dask's handshake comes back intact,
    then the wrong messages), or accepts and stays silent ("silent")."""

    def __init__(self, mode: str):
        self.sock = socket.create_server(("127.0.0.1", 0))
        self.port = self.sock.getsockname()[1]
        self.mode, self.open = mode, []
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self):
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:                 # closed
                return
            self.open.append(conn)
            if self.mode != "silent":
                threading.Thread(target=self._answer, args=(conn,), daemon=True).start()

    def _answer(self, conn):
        try:
            while data := conn.recv(65536):
                conn.sendall(data if self.mode == "echo" else
                             b"HTTP/1.0 400 Bad Request\r\nContent-Length: 0\r\n\r\n")
        except OSError:
            pass

    def close(self):
        for conn in self.open:
            conn.close()
        self.sock.close()


@pytest.mark.timeout(30)
@pytest.mark.parametrize("mode, words", [
    ("http", "something answers at .* but it is not a Dask scheduler .*MemoryError"),  # was: out of memory
    ("echo", "something answers at .* but it is not a Dask scheduler .*AssertionError"),  # was: a traceback
    ("silent", "sent no Dask handshake within 1 s: it is not a Dask scheduler"),  # was: a hang
])
def test_a_tcp_server_that_is_not_dask_is_named_so(tmp_path, capsys, monkeypatch, mode, words):
    monkeypatch.setattr(backends, "CONNECT_S", 0.5)
    monkeypatch.setattr(backends, "HANDSHAKE_S", 0.5, raising=False)
    server = _PlainServer(mode)
    try:
        code = main(SWEEP + ["--scheduler", f"tcp://127.0.0.1:{server.port}", "--out", str(tmp_path / "s")])
    finally:
        server.close()
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.startswith("fem-impact: error: --scheduler: ")
    assert re.search(words, err), err


def test_a_run_stopped_by_max_steps_blames_max_steps():
    """The kernel stops at step 20 of ~115; the message named solver.time_limit."""
    scene = load_scene("axial-free", ["solver.max_steps=20"])
    with pytest.raises(SceneError, match=r"after solver.max_steps = 20 steps, with the bodies "
                                         r"still in contact; raise solver.max_steps") as info:
        fem_impact.simulate(scene)
    assert info.value.field == "solver.max_steps"


def test_sweep_out_on_a_file_exits_2_naming_out(tmp_path, capsys):
    file = tmp_path / "taken"
    file.write_text("mine\n")
    assert main(SWEEP + ["--out", str(file)]) == 2
    assert "error: --out: " in capsys.readouterr().err and file.read_text() == "mine\n"
    assert main(SWEEP + ["--out", str(file / "sub")]) == 2
    assert f"--out: '{file}' is a file, so '{file / 'sub'}' cannot be made" in capsys.readouterr().err


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs Linux's /proc")
def test_sweep_out_that_cannot_be_made_exits_2_naming_out(capsys):
    """/proc refuses new entries even to root, which os.access cannot foresee."""
    assert main(SWEEP + ["--out", "/proc/fem-impact-no-such-store"]) == 2
    assert "error: --out: cannot write the store in '/proc/" in capsys.readouterr().err


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_sweep_out_in_a_read_only_folder_exits_2_naming_out(tmp_path, capsys):
    folder = tmp_path / "ro"
    folder.mkdir(mode=0o500)
    assert main(SWEEP + ["--out", str(folder / "sub")]) == 2
    err = capsys.readouterr().err
    assert "error: --out: " in err and "not writable" in err


def test_a_tiny_yield_pressure_is_refused_without_a_numpy_warning():
    """p_y = 1e-300 Pa overflowed R_p = 4E*a*³/(3F*) (a RuntimeWarning, then a run that
    never separates); the floor is 1e-6 E*. Just above it the run is clean (a leaked
    warning fails this test: filterwarnings = error)."""
    table = copy.deepcopy(BALL_ON_BAR)
    table["contacts"]["impact"].update(law="thornton", yield_pressure=1e-300)
    with pytest.raises(SceneError, match=r"below 1e-06 E\*") as info:
        scene_from_table(table)
    assert info.value.field == "contacts.impact.yield_pressure"
    e_star = scene_from_table(BALL_ON_BAR).contacts["impact"].effective_modulus
    table["contacts"]["impact"]["yield_pressure"] = 1.05e-6 * e_star
    result = fem_impact.simulate(scene_from_table(table))
    assert 0.0 < result.e < 0.01            # all but fully plastic: almost nothing comes back


# --- sizes and costs checked before the work ---------------------------------------------

def test_fe_modes_that_would_take_minutes_are_refused_from_the_counts():
    error = _error("axial-free", ["bodies.rod.modes.count=2000", 'bodies.rod.modes.source="fe"'])
    assert error.field == "bodies.rod.modes.count"
    assert "would take about 44 min" in str(error) and 'source = "analytic"' in str(error)
    load_scene("axial-free", ["bodies.rod.modes.count=300", 'bodies.rod.modes.source="fe"'])


def test_clamped_frame_modes_are_refused_before_the_dense_eigen_solve(monkeypatch):
    """2000 transverse-rigid modes under DOP853: refused from the modes' own frequencies,
    which bound the form's from below, before build_form (an O(n³) eigen-solve) runs."""
    from fem_impact import simulation

    def built(*_):
        raise AssertionError("build_form ran before the refusal")
    monkeypatch.setattr(simulation, "build_form", built)
    with pytest.raises(SceneError, match=r"needs at least \S+ steps") as info:
        fem_impact.simulate(load_scene("transverse-rigid", ["bodies.beam.modes.count=2000",
                                                            'solver.method="DOP853"']))
    assert info.value.field == "solver.max_steps"


@pytest.mark.parametrize("scene", ["transverse-rigid", "axial-rigid", "free-beam"])
def test_the_cost_floor_is_a_lower_bound_of_the_form(scene):
    from fem_impact.solvers.kernel.form import build_form
    from fem_impact.simulation import cost_floor, estimated_steps, time_scales
    from fem_impact.model.system import build_system
    loaded = load_scene(scene)
    system = build_system(loaded)
    speed, duration = time_scales(system)
    floor, form = cost_floor(system), build_form(system, speed, duration)
    assert floor.w.max() <= form.w.max() * (1 + 1e-12)
    for method in ("modal-collocation", "DOP853"):
        solver = dataclasses.replace(loaded.solver, method=method)
        assert estimated_steps(floor, solver, duration) <= estimated_steps(form, solver, duration) * (1 + 1e-12)


def test_a_scene_file_beyond_the_size_cap_is_refused_before_parsing(tmp_path):
    from fem_impact.scene.text import MAX_SCENE_BYTES
    path = tmp_path / "big.toml"
    path.write_text("[bodies.rod]\nposition = [" + "0.0, " * (MAX_SCENE_BYTES // 5) + "0.0]\n")
    error = _error(path, [])
    assert error.field == "scene" and "larger than 1000 kB" in str(error)


def test_an_override_beyond_the_size_cap_is_refused():
    from fem_impact.scene.text import MAX_OVERRIDE_CHARS
    value = "[" + "1, " * (MAX_OVERRIDE_CHARS // 3) + "1]"
    error = _error("axial-free", [f"bodies.rod.length={value}"])
    assert error.field == "--set bodies.rod.length" and "more than 100000" in str(error)


# --- silent acceptances ------------------------------------------------------------------

def test_an_indentation_that_is_not_small_is_a_warning(run_scene, capsys):
    """K_h = 1 N/m^1.5: the striker sinks 0.98 m into the 1.5 m rod and comes back, e = 1."""
    result = run_scene("axial-free", ("contacts.impact.stiffness=1",))
    (warning,) = result.warnings
    assert warning.startswith("contacts.impact: the peak indentation 0.981 m is 5.53e+03 % of "
                              "the section depth of 'rod' (0.0177 m), above 1 %")
    assert main(["run", "axial-free", "--set", "contacts.impact.stiffness=1", "--strict", "-q"]) == 3


def test_a_radius_and_a_depth_bound_the_indentation():
    """The smallest of R, length and section depth counts; depth √(12 I/A) when smaller."""
    from fem_impact.results.validity import contact_dimensions, section_depth
    scene = scene_from_table(BALL_ON_BAR)
    assert contact_dimensions(scene, scene.contacts["impact"]) == {
        "contacts.impact.radius": 0.01, "bodies.bar.length": 1.0,
        "the section depth of 'bar'": pytest.approx(0.01, rel=1e-12)}
    beam = load_scene("transverse-rigid").bodies["beam"]     # A = 1.92e-4 m², I = 2.1e-8 m⁴
    assert section_depth(beam) == pytest.approx(math.sqrt(1.92e-4), rel=1e-12)
    thin = dataclasses.replace(beam, second_moment_of_area=1e-10)
    assert section_depth(thin) == pytest.approx(math.sqrt(12e-10 / 1.92e-4), rel=1e-12)


@pytest.mark.parametrize("angle", ["1e300", "-1e300", "90", "12.6"])
def test_absurd_angles_are_refused(angle):
    error = _error("transverse-free", [f"bodies.beam.angle={angle}"])
    assert error.field == "bodies.beam.angle" and "beyond 4π" in str(error)


def test_an_angle_within_a_turn_either_way_is_accepted():
    assert load_scene("transverse-free", ["bodies.beam.angle=-12.5"]).bodies["beam"].angle == -12.5


@pytest.mark.parametrize("law, target, warned", [
    ("hunt-crossley", 1e-300, "this D gives e = 0.488"),
    ("lankarani-nikravesh", 1e-300, "this D gives e = 0.663"),
    ("hunt-crossley", 0.88, "this D gives e = 0.893"),
    ("hunt-crossley", 0.9, None),
    ("lankarani-nikravesh", 0.92, None),
])
def test_viscous_targets_far_from_one_are_a_warning(run_scene, law, target, warned):
    """The relations are first order in 1 − e; within 0.01 of the law's rigid-mass e
    above e = 0.894 (Hunt–Crossley) and 0.914 (Lankarani–Nikravesh)."""
    result = run_scene("axial-free", (f'contacts.impact.law="{law}"',
                                      f"contacts.impact.restitution={target}"))
    mine = [w for w in result.warnings if "restitution" in w]
    assert mine == [] if warned is None else (len(mine) == 1 and warned in mine[0])
