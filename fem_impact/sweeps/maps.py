"""Restitution maps of a stored sweep: DIR/map.csv (a regular grid) and DIR/map.png.

map.csv holds e on the grid with the grid itself in its first row and column, so that

    m = numpy.loadtxt("DIR/map.csv", delimiter=",", ndmin=2)
    e = RegularGridInterpolator((m[1:, 0], m[0, 1:]), m[1:, 1:])     # two varied paths
    e = RegularGridInterpolator((m[:, 0],), m[:, 1])                   # one varied path

gives e anywhere inside the grid (NaN where a point failed or is not computed yet).
A Latin-hypercube sample is no grid: it gets the plot (a scatter) but no map.csv.
"""

from __future__ import annotations

import io
from pathlib import Path

from fem_impact.outputs.atomic import atomic_path, write_text
from fem_impact.errors import SceneError
from fem_impact.outputs.history_files import require_matplotlib
from fem_impact.sweeps import store
from fem_impact.sweeps.table import typed_columns, varied_column
from fem_impact.sweeps.text import cell

MAP_CSV, MAP_PNG = store.MAP_CSV, store.MAP_PNG
UNITS = {"velocity": "m/s", "angular_velocity": "rad/s", "position": "m", "angle": "rad",
         "length": "m", "area": "m²", "mass": "kg", "density": "kg/m³", "youngs_modulus": "Pa",
         "second_moment_of_area": "m⁴", "moment_of_inertia": "kg·m²", "poisson_ratio": "–",
         "stiffness": "N/m^1.5", "radius": "m", "ground_youngs_modulus": "Pa",
         "ground_poisson_ratio": "–", "ground_point": "m", "gravity": "m/s²", "count": "modes",
         "elements": "elements", "damping_ratio": "–", "rtol": "–", "time_limit": "s",
         "max_step": "s"}
E_LABEL = "e (rigid-body-equivalent velocities, –)"


def axis_label(path: str) -> str:
    """`bodies.striker.velocity.0 (m/s)`: the path and the unit of its field."""
    keys = [k for k in path.split(".") if not k.isdigit()]
    unit = UNITS.get(keys[-1]) if keys else None
    return f"{path} ({unit})" if unit else path


def check_plottable(paths, option: str = "--plot"):
    """A sweep of `paths` can be drawn: one or two of them (a line or a heat map)."""
    if not 1 <= len(paths) <= 2:
        raise SceneError(option, f"draws one or two varied paths (a line or a heat map); "
                         f"this sweep varies {len(paths)}: {', '.join(paths)}")


def check_plan(plan, option: str = "--plot"):
    """`sweep --plot` of `plan` (grid.Plan) can be drawn: checked before a point runs, on
    the values as results.csv will read back."""
    check_plottable(plan.paths, option)
    columns = {p: varied_column([cell(point[j]) for point in plan.points])
               for j, p in enumerate(plan.paths)}
    _numeric(columns, plan.paths, option)


def _numeric(columns, paths, option: str):
    for path in paths:
        if not all(isinstance(v, (int, float)) for v in columns[path]):
            raise SceneError(option, f"{path} has values that are not numbers; a map needs "
                             "a numeric axis")


def load(folder) -> tuple[dict, dict]:
    """(sweep.toml, typed columns of results.csv) of a sweep folder; a damaged one is
    refused with the remedy of `fem-impact plot` (run the sweep again)."""
    folder = store.check_folder(folder, store.PLOT.option)
    meta = store.read_manifest(folder, store.PLOT)
    rows = store.read_rows(folder, meta["paths"], store.PLOT)
    if not rows:
        raise SceneError(str(folder), f"{store.RESULTS} holds no points yet")
    return meta, typed_columns(meta["paths"], rows)


def regular_grid(paths, columns):
    """(axes, e): the sorted distinct values of each path and e on their grid (NaN where
    a point failed or is missing)."""
    import numpy as np
    axes = [np.unique(np.asarray(columns[p], dtype=float)) for p in paths]
    e = np.full([len(a) for a in axes], np.nan)
    for j, status in enumerate(columns["status"]):
        if status == "ok":
            e[tuple(int(np.searchsorted(a, float(columns[p][j]))) for a, p in zip(axes, paths))] = \
                columns["e"][j]
    return axes, e


def map_csv_text(paths, axes, e) -> str:
    import numpy as np
    one = len(paths) == 1
    lines = ["# e on a regular grid (nan: no result at that point)",
             f"# first column: {axis_label(paths[0])}; " +
             ("second column: e" if one else f"first row: {axis_label(paths[1])}"),
             '# m = numpy.loadtxt("map.csv", delimiter=",", ndmin=2); '
             "e = scipy.interpolate.RegularGridInterpolator(" +
             ("(m[:, 0],), m[:, 1])" if one else "(m[1:, 0], m[0, 1:]), m[1:, 1:])")]
    matrix = np.column_stack([axes[0], e]) if one else \
        np.vstack([np.concatenate([[np.nan], axes[1]]), np.column_stack([axes[0], e])])
    buffer = io.StringIO()
    buffer.write("\n".join(lines) + "\n")
    for row in matrix:
        buffer.write(",".join(cell(float(v)) for v in row) + "\n")
    return buffer.getvalue()


DECADES = 2          # values over at least this many decades get a log axis
MAX_TICKS = 12       # up to this many values, one tick at each


def _log(meta, path, values) -> bool:
    """A log axis for logspace/geomspace values, or positive values spanning decades."""
    import numpy as np
    if meta.get("vary", {}).get(path, {}).get("spacing") in ("logspace", "geomspace"):
        return True
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    return values.size > 1 and values.min() > 0 and values.max() >= 10 ** DECADES * values.min()


def cell_edges(values, log: bool = False):
    """Edges of heat-map cells centred on the sorted grid `values`: midpoints between
    neighbours (geometric midpoints on a log axis), the outer cells as wide as their
    neighbour's half; a single value gets a cell of ±10 % (±0.5 decade on a log axis)."""
    import numpy as np
    v = np.asarray(values, dtype=float)
    v = np.log10(v) if log else v
    if v.size == 1:
        half = 0.5 if log else (0.1 * abs(v[0]) or 0.5)
        edges = np.array([v[0] - half, v[0] + half])
    else:
        mid = 0.5 * (v[1:] + v[:-1])
        edges = np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])
    return 10 ** edges if log else edges


def _axis(ax, which: str, values, log: bool):
    """Log scale where asked; a tick at each grid value when there are few of them."""
    import numpy as np
    from matplotlib.ticker import FixedFormatter, FixedLocator, NullLocator
    axis = ax.xaxis if which == "x" else ax.yaxis
    if log:
        (ax.set_xscale if which == "x" else ax.set_yscale)("log")
    values = np.unique(np.asarray(values, dtype=float))
    if 1 <= values.size <= MAX_TICKS:
        axis.set_major_locator(FixedLocator(values))
        axis.set_major_formatter(FixedFormatter([f"{v:g}" for v in values]))
        axis.set_minor_locator(NullLocator())


def figure(meta, columns, axes=None, e=None):
    """A matplotlib Figure: e against one path (a line), or a heat map over two."""
    import numpy as np
    from matplotlib.figure import Figure
    paths = meta["paths"]
    fig = Figure(figsize=(6.4, 4.4), layout="constrained")
    ax = fig.add_subplot()
    ok = np.array([s == "ok" for s in columns["status"]])
    values = [np.asarray(columns[p], dtype=float) for p in paths]
    e_all = np.array([np.nan if v is None else v for v in columns["e"]], dtype=float)
    logs = [_log(meta, p, v) for p, v in zip(paths, values)]
    if len(paths) == 1:
        order = np.argsort(values[0])
        x, y = values[0][order], np.where(ok, e_all, np.nan)[order]
        ax.plot(x, y, "o-", ms=3)
        ax.set_ylabel(E_LABEL)
    elif axes is not None:      # cells centred on the grid values, a tick at each value
        mesh = ax.pcolormesh(cell_edges(axes[1], logs[1]), cell_edges(axes[0], logs[0]), e,
                             shading="flat")
        fig.colorbar(mesh, ax=ax, label=E_LABEL)
        ax.set_ylabel(axis_label(paths[0]))
    else:
        points = ax.scatter(values[1][ok], values[0][ok], c=e_all[ok], s=14)
        fig.colorbar(points, ax=ax, label=E_LABEL)
        ax.set_ylabel(axis_label(paths[0]))
    ax.set_xlabel(axis_label(paths[-1]))
    grid = axes is not None or len(paths) == 1     # a sample's values are no grid to tick
    if grid:
        _axis(ax, "x", values[-1], logs[-1])
        if len(paths) == 2:
            _axis(ax, "y", values[0], logs[0])
    else:
        if logs[-1]:
            ax.set_xscale("log")
        if len(paths) == 2 and logs[0]:
            ax.set_yscale("log")
    failed = int((~ok).sum())
    ax.set_title(f"{meta.get('scene', '')}: e over {len(ok)} points"
                 + (f" ({failed} failed)" if failed else ""), fontsize=10)
    return fig


def write_maps(folder, option: str = "--plot") -> list[Path]:
    """DIR/map.csv (grids only) and DIR/map.png of a sweep folder; returns the files.
    option: how messages name what asked for them (`sweep --plot`, or the `plot` command)."""
    folder = Path(folder)
    meta, columns = load(folder)
    paths = meta["paths"]
    check_plottable(paths, option)
    _numeric(columns, paths, option)
    written = []
    axes = e = None
    if meta.get("kind") == "grid":
        axes, e = regular_grid(paths, columns)
        write_text(folder / MAP_CSV, map_csv_text(paths, axes, e), option)
        written.append(folder / MAP_CSV)
    require_matplotlib(option, note=" (map.csv is written)" if written else "")
    target = folder / MAP_PNG
    with atomic_path(target, option) as tmp:
        figure(meta, columns, axes, e).savefig(tmp, format="png", dpi=130)
    return written + [target]
