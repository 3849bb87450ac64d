"""VTK export (compare/export/vtk.py) and off-screen renders (render.py), read back with
meshio and pyvista, plus the `fem-impact run --vtk` entry point."""

import os
import subprocess
import sys

import meshio
import numpy as np
import pytest

import fem_impact.modal as modal
from fem_impact.compare.export import vtk as export
from fem_impact.compare.export.vtk import read_pvd, write_impact_vtk, write_modes_vtu
from fem_impact.errors import SceneError
from fem_impact.results.history import sample_times

pytestmark = pytest.mark.example
CLI = [sys.executable, "-m", "fem_impact.cli"]
FRAMES, POINTS = 30, 41
AXIAL = ("axial-rigid", ("bodies.rod.modes.count=8",))
PENDULUM = ("transverse-free", ("bodies.beam.modes.count=8",))
FREE_BEAM = ("free-beam", ("bodies.beam.modes.count=8",))


def _export(run_scene, case, directory):
    result = run_scene(*case)
    pvd = write_impact_vtk(result, directory, frames=FRAMES, points=POINTS)
    frames = [(t, meshio.read(f)) for t, f in read_pvd(pvd)]
    return result, pvd, frames


def _check_layout(result, pvd, frames, strain_arrays):
    pv = pytest.importorskip("pyvista", reason="needs pyvista (VTK): the test or render extra")
    times = sample_times(result, FRAMES)
    assert [t for t, _ in frames] == pytest.approx(times, rel=0, abs=0)
    n_points = sum(POINTS if hasattr(b, "length") else 1 for b in result.system.scene.bodies.values())
    for _, mesh in frames:
        assert mesh.points.shape == (n_points, 3) and np.all(mesh.points[:, 2] == 0)
        for name in ("displacement", "velocity", "elastic_displacement"):
            assert mesh.point_data[name].shape == (n_points, 3)
        assert set(strain_arrays) <= set(mesh.point_data)
        for i, name in enumerate(result.system.names):
            assert mesh.field_data[f"body:{name}"][0] == i
    reader = pv.get_reader(str(pvd))
    assert reader.number_time_points == len(times)
    reader.set_active_time_point(len(times) - 1)
    block = reader.read()
    assert isinstance(block, pv.MultiBlock) and block.n_blocks == 1
    grid = block[0]
    assert grid.n_points == n_points
    for name in ("displacement", "velocity"):
        assert grid.point_data[name].shape == (n_points, 3)
    for name in strain_arrays:
        assert name in grid.point_data
    assert set(grid.cell_data["body_id"]) == set(range(len(result.system.names)))
    assert grid.field_data["time"][0] == times[-1]
    np.testing.assert_array_equal(grid.point_data["displacement"], frames[-1][1].point_data["displacement"])


def test_axial_impact_frames(run_scene, tmp_path):
    result, pvd, frames = _export(run_scene, AXIAL, tmp_path / "vtk")
    assert pvd == tmp_path / "vtk" / "axial-rigid.pvd"
    _check_layout(result, pvd, frames, ("axial_strain", "axial_stress"))
    assert "curvature" not in frames[0][1].point_data
    np.testing.assert_array_equal(frames[0][1].point_data["displacement"], 0.0)
    rod = frames[-1][1].point_data["body_id"] == 1
    striker = np.nonzero(~rod)[0][0]
    body = result.system.scene.bodies["rod"]
    # after separation the striker flies freely: Δdisplacement = v⁺ Δt, v = v⁺
    t_sep = result.contacts["impact"]["intervals"][-1][1]
    k_sep = next(k for k, (t, _) in enumerate(frames) if t == t_sep)
    (t1, m1), (t2, m2) = frames[k_sep], frames[-1]
    v_after = np.array(result.bodies["striker"]["velocity_after"][:2])
    np.testing.assert_allclose(m2.point_data["velocity"][striker, :2], v_after, rtol=1e-9)
    moved = m2.point_data["displacement"][striker, :2] - m1.point_data["displacement"][striker, :2]
    np.testing.assert_allclose(moved, v_after * (t2 - t1), rtol=1e-7, atol=1e-15)
    for _, mesh in frames:
        strain, stress = mesh.point_data["axial_strain"], mesh.point_data["axial_stress"]
        np.testing.assert_allclose(stress[rod], body.youngs_modulus * strain[rod], rtol=1e-12)
        assert np.isnan(stress[striker])
        # clamped–free modes: u'(L) = 0, no stress at the far free end
        assert abs(stress[rod][-1]) <= 1e-9 * max(np.abs(stress[rod]).max(), 1.0)
    # momentum 0.2 kg · 2 m/s, rod by the trapezoid rule on 41 points (~0.2 % quadrature error)
    v, x = m2.point_data["velocity"][:, 0], m2.point_data["material_coordinate"]
    momentum = 0.2 * v[striker] + body.density * body.area * np.trapezoid(v[rod], x[rod])
    assert momentum == pytest.approx(0.4, rel=1e-2)


def test_pendulum_pin_stays_put(run_scene, tmp_path):
    result, pvd, frames = _export(run_scene, PENDULUM, tmp_path / "out")
    _check_layout(result, pvd, frames, ("curvature", "bending_moment"))
    body = result.system.scene.bodies["beam"]
    ei = body.youngs_modulus * body.second_moment_of_area
    tip_moved = 0.0
    for _, mesh in frames:
        d, v = mesh.point_data["displacement"], mesh.point_data["velocity"]
        assert np.abs(d[0]).max() < 1e-15 and np.abs(v[0]).max() < 1e-12    # the pin, x = 0
        moment = mesh.point_data["bending_moment"]
        np.testing.assert_allclose(moment, ei * mesh.point_data["curvature"], rtol=1e-12)
        assert abs(moment[-1]) <= 1e-9 * max(np.abs(moment).max(), 1.0)   # free end
        tip_moved = max(tip_moved, np.abs(d[-1]).max())
    assert tip_moved > 1e-6


def test_free_beam_ends_carry_no_moment(run_scene, tmp_path):
    result, pvd, frames = _export(run_scene, FREE_BEAM, tmp_path / "out")
    _check_layout(result, pvd, frames, ("curvature", "bending_moment"))
    beam = frames[0][1].point_data["body_id"] == 1
    for _, mesh in frames:
        moment = mesh.point_data["bending_moment"][beam]
        scale = max(np.abs(moment).max(), 1.0)
        assert abs(moment[0]) <= 1e-9 * scale and abs(moment[-1]) <= 1e-9 * scale
    assert np.abs(frames[len(frames) // 2][1].point_data["bending_moment"][beam]).max() > 1.0


def test_existing_directory_is_updated_and_failures_leave_nothing(run_scene, tmp_path, monkeypatch):
    result = run_scene(*AXIAL)
    target = tmp_path / "vtk"
    write_impact_vtk(result, target, frames=FRAMES, points=11)
    (target / "notes.txt").write_text("mine")
    write_impact_vtk(result, target, frames=5, points=11)
    assert len(frame_files(target)) == len(sample_times(result, 5))
    assert len(read_pvd(target / "axial-rigid.pvd")) == len(sample_times(result, 5))
    assert (target / "notes.txt").read_text() == "mine"

    calls = []
    real = export._write_vtu

    def failing(path, mesh, field_data=None):
        calls.append(path)
        if len(calls) == 3:
            raise OSError("disk full")
        real(path, mesh, field_data)

    monkeypatch.setattr(export, "_write_vtu", failing)
    with pytest.raises(SceneError, match="--vtk: could not write .* disk full"):
        write_impact_vtk(result, tmp_path / "fresh", frames=FRAMES, points=11)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["vtk"]
    calls.clear()
    with pytest.raises(SceneError, match="--vtk: could not write .* disk full"):
        write_impact_vtk(result, target, frames=FRAMES, points=11)
    assert len(read_pvd(target / "axial-rigid.pvd")) == len(sample_times(result, 5))
    assert len(frame_files(target)) == len(sample_times(result, 5))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["vtk"]


def frame_files(target):
    """The .vtu files of the one frame folder in `target`, checked against its .pvd."""
    folders = [p for p in target.iterdir() if p.is_dir()]
    assert len(folders) == 1 and folders[0].name.startswith("axial-rigid.frames-")
    files = sorted(folders[0].iterdir())
    assert files == sorted(f for _, f in read_pvd(target / "axial-rigid.pvd"))
    return files


def test_a_stop_before_the_pvd_switch_keeps_the_previous_export(run_scene, tmp_path,
                                                                monkeypatch):
    """Between moving the new frames in and replacing the .pvd, the old .pvd still points
    at its own, complete frames."""
    result = run_scene(*AXIAL)
    target = tmp_path / "vtk"
    write_impact_vtk(result, target, frames=5, points=11)
    before = read_pvd(target / "axial-rigid.pvd")
    real = os.replace

    def stop_at_pvd(src, dst):
        if str(dst).endswith(".pvd"):
            raise KeyboardInterrupt
        real(src, dst)

    monkeypatch.setattr(export.os, "replace", stop_at_pvd)
    with pytest.raises(KeyboardInterrupt):
        write_impact_vtk(result, target, frames=FRAMES, points=11)
    assert read_pvd(target / "axial-rigid.pvd") == before
    assert all(f.is_file() for _, f in before)
    assert len(frame_files(target)) == len(before)


def test_bad_arguments(run_scene, tmp_path):
    result = run_scene(*AXIAL)
    (tmp_path / "file").write_text("x")
    with pytest.raises(ValueError, match="--vtk"):
        write_impact_vtk(result, tmp_path / "file")
    with pytest.raises(ValueError, match="--vtk"):
        write_impact_vtk(result, tmp_path / "missing" / "deeper")
    with pytest.raises(ValueError, match="frames"):
        write_impact_vtk(result, tmp_path / "a", frames=1)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


@pytest.mark.parametrize("family, count, length, source", [
    ("bar-free-free", 5, 1.5, "analytic"),
    ("beam-cantilever", 6, 0.25, "analytic"),
    ("beam-pinned-free", 4, 0.25, "fe"),
])
def test_mode_shapes_vtu(tmp_path, family, count, length, source):
    pv = pytest.importorskip("pyvista", reason="needs pyvista (VTK): the test or render extra")
    modes = (modal.analytic_modes(family, count, length) if source == "analytic"
             else modal.fe_modes(family, count, length))
    path = write_modes_vtu(modes, tmp_path / "modes.vtu", points=64)
    mesh, grid = meshio.read(path), pv.read(path)
    scale = 0.1 * length
    assert mesh.field_data["scale"][0] == pytest.approx(scale)
    assert grid.n_points == 64 and grid.n_cells == 63
    x = mesh.points[:, 0]
    np.testing.assert_allclose(x, np.linspace(0, length, 64))
    axis = 0 if modes.kind == "axial" else 1
    phi, dphi = modes.shape(x), modes.shape(x, 1)
    for i in range(count):
        for data in (mesh.point_data, grid.point_data):
            disp = data[f"displacement_mode_{i + 1}"]
            assert disp.shape == (64, 3)
            np.testing.assert_allclose(disp[:, axis], scale * phi[i], rtol=1e-12, atol=1e-15)
            np.testing.assert_array_equal(np.delete(disp, axis, axis=1), 0.0)
        derivative = "strain" if axis == 0 else "slope"
        np.testing.assert_allclose(mesh.point_data[f"{derivative}_mode_{i + 1}"], dphi[i], rtol=1e-12)
    if axis == 1:
        np.testing.assert_allclose(mesh.point_data["curvature_mode_1"], modes.shape(x, 2)[0], rtol=1e-12)


def _image_is_drawn(path):
    from matplotlib.image import imread
    assert path.stat().st_size > 5_000
    image = imread(path)[..., :3]
    colours = np.unique((image.reshape(-1, 3) * 255).astype(int), axis=0)
    assert len(colours) > 20


def test_renders(run_scene, tmp_path):
    pytest.importorskip("pyvista", reason="needs pyvista (VTK): the test or render extra")
    from fem_impact.compare.export.render import key_frames, render_frames_png, render_modes_png
    out = render_modes_png(modal.analytic_modes("beam-free-free", 6, 0.25), tmp_path / "modes.png")
    _image_is_drawn(out)
    result = run_scene(*FREE_BEAM)
    _image_is_drawn(render_frames_png(result, tmp_path / "frames.png"))
    pvd = write_impact_vtk(result, tmp_path / "vtk", frames=FRAMES, points=POINTS)
    _image_is_drawn(render_frames_png(pvd, tmp_path / "two.png", frame_indices=[0, -1]))
    import pyvista as pv
    reader = pv.get_reader(str(pvd))
    grids = []
    for k in range(reader.number_time_points):
        reader.set_active_time_point(k)
        grids.append(reader.read()[0])
    keys = key_frames(grids)
    assert list(keys) == ["before contact", "peak force", "separation", "end"]
    assert keys["before contact"] < keys["peak force"] < keys["separation"] <= keys["end"]
    assert grids[keys["separation"]].field_data["time"][0] == result.contacts["impact"]["intervals"][-1][1]
    with pytest.raises(ValueError, match="frame_indices"):
        render_frames_png(pvd, tmp_path / "bad.png", frame_indices=[len(grids)])


def _cli(*args):
    return subprocess.run(CLI + list(args), capture_output=True, text=True, timeout=300)


def test_cli_vtk(tmp_path):
    out = _cli("run", "axial-rigid", "--set", "bodies.rod.modes.count=6", "--vtk", str(tmp_path / "vtk"))
    assert out.returncode == 0, out.stderr
    pvd = list((tmp_path / "vtk").glob("*.pvd"))
    assert [p.name for p in pvd] == ["axial-rigid.pvd"]
    assert len(read_pvd(pvd[0])) >= 100
    (tmp_path / "taken").write_text("keep")
    bad = _cli("run", "axial-rigid", "--set", "bodies.rod.modes.count=6", "--vtk", str(tmp_path / "taken"))
    assert bad.returncode == 2
    assert "--vtk" in bad.stderr and "not a directory" in bad.stderr and "Traceback" not in bad.stderr
    assert (tmp_path / "taken").read_text() == "keep"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["taken", "vtk"]
