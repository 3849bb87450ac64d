"""The sweep's heat map: cells centred on the grid values, a tick at each value, a log
axis when the values span decades (fem_impact/sweeps/maps.py)."""

import numpy as np
import pytest

from fem_impact.sweeps import maps

pytest.importorskip("matplotlib")

V, K = "bodies.striker.velocity.0", "contacts.impact.stiffness"


def _sweep(velocities, stiffnesses):
    grid = [(v, k) for v in velocities for k in stiffnesses]
    columns = {V: [v for v, _ in grid], K: [k for _, k in grid], "status": ["ok"] * len(grid),
               "e": [0.5 + 0.01 * i for i in range(len(grid))]}
    meta = {"paths": [V, K], "scene": "axial-free", "kind": "grid", "vary": {}}
    return meta, columns


def _draw(velocities, stiffnesses):
    meta, columns = _sweep(velocities, stiffnesses)
    axes, e = maps.regular_grid(meta["paths"], columns)
    fig = maps.figure(meta, columns, axes, e)
    ax = fig.axes[0]
    fig.canvas.draw()
    return ax, ax.collections[0].get_coordinates()      # (rows + 1, columns + 1, 2) corners


def test_two_stiffnesses_get_two_cells_centred_on_them_with_their_ticks():
    ax, corners = _draw([1.0, 2.0, 3.0, 4.0], [3e9, 6.4875e9])
    x_edges, y_edges = corners[0, :, 0], corners[:, 0, 1]
    centres = 0.5 * (x_edges[1:] + x_edges[:-1])
    assert list(centres) == pytest.approx([3e9, 6.4875e9])             # not blocks beside the values
    assert x_edges[1] == pytest.approx(0.5 * (3e9 + 6.4875e9))   # the edge between them
    assert list(0.5 * (y_edges[1:] + y_edges[:-1])) == pytest.approx([1, 2, 3, 4])
    assert list(ax.get_xticks()) == pytest.approx([3e9, 6.4875e9])
    assert [t.get_text() for t in ax.get_xticklabels()] == ["3e+09", "6.4875e+09"]
    assert list(ax.get_yticks()) == pytest.approx([1, 2, 3, 4])
    assert ax.get_xscale() == "linear"                           # a factor 2: no decades


def test_values_over_decades_get_a_log_axis_and_geometric_cell_edges():
    ax, corners = _draw([1.0, 2.0], [1e8, 1e9, 1e10])
    assert ax.get_xscale() == "log" and ax.get_yscale() == "linear"
    assert list(corners[0, :, 0]) == pytest.approx([10 ** 7.5, 10 ** 8.5, 10 ** 9.5, 10 ** 10.5])


def test_cell_edges_of_one_value_and_of_uneven_values():
    assert list(maps.cell_edges([2.0])) == pytest.approx([1.8, 2.2])
    assert list(maps.cell_edges([0.0, 1.0, 3.0])) == pytest.approx([-0.5, 0.5, 2.0, 4.0])
    assert list(maps.cell_edges([1.0, 100.0], log=True)) == pytest.approx([0.1, 10.0, 1000.0])


def test_identical_curves_of_the_report_maps_stay_visible_and_say_so():
    """The pendulum's two attachments give the same e(v): each scene its own marker and line
    style, and the second one's legend entry says it lies on top of the first."""
    from types import SimpleNamespace
    from fem_impact.sweeps.paper_maps import maps_figure
    v = np.array([0.5, 1.0, 2.0])
    same = SimpleNamespace(x=v, e=np.array([0.60, 0.59, 0.58]))
    other = SimpleNamespace(x=v, e=np.array([0.70, 0.65, 0.60]))
    fig = maps_figure({"transverse-free": {"impact_velocity": same, "contact_position": None},
                       "transverse-rigid": {"impact_velocity": SimpleNamespace(x=v, e=same.e + 2e-6),
                                            "contact_position": None},
                       "axial-free": {"impact_velocity": other, "contact_position": None}})
    lines = fig.axes[0].get_lines()
    assert len({(ln.get_marker(), ln.get_linestyle()) for ln in lines}) == 3
    labels = [ln.get_label() for ln in lines]
    assert labels[0] == "transverse-free" and labels[2] == "axial-free"
    assert labels[1] == "transverse-rigid (on top of transverse-free: max |Δe| = 2.0e-06)"
