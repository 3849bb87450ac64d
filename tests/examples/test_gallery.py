"""The example gallery (examples/): each example's main() runs, and its results make
physical sense. Small mode counts keep them fast; the checks hold at any count."""

import importlib.util
import math
from pathlib import Path

import pytest

pytestmark = pytest.mark.example
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _example(name):
    spec = importlib.util.spec_from_file_location(f"gallery_{name}", EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_gallery_lists_every_example():
    listed = (EXAMPLES / "README.md").read_text(encoding="utf-8")
    for script in EXAMPLES.glob("*.py"):
        assert f"`{script.name}`" in listed


def test_own_scene_momentum_and_energy(capsys):
    out = _example("own_scene").main(modes=10)
    assert "e = " in capsys.readouterr().out
    assert out["impacts"] == 1
    # e is the separation speed over the approach speed of the rigid-body-equivalent
    # velocities (paper Eq. 28), to round-off
    assert out["e"] == pytest.approx((out["rod_velocity_after"] - out["ball_velocity_after"])
                                     / out["ball_velocity_before"], rel=1e-12)
    # free bodies, no ground: momentum is conserved (integration at rtol 1e-9)
    assert out["momentum_after"] == pytest.approx(out["momentum_before"], rel=1e-8)
    # the rigid model's loss, Eq. 19, is what the rod keeps as vibration; the two agree
    # to the run's energy error (~3e-8 of the 0.016 J)
    assert out["vibration_energy_J"] == pytest.approx(out["rigid_energy_loss_J"], rel=1e-5)
    assert out["ball_velocity_after"] < out["rod_velocity_after"]     # separating


def test_sweep_e_falls_with_speed_and_the_contact_follows_hertz():
    rows = _example("sweep_velocity").main(speeds=(0.5, 1.0, 2.0, 4.0), modes=10, show=False)
    assert [r["speed_m_s"] for r in rows] == [0.5, 1.0, 2.0, 4.0]
    e = [r["e"] for r in rows]
    assert all(0.0 < x < 1.0 for x in e) and all(a > b for a, b in zip(e, e[1:]))
    for a, b in zip(rows, rows[1:]):
        # a Hertz impact of rigid masses lasts ~ v^(-1/5); the rod's compliance moves the
        # exponent a little (measured -0.19), a wrong speed or contact law moves it a lot
        ratio = math.log(b["speed_m_s"] / a["speed_m_s"])
        assert -0.25 < math.log(b["contact_duration_s"] / a["contact_duration_s"]) / ratio < -0.15
        assert 1.0 < math.log(b["peak_force_N"] / a["peak_force_N"]) / ratio < 1.3     # ~ v^(6/5)


def test_paraview_export_is_a_time_series_vtk_reads(tmp_path):
    pv = pytest.importorskip("pyvista", reason="needs pyvista (VTK): the test or render extra")
    out = _example("paraview_export").main(tmp_path / "pv", modes=6, frames=12, show=False)
    times = out["times_s"]
    assert len(times) >= 12 and times == sorted(times) and times[0] == 0.0
    assert {"displacement", "elastic_displacement", "velocity", "bending_moment",
            "curvature"} <= set(out["point_arrays"])
    assert out["peak_bending_moment_Nm"] > 0.0        # the impact bends the beam
    reader = pv.get_reader(str(out["pvd"]))           # VTK's own .pvd reader, as ParaView's
    assert reader.number_time_points == len(times)
    reader.set_active_time_point(0)
    assert float(abs(reader.read()[0].point_data["bending_moment"]).max()) == 0.0   # at rest
