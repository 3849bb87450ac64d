"""VTK export of mode shapes and impacts: `.vtu` files written with meshio, a `.pvd` collection.

Layout written by `write_impact_vtk(result, DIR)` (scene name `S`, sanitised):

    DIR/S.pvd                       ParaView collection: one DataSet per frame, its time (s)
    DIR/S.frames-ID/frame_0000.vtu  one unstructured grid per frame, all bodies together

The frame folder gets a fresh ID on every export: replacing S.pvd (one atomic rename) then
switches from the old frames to the new ones, and the old folder is removed afterwards, so
S.pvd never points at frames of another export, whenever a write stops.

A plane-stress body (docs/plane-stress.md) is its mesh instead: quad or triangle cells
through the corner nodes, strain-like arrays NaN on it; `write_plane_modes_vtu` writes its
mode shapes the same way.

Every frame holds each flexible body as a polyline of line cells through `points` material
points x = 0..L and each rigid body as one vertex cell at its centre of mass, in global
coordinates (m, z = 0). Point data (SI units):

    displacement          (n, 3) m    current position − position at t = 0 of the same
                                      material point (rigid motion + elastic deformation)
    elastic_displacement  (n, 3) m    the elastic part alone, A(θ)·u(x), in global axes
    velocity              (n, 3) m/s  absolute velocity of the material point
    axial_strain, axial_stress (Pa = E·u')          if a body has axial modes
    curvature (1/m), bending_moment (N·m = EI·w'')  if a body has bending modes
    material_coordinate   m           x along the body (0 for a rigid body)
    body_id               int         index of the body in the scene (also as cell data)

Strain-like arrays are NaN on rigid bodies (not defined there). Field data of every frame:
`time` (s), `contact_force` (N, one entry per contact in scene order), and one array per
body `body:NAME` = [body_id] and per contact `contact:NAME` = [its index in contact_force].
meshio 5.3 reads field data but does not write it, so it is added to the XML here.
"""

from __future__ import annotations

import os
import re
import secrets
import shutil
from pathlib import Path
from xml.etree import ElementTree as ET
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np

from fem_impact.outputs.atomic import atomic_path, check_output_dir, check_output_file, temp_dir_beside
from fem_impact.model.bodies import FlexibleModel, rotation
from fem_impact.outputs.stop_signals import stop_signals_raise
from fem_impact.contact.hertz import hertz_force
from fem_impact.errors import SceneError
from fem_impact.model.plane_stress import PlaneStressModel
from fem_impact.results.history import body_field, sample_times


# ----------------------------------------------------------------------------- helpers
def _validate_count(name, value, minimum):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _vec3(a2):
    """(n, 2) -> (n, 3) with z = 0."""
    a2 = np.atleast_2d(np.asarray(a2, float))
    return np.column_stack([a2, np.zeros(len(a2))])


def _field_data_xml(field_data):
    arrays = []
    for name, values in field_data.items():
        values = np.atleast_1d(np.asarray(values))
        kind = "Int32" if np.issubdtype(values.dtype, np.integer) else "Float64"
        text = " ".join(str(int(v)) if kind == "Int32" else repr(float(v)) for v in values)
        arrays.append(f'<DataArray type="{kind}" Name={quoteattr(str(name))} '
                      f'NumberOfTuples="{len(values)}" format="ascii">{text}</DataArray>')
    return "<FieldData>" + "".join(arrays) + "</FieldData>"


def _write_vtu(path, mesh, field_data=None):
    """meshio's VTU writer, plus a <FieldData> block (meshio does not write field data)."""
    meshio.write(str(path), mesh, file_format="vtu")
    if field_data:
        text = Path(path).read_text(encoding="utf-8")
        marker = "<UnstructuredGrid>"
        if marker not in text:
            raise RuntimeError(f"unexpected VTU layout from meshio in {path}")
        text = text.replace(marker, marker + _field_data_xml(field_data), 1)
        Path(path).write_text(text, encoding="utf-8")


def _line_cells(offset, count):
    j = np.arange(offset, offset + count - 1)
    return np.column_stack([j, j + 1])


# ----------------------------------------------------------------------------- mode shapes
def mode_arrays(modes, x, scale):
    """Point data of `write_modes_vtu` for material points x (m): dict name -> array."""
    axial = modes.kind == "axial"
    phi, dphi = modes.shape(x, 0), modes.shape(x, 1)
    data = {}
    for i in range(modes.count):
        vec = np.zeros((len(x), 3))
        vec[:, 0 if axial else 1] = scale * phi[i]
        data[f"displacement_mode_{i + 1}"] = vec
        data[f"shape_mode_{i + 1}"] = phi[i].copy()
        if axial:
            data[f"strain_mode_{i + 1}"] = dphi[i].copy()
    if not axial:
        ddphi = modes.shape(x, 2)
        for i in range(modes.count):
            data[f"slope_mode_{i + 1}"] = dphi[i].copy()
            data[f"curvature_mode_{i + 1}"] = ddphi[i].copy()
    if getattr(modes, "rotation", None) is not None:      # Timoshenko: ψ, its gradient, shear
        psi, dpsi = modes.section_rotation(x, 0), modes.section_rotation(x, 1)
        for i in range(modes.count):
            data[f"section_rotation_mode_{i + 1}"] = psi[i].copy()
            data[f"bending_curvature_mode_{i + 1}"] = dpsi[i].copy()
            data[f"shear_strain_mode_{i + 1}"] = dphi[i] - psi[i]
    return data


def default_mode_scale(modes) -> float:
    """Displayed modal amplitude of `write_modes_vtu`: 0.1·L (m) per unit of φ."""
    return 0.1 * modes.length


def write_modes_vtu(modes, path, points=201, scale=None) -> Path:
    """Write the mode shapes of a ModeSet (analytic or FE) as one .vtu file.

    The body is a polyline of `points` material points x = 0..L on the global x axis
    (z = 0). Point data per mode i = 1..count:

      displacement_mode_i  3-vector, m: scale·φ_i(x), along x for axial (bar) modes and
                           along y for bending (beam) modes. `scale` (m) is the modal
                           coordinate displayed, q_i = scale; default 0.1·L, so with
                           the unit-modal-mass normalisation ((1/L)∫φ² = 1, |φ| ≤ ~2) the
                           largest displacement is ~0.1–0.2 L: "warp by vector" at
                           factor 1 shows the shape.
      shape_mode_i         φ_i(x), dimensionless, unscaled
      strain_mode_i        φ_i'(x) in 1/m (axial modes)
      slope_mode_i, curvature_mode_i   φ_i' (1/m) and φ_i'' (1/m²) (bending modes)

    Field data: `scale` (m), `wavenumbers` (β_i), `length` (m). Written atomically
    (temporary file + rename). Returns the path.
    """
    points = _validate_count("points", points, 2)
    scale = default_mode_scale(modes) if scale is None else float(scale)
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"path: {str(path)!r} is a directory; give a .vtu file name")
    if not path.parent.is_dir():
        raise ValueError(f"path: the directory {str(path.parent)!r} does not exist")
    x = np.linspace(0.0, modes.length, points)
    mesh = meshio.Mesh(_vec3(np.column_stack([x, np.zeros_like(x)])),
                       [("line", _line_cells(0, points))],
                       point_data=mode_arrays(modes, x, scale))
    field = {"scale": [scale], "wavenumbers": np.asarray(modes.wavenumbers, float),
             "length": [modes.length]}
    with atomic_path(path) as tmp:
        _write_vtu(tmp, mesh, field)
    return path


def write_plane_modes_vtu(modes, path, scale=None) -> Path:
    """Write the modes of a plane-stress body (`modal.plane_stress.PlaneStressModes`) as one
    .vtu file of its mesh's cells (quads or triangles through the corner nodes, in the
    frame's axes, z = 0). Point data per mode i: `displacement_mode_i` (m, scale·S_i; `scale`
    default 0.1·L as for the 1D modes). Field data: `scale` (m), `frequencies_rad_s`,
    `length` (m). Written atomically."""
    from fem_impact.modal.plane_stress import vertex_cells
    body = modes.body
    scale = 0.1 * body.length if scale is None else float(scale)
    path = Path(path)
    if path.is_dir() or not path.parent.is_dir():
        raise ValueError(f"path: {str(path)!r} is a directory or its directory does not exist; "
                         "give a .vtu file name in an existing directory")
    p, kind, cells, ix, iy, sign = vertex_cells(body)
    data = {f"displacement_mode_{i + 1}": _vec3(scale * np.column_stack([modes.phi[ix, i], sign * modes.phi[iy, i]]))
            for i in range(modes.count)}
    mesh = meshio.Mesh(_vec3(p.T), [(kind, cells)], point_data=data)
    with atomic_path(path) as tmp:
        _write_vtu(tmp, mesh, {"scale": [scale], "frequencies_rad_s": modes.omega,
                               "length": [body.length]})
    return path


# ----------------------------------------------------------------------------- impact frames
def _plane_points(result, i, y, y0):
    """Like `_body_points` for a plane-stress body, at its mesh's corner nodes; plus its
    cells (type, (ncell, 3|4) local indices) and the material x of the nodes."""
    from fem_impact.modal.plane_stress import vertex_cells
    system = result.system
    model = system.models[i]
    p, kind, cells, ix, iy, sign = vertex_cells(model.fe.body)

    def state(y):
        q, qd = system.full(y)
        qs, qds = system.block(i, q), system.block(i, qd)
        phi = model.fe.phi
        u = np.vstack([phi[ix] @ qs[3:], sign * (phi[iy] @ qs[3:])])
        du = np.vstack([phi[ix] @ qds[3:], sign * (phi[iy] @ qds[3:])])
        A = rotation(qs[2])
        local = p + u
        turn = np.array([[0.0, -1.0], [1.0, 0.0]])
        pos = qs[:2, None] + A @ local
        vel = qds[:2, None] + qds[2] * (A @ (turn @ local)) + A @ du
        return pos.T, (A @ u).T, vel.T

    pos, elastic, vel = state(y)
    return pos, pos - state(y0)[0], elastic, vel, (kind, cells), p[0]
def _body_points(result, i, y, y0, x):
    """Positions, displacement, elastic displacement, velocity, strain, curvature of body i."""
    system = result.system
    name, model = system.names[i], system.models[i]
    pos, vel, strain, curv = body_field(result, name, y, x)
    pos0 = body_field(result, name, y0, x)[0]
    elastic = np.zeros_like(pos)
    if isinstance(model, FlexibleModel):
        qs = system.block(i, system.full(y)[0])
        rigid = qs[:2, None] + rotation(qs[2]) @ np.vstack([x, np.zeros_like(x)])
        elastic = pos - rigid.T
    return pos, pos - pos0, elastic, vel, strain, curv


def frame_meshes(result, times, points=101):
    """(meshio.Mesh, field data) per time in `times` (s); see the module docstring."""
    system = result.system
    bodies = system.scene.bodies
    flexible = [isinstance(m, FlexibleModel) for m in system.models]
    kinds = {k for m, f in zip(system.models, flexible) if f for k in m.kinds}
    y0 = result.trajectory.states[0]
    states = result.trajectory.sample(np.asarray(times, float))
    base_fields = {f"body:{n}": [i] for i, n in enumerate(system.names)}
    base_fields.update({f"contact:{c.name}": [k] for k, c in enumerate(system.contacts)})
    out = []
    for t, y in zip(times, states):
        cols = {k: [] for k in ("points", "displacement", "elastic_displacement", "velocity",
                                "axial_strain", "axial_stress", "curvature", "bending_moment",
                                "material_coordinate", "body_id")}
        cells, cell_ids, offset = [], [], 0
        for i, name in enumerate(system.names):
            body = bodies[name]
            plane = isinstance(system.models[i], PlaneStressModel)
            x = np.linspace(0.0, body.length, points) if flexible[i] else np.zeros(1)
            if plane:       # the mesh's cells; no 1D strain or curvature (NaN there)
                pos, disp, elastic, vel, (kind, local_cells), x = _plane_points(result, i, y, y0)
                strain = curv = np.full(len(pos), np.nan)
            else:
                pos, disp, elastic, vel, strain, curv = _body_points(result, i, y, y0, x)
            n = len(pos)
            for key, value in (("points", pos), ("displacement", disp),
                               ("elastic_displacement", elastic), ("velocity", vel)):
                cols[key].append(_vec3(value))
            if plane:
                for key, value in (("axial_strain", strain), ("axial_stress", strain),
                                   ("curvature", curv), ("bending_moment", curv)):
                    cols[key].append(value)
                cells.append((kind, local_cells + offset))
            elif flexible[i]:
                ei = body.youngs_modulus * (body.second_moment_of_area or 0.0)
                cols["axial_strain"].append(strain)
                cols["axial_stress"].append(body.youngs_modulus * strain)
                cols["curvature"].append(curv)
                cols["bending_moment"].append(ei * curv)
                cells.append(("line", _line_cells(offset, n)))
            else:
                for key in ("axial_strain", "axial_stress", "curvature", "bending_moment"):
                    cols[key].append(np.full(n, np.nan))
                cells.append(("vertex", np.array([[offset]])))
            cols["material_coordinate"].append(x)
            cols["body_id"].append(np.full(n, i, dtype=np.int32))
            cell_ids.append(np.full(len(cells[-1][1]), i, dtype=np.int32))
            offset += n
        point_data = {k: np.concatenate(v) for k, v in cols.items() if k != "points"}
        if "axial" not in kinds:
            del point_data["axial_strain"], point_data["axial_stress"]
        if "bending" not in kinds:
            del point_data["curvature"], point_data["bending_moment"]
        mesh = meshio.Mesh(np.concatenate(cols["points"]), cells, point_data=point_data,
                           cell_data={"body_id": cell_ids})
        q = system.full(y)[0]
        forces = [float(hertz_force(c.indentation(system.models, q), c.stiffness))
                  for c in system.contacts]
        out.append((mesh, {"time": [float(t)], "contact_force": forces, **base_fields}))
    return out


def _pvd_xml(entries):
    rows = "".join(f'    <DataSet timestep="{t!r}" group="" part="0" file={quoteattr(f)}/>\n'
                   for t, f in entries)
    return ('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" '
            'byte_order="LittleEndian">\n  <Collection>\n' + rows + "  </Collection>\n</VTKFile>\n")


def _frame_folders(pvd: Path) -> set:
    """Names of the folders directly beside `pvd` that its DataSets point into."""
    if not pvd.is_file():
        return set()
    try:
        files = [f for _, f in read_pvd(pvd)]
    except (OSError, ValueError, KeyError, ET.ParseError):   # damaged: leave its files alone
        return set()
    return {f.parent.name for f in files if f.parent.parent == pvd.parent}


def _swap_into(tmp: Path, directory: Path, stem: str, folder: str):
    """Move the new frame folder, then switch stem.pvd to it in one rename; then remove
    the frame folders the previous stem.pvd pointed to."""
    pvd = directory / f"{stem}.pvd"
    previous = _frame_folders(pvd) - {folder}
    os.rename(tmp / folder, directory / folder)
    try:
        os.replace(tmp / f"{stem}.pvd", pvd)
    except BaseException:
        shutil.rmtree(directory / folder, ignore_errors=True)
        raise
    for name in previous:
        shutil.rmtree(directory / name, ignore_errors=True)


def write_impact_vtk(result, directory, frames=100, points=101) -> Path:
    """Write an impact as VTK frames plus a .pvd collection; returns the .pvd path.

    Frames are `frames` instants uniform over the run plus the contact start/end instants
    (`fem_impact.results.history.sample_times`), so there may be a few more than `frames`.
    `points`: material points per flexible body. Layout and arrays: module docstring.

    Atomic: everything is written into a temporary directory next to `directory` and
    renamed into place at the end; on failure nothing is left behind (also on SIGTERM or
    SIGHUP, which raise SystemExit meanwhile; a failed write, e.g. a full disk, raises
    SceneError naming `--vtk`). An existing
    directory is kept: the new frame folder is moved in, the scene's `.pvd` replaced in one
    rename, and the frame folder of the previous `.pvd` removed (module docstring). A
    target that is a file, has no parent directory or is not writable raises SceneError
    (a ValueError) naming `--vtk`.
    """
    frames = _validate_count("frames", frames, 2)
    points = _validate_count("points", points, 2)
    directory = check_output_dir(directory, "--vtk")     # a link to a folder: that folder
    stem = re.sub(r"[^A-Za-z0-9_.-]+", "_", result.system.scene.name).strip("._") or "impact"
    if os.path.lexists(directory / f"{stem}.pvd"):
        check_output_file(directory / f"{stem}.pvd", "--vtk")
    times = sample_times(result, frames)
    try:
        tmp = temp_dir_beside(directory, f".{directory.name}.", ".tmp")
    except OSError as exc:
        raise SceneError("--vtk", f"cannot write next to {str(directory)!r}: {exc}") from None
    folder = f"{stem}.frames-{secrets.token_hex(4)}"
    try:
        with stop_signals_raise():
            (tmp / folder).mkdir()
            entries = []
            for k, (mesh, field) in enumerate(frame_meshes(result, times, points)):
                name = f"{folder}/frame_{k:04d}.vtu"
                _write_vtu(tmp / name, mesh, field)
                entries.append((float(times[k]), name))
            (tmp / f"{stem}.pvd").write_text(_pvd_xml(entries), encoding="utf-8")
            if not directory.exists():
                os.rename(tmp, directory)
                return directory / f"{stem}.pvd"
            _swap_into(tmp, directory, stem, folder)
    except OSError as exc:              # a full disk, a quota, a vanished directory
        shutil.rmtree(tmp, ignore_errors=True)
        raise SceneError("--vtk", f"could not write the VTK files next to {str(directory)!r}: "
                         f"{exc.strerror or exc}; nothing was written (free some space or give "
                         "another directory)") from None
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    shutil.rmtree(tmp, ignore_errors=True)
    return directory / f"{stem}.pvd"


def read_pvd(path):
    """[(time s, absolute .vtu path)] of a .pvd collection, in file order."""
    path = Path(path)
    root = ET.parse(path).getroot()
    return [(float(d.attrib.get("timestep", 0.0)), path.parent / d.attrib["file"])
            for d in root.iter("DataSet")]
