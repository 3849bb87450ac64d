"""VTK of plane-stress bodies: mode shapes and impact frames as the mesh's cells."""

from __future__ import annotations

import meshio
import numpy as np
import pytest

import fem_impact
from fem_impact.compare.export.vtk import read_pvd, write_impact_vtk, write_plane_modes_vtu
from fem_impact.modal import plane_stress as ps

PLANE = ['bodies.rod.theory="plane-stress"', "bodies.rod.height=0.02", "bodies.rod.modes.count=8",
         "bodies.rod.modes.elements=[30, 2]"]


def test_mode_shapes_as_quads(tmp_path):
    body = ps.assemble(ps.rectangle(1.0, 0.05, 10, 2), 7800.0, 0.01, 2e11, 0.3)
    modes = ps.frame_modes(body, 3, "free-free")
    path = write_plane_modes_vtu(modes, tmp_path / "modes.vtu", scale=0.1)
    mesh = meshio.read(path)
    assert [b.type for b in mesh.cells] == ["quad"] and len(mesh.cells[0].data) == 20
    k = int(np.argmin(np.hypot(mesh.points[:, 0] - 1.0, mesh.points[:, 1] - 0.025)))
    loc = ps.nearest_location(body, (1.0, 0.025))
    assert np.allclose(mesh.point_data["displacement_mode_2"][k, :2], 0.1 * modes.shape(loc)[:, 1])


@pytest.mark.timeout(60)
def test_impact_frames_hold_the_rod_as_cells(tmp_path):
    result = fem_impact.simulate(fem_impact.load_scene("axial-free", PLANE))
    pvd = write_impact_vtk(result, tmp_path / "out", frames=3)
    files = [f for _, f in read_pvd(pvd)]
    first, last = meshio.read(files[0]), meshio.read(files[-1])
    types = {b.type: len(b.data) for b in first.cells}
    assert types == {"vertex": 1, "quad": 60}
    assert np.abs(first.point_data["displacement"]).max() == 0.0
    rod = first.point_data["body_id"] == 1
    # after the impact the rod has moved forward by about its rigid-equivalent distance
    moved = last.point_data["displacement"][rod, 0]
    assert moved.min() > 0.0 and "axial_strain" not in last.point_data      # no 1D body here
