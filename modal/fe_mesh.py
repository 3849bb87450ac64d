"""One-dimensional line meshes for the FE mode sets: generated or read from files.

A body of length L is meshed on 0 <= x <= L (m), x = 0 being the clamp/pin end (or the
struck end of a free body), as in `modal.modeset`.

* `uniform_line(length, elements)`: equal elements.
* `graded_line(length, elements, toward, ratio, width)`: elements shrink toward a point
  (e.g. the contact point), which is made a node.
* `read_line_mesh(mesh, length)`: a file read with meshio (a path, or the name of a file
  under the project's `meshes/` folder, extension optional).
* `write_line_mesh(mesh, path)`: writes with meshio and 3-D points (skfem's `Mesh.save`
  writes 1-component points that VTK readers reject; docs/model.md §5).
"""

from __future__ import annotations

import contextlib
import io
from importlib import resources
from pathlib import Path

import numpy as np
from skfem import MeshLine

MESH_DIR = Path(str(resources.files("fem_impact.meshes")))
MESH_SUFFIXES = (".vtk", ".vtu", ".msh", ".xdmf")
_TOL = 1e-9  # relative tolerance on coordinates (of the body length)


def _check_elements(elements) -> int:
    if isinstance(elements, bool) or not isinstance(elements, (int, np.integer)) or elements < 1:
        raise ValueError(f"elements must be a positive integer (number of line elements), "
                         f"got {elements!r}")
    return int(elements)


def _check_length(length) -> float:
    if isinstance(length, bool) or not np.isscalar(length) or not float(length) > 0:
        raise ValueError(f"length must be a positive number (m), got {length!r}")
    return float(length)


def uniform_line(length: float, elements: int) -> MeshLine:
    """`elements` equal line elements on [0, length]."""
    return MeshLine(np.linspace(0.0, _check_length(length), _check_elements(elements) + 1))


def graded_line(length: float, elements: int, toward: float,
                ratio: float = 3.0, width: float | None = None) -> MeshLine:
    """`elements` line elements on [0, length], refined toward x = `toward` (m).

    Element size follows h(x) ∝ 1 / (1 + (ratio − 1) e^(−|x − toward| / width)): elements
    near `toward` are about `ratio` times smaller than those far away. `width` (m) defaults
    to length/8. Both sides are stretched linearly so that the node nearest `toward` lands
    on it: the point is a node.
    """
    length = _check_length(length)
    elements = _check_elements(elements)
    if not 0.0 <= toward <= length:
        raise ValueError(f"toward must lie on the body, 0 <= toward <= {length} m, got {toward}")
    if not ratio >= 1.0:
        raise ValueError(f"ratio must be >= 1 (smallest to largest element), got {ratio}")
    width = length / 8.0 if width is None else float(width)
    if not width > 0:
        raise ValueError(f"width must be positive (m), got {width}")
    fine = np.linspace(0.0, length, 64 * elements + 1)
    density = 1.0 + (ratio - 1.0) * np.exp(-np.abs(fine - toward) / width)
    cumulative = np.concatenate(
        ([0.0], np.cumsum(0.5 * (density[1:] + density[:-1]) * np.diff(fine))))
    nodes = np.interp(np.linspace(0.0, cumulative[-1], elements + 1), cumulative, fine)
    nodes[0], nodes[-1] = 0.0, length
    k = int(np.argmin(np.abs(nodes - toward)))
    if 0 < k < elements:  # stretch each side linearly so that node k sits on `toward`
        a, b = nodes[:k + 1].copy(), nodes[k:].copy()
        nodes[:k + 1] = a * (toward / a[-1])
        nodes[k:] = toward + (b - b[0]) * ((length - toward) / (length - b[0]))
    return MeshLine(nodes)


def resolve_mesh_path(mesh) -> Path:
    """The file for `mesh`: an existing path, or a name of a file under `meshes/`."""
    path = Path(mesh)
    if path.is_file():
        return path
    candidates = [MESH_DIR / path] + [MESH_DIR / (path.name + s) for s in MESH_SUFFIXES]
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    shipped = sorted(p.stem for p in MESH_DIR.glob("*") if p.suffix in MESH_SUFFIXES)
    raise ValueError(f"mesh {str(mesh)!r} is neither a file nor a mesh under {MESH_DIR}: "
                     f"give a path or one of {', '.join(shipped) or '(none shipped)'}")


def _meshio_read(path: Path):
    """meshio.read, with what meshio prints captured and its exit(1) caught.

    For a file no reader accepts, meshio 5.3 prints each reader's error to stdout, the
    verdict to stderr, and calls sys.exit(1); here both become a ValueError naming the
    file (stdout may be a JSON document being written).
    """
    import meshio

    said = io.StringIO()
    try:
        with contextlib.redirect_stdout(said), contextlib.redirect_stderr(said):
            return meshio.read(path)
    except (Exception, SystemExit) as exc:  # meshio raises many types for unreadable files
        detail = " ".join(said.getvalue().split()) or str(exc) or type(exc).__name__
        raise ValueError(f"mesh {str(path)!r} could not be read by meshio ({detail[:200]}); "
                         "give a complete 1D line mesh file (.vtk, .vtu, .msh, .xdmf)") from None


def read_line_mesh(mesh, length: float | None = None) -> MeshLine:
    """Read a 1-D line mesh along x with meshio; check it spans [0, length] as a chain.

    Accepts files whose cells are only 'line' (plus optional 'vertex') cells and whose
    points have y = z = 0. Raises ValueError naming `mesh` otherwise.
    """
    path = resolve_mesh_path(mesh)
    data = _meshio_read(path)
    kinds = sorted({block.type for block in data.cells})
    other = [k for k in kinds if k not in ("line", "vertex")]
    if other or "line" not in kinds:
        raise ValueError(f"mesh {str(path)!r} is not a 1D line mesh: it has cells "
                         f"{', '.join(kinds) or '(none)'}; give a file of 'line' cells only")
    points = np.asarray(data.points, dtype=float)
    x = points[:, 0]
    span = max(np.ptp(x), np.finfo(float).tiny)
    if points.shape[1] > 1 and np.abs(points[:, 1:]).max() > _TOL * span:
        raise ValueError(f"mesh {str(path)!r} is not a 1D line mesh along x: its points have "
                         f"nonzero y/z coordinates; lay the body along the x axis")
    lines = np.concatenate([b.data for b in data.cells if b.type == "line"]).T
    if lines.size and (lines.min() < 0 or lines.max() >= len(x)):
        named = int(lines.min() if lines.min() < 0 else lines.max())
        raise ValueError(f"mesh {str(path)!r} has line cells naming point {named} of {len(x)} "
                         f"points (0..{len(x) - 1}); the file is damaged or not a mesh of its own "
                         "points: write it again")
    order = np.argsort(x)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    used = np.unique(lines)
    ends = np.sort(rank[lines], axis=0)
    chain = (len(used) == len(x) and lines.shape[1] == len(x) - 1
             and np.array_equal(np.sort(ends[0]), np.arange(len(x) - 1))
             and np.all(ends[1] == ends[0] + 1))
    if not chain:
        raise ValueError(f"mesh {str(path)!r} is not a single chain of line elements "
                         f"(gaps, overlaps or unused points); give a 1D line mesh of [0, L]")
    if np.any(np.diff(np.sort(x)) <= _TOL * span):
        raise ValueError(f"mesh {str(path)!r} has coincident points")
    if length is not None:
        length = _check_length(length)
        if abs(x.min()) > _TOL * length or abs(x.max() - length) > _TOL * length:
            raise ValueError(f"mesh {str(path)!r} spans {x.min():g}..{x.max():g} m but the body "
                             f"length is {length:g} m: mesh the body on 0 <= x <= length")
    return MeshLine(np.sort(x))


def write_line_mesh(mesh: MeshLine, path) -> Path:
    """Write a skfem line mesh with meshio, points padded to 3-D (VTK readers need that)."""
    import meshio

    path = Path(path)
    points = np.zeros((mesh.p.shape[1], 3))
    points[:, 0] = mesh.p[0]
    meshio.write(path, meshio.Mesh(points, [("line", mesh.t.T.astype(np.int64))]))
    return path
