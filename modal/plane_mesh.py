"""The meshes of plane-stress bodies: a generated rectangle, a meshio file, VTK cells.

A body lies in 0 ≤ x ≤ L with its mid-line on y = 0 (`modal.plane_stress`): `rectangle`
generates [0, L] × [−h/2, h/2] (or its upper half), `read_plane_mesh` reads triangles or
quads with meshio and shifts them so the area centroid is on y = 0, and `vertex_cells`
gives the corner nodes as linear cells for VTK output.
"""

from __future__ import annotations

import numpy as np
from skfem import Basis, BilinearForm, ElementQuad2, ElementTriP2, MeshQuad, MeshTri, asm

from fem_impact.modal.fe_mesh import _meshio_read, resolve_mesh_path

TOL = 1e-9   # relative to the body's length: coordinates that coincide


def rectangle(length: float, height: float, nx: int, ny: int, half: bool = False) -> MeshQuad:
    """nx × ny equal quads on [0, L] × [−h/2, h/2] (m), or on the half [0, L] × [0, h/2]."""
    if not (length > 0 and height > 0):
        raise ValueError(f"length and height must be positive (m), got {length!r}, {height!r}")
    for name, n in (("nx", nx), ("ny", ny)):
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"{name} must be a positive whole number of elements, got {n!r}")
    return MeshQuad.init_tensor(np.linspace(0.0, length, nx + 1),
                                np.linspace(0.0 if half else -0.5 * height, 0.5 * height, ny + 1))


def read_plane_mesh(mesh, length: float | None = None):
    """A 2D mesh of triangles or quads read with meshio (a path, or a file under `meshes/`),
    shifted in y so its area centroid is on y = 0. Raises ValueError naming the file."""
    path = resolve_mesh_path(mesh)
    data = _meshio_read(path)
    kinds = {b.type for b in data.cells} - {"vertex", "line"}
    if kinds not in ({"triangle"}, {"quad"}):
        raise ValueError(f"mesh {str(path)!r} has cells {', '.join(sorted(kinds)) or '(none)'}: "
                         "a plane-stress body needs a 2D mesh of only 'triangle' or only 'quad' cells")
    kind = kinds.pop()
    points = np.asarray(data.points, float)
    if points.shape[1] > 2 and np.abs(points[:, 2:]).max() > TOL * np.ptp(points[:, 0]):
        raise ValueError(f"mesh {str(path)!r} is not planar: its points have z ≠ 0")
    cells = np.concatenate([b.data for b in data.cells if b.type == kind]).T
    used = np.unique(cells)
    points, cells = points[used, :2], np.searchsorted(used, cells)
    cls = MeshTri if kind == "triangle" else MeshQuad
    if kind == "triangle":   # skfem wants counter-clockwise triangles
        a, b, c = (points[cells[i]] for i in range(3))
        u, v = b - a, c - a
        cw = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0] < 0
        cells[1:, cw] = cells[[2, 1]][:, cw]
    out = cls(points.T.copy(), cells.astype(np.int64))
    x = out.p[0]
    if length is not None and (abs(x.min()) > TOL * length or abs(x.max() - length) > TOL * length):
        raise ValueError(f"mesh {str(path)!r} spans x = {x.min():g}..{x.max():g} m but the body "
                         f"length is {length:g} m: mesh the body on 0 <= x <= length")
    area_basis = Basis(out, ElementTriP2() if kind == "triangle" else ElementQuad2())
    ones = area_basis.zeros() + 1.0
    area = float(ones @ _scalar_mass(area_basis) @ ones)
    centroid = float(area_basis.doflocs[1] @ _scalar_mass(area_basis) @ ones) / area
    return out.translated((0.0, -centroid))


def _scalar_mass(basis):
    return asm(BilinearForm(lambda u, v, w: u * v), basis)


def vertex_cells(body):
    """Of a `modal.plane_stress.PlaneStressBody`: (vertices (2, nv) m, meshio cell type,
    cells (ncell, 3|4), x dofs, y dofs and the sign of u_y at the vertices): the mesh's
    corner nodes as linear cells, for VTK output.
    A mirrored body is shown whole: its half and the mirror image (y → −y, u_y → −u_y)."""
    kind = "quad" if isinstance(body.mesh, MeshQuad) else "triangle"
    p, cells = body.mesh.p, body.mesh.t.T.astype(np.int64)
    ix, iy = body.basis.nodal_dofs
    sign = np.ones(p.shape[1])
    if body.mirrored:
        nv = p.shape[1]
        p = np.hstack([p, p * np.array([[1.0], [-1.0]])])
        cells = np.vstack([cells, cells[:, ::-1] + nv])      # mirrored cells keep their turn
        ix, iy, sign = np.concatenate([ix, ix]), np.concatenate([iy, iy]), np.concatenate([sign, -sign])
    return p, kind, cells, ix, iy, sign
