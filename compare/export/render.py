"""Off-screen PNG renders of mode shapes and impact key frames with pyvista (optional).

pyvista (the `render` extra: pip install "fem-impact[render]") is imported inside the
functions; without it they raise RuntimeError naming that extra. Rendering needs an OpenGL context; without a
display VTK ≥ 9.4 would try X first (and log "bad X server connection"), so when no
DISPLAY/WAYLAND_DISPLAY is set we select EGL (`VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow`)
after checking, in a subprocess, that it renders. A missing GL context makes VTK crash the
process instead of raising, hence the subprocess probe; if no backend works we raise
RuntimeError with what was tried.

Deformations of an impact are micrometres on bodies of decimetres: `render_frames_png`
draws each body at its rigid (floating-frame) position plus its elastic displacement
magnified by a factor stated in the image title; rigid motion is drawn to scale.
"""

from __future__ import annotations

import functools
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from fem_impact.outputs.atomic import atomic_path
from fem_impact.compare.export.vtk import default_mode_scale, mode_arrays, write_impact_vtk

_PROBE = ("import pyvista as pv\n"
          "pl = pv.Plotter(off_screen=True, window_size=(16, 16))\n"
          "pl.add_mesh(pv.Sphere(), color='red')\n"
          "img = pl.screenshot(return_img=True)\n"
          "pl.close()\n"
          "assert img.size and img.max() > 0\n")


@functools.lru_cache(maxsize=None)
def _offscreen_backend() -> str:
    """Choose and check a GL backend once per process; RuntimeError if none renders."""
    configured = os.environ.get("VTK_DEFAULT_OPENGL_WINDOW")
    headless = not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    candidates = [configured] if configured else (["vtkEGLRenderWindow", None] if headless else [None])
    failures = []
    for backend in candidates:
        env = dict(os.environ)
        if backend:
            env["VTK_DEFAULT_OPENGL_WINDOW"] = backend
        try:
            run = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True,
                                 text=True, timeout=120)
        except subprocess.TimeoutExpired:
            failures.append(f"{backend or 'VTK default'}: timed out")
            continue
        if run.returncode == 0:
            if backend:
                os.environ["VTK_DEFAULT_OPENGL_WINDOW"] = backend
            return backend or "VTK default"
        lines = [re.sub(r"\x1b\[[0-9;]*m", "", line).strip() for line in run.stderr.splitlines()]
        tail = next((line for line in reversed(lines) if line), "no message")
        failures.append(f"{backend or 'VTK default'}: exit code {run.returncode}, {tail}")
    raise RuntimeError("off-screen rendering is unavailable: no OpenGL context could be "
                       "created (" + "; ".join(failures) + "). Install EGL or OSMesa "
                       "(libegl1 / libosmesa6), or run under xvfb-run.")


def _pyvista():
    try:
        import pyvista as pv
    except ImportError as exc:
        raise RuntimeError('rendering needs pyvista: pip install "fem-impact[render]"') from exc
    _offscreen_backend()
    pv.OFF_SCREEN = True
    return pv


def _nice(value: float) -> float:
    """Largest 1, 2 or 5 × 10^k not above value (value > 0)."""
    k = np.floor(np.log10(value))
    return float(max(m for m in (1.0, 2.0, 5.0, 10.0) if m * 10**k <= value * (1 + 1e-12)) * 10**k)


def _fit_xy(plotter, lo, hi, aspect, right=0.0):
    """2-D view of the box [lo, hi] (x, y in m) with parallel projection and a margin;
    the fraction `right` of the width is left free on the right (for a colour bar)."""
    centre = 0.5 * (np.asarray(lo) + np.asarray(hi))
    dx, dy = np.asarray(hi) - np.asarray(lo)
    plotter.view_xy()
    plotter.enable_parallel_projection()
    depth = max(dx, dy, 1e-9) * 10
    scale = max(0.54 * dx / ((1.0 - right) * aspect), 0.65 * dy, 1e-9)
    centre[0] += right * scale * aspect
    plotter.camera_position = [(centre[0], centre[1], depth), (centre[0], centre[1], 0.0),
                               (0.0, 1.0, 0.0)]
    plotter.camera.parallel_scale = scale
    plotter.camera.clipping_range = (0.5 * depth, 1.5 * depth)


def _save(plotter, path):
    path = Path(path)
    try:
        with atomic_path(path, keep_suffix=True) as tmp:     # the format is the suffix's
            plotter.screenshot(str(tmp))
    finally:
        plotter.close()
    return path


def render_modes_png(modes, path, count=4, window_size=None) -> Path:
    """PNG of the first `count` modes of a ModeSet, one panel per mode.

    Bending modes: the body (grey) and the shape 0.1·L·φ_i(x) drawn transversely (y).
    Axial modes: the axial displacement 0.1·L·φ_i(x) is plotted transversely too, as a
    graph over the body, since a displacement along the axis is not visible.
    Colour: φ_i (dimensionless, the family's normalisation), with a colour bar per
    panel. Returns the path."""
    pv = _pyvista()
    count = max(1, min(int(count), modes.count))
    x = np.linspace(0.0, modes.length, 201)
    scale = default_mode_scale(modes)
    data = mode_arrays(modes, x, scale)
    axis = 0 if modes.kind == "axial" else 1
    width, height = window_size or (1000, 220 * count)
    pl = pv.Plotter(off_screen=True, shape=(count, 1), border=False, window_size=(width, height))
    base = pv.lines_from_points(np.column_stack([x, 0 * x, 0 * x]))
    for i in range(count):
        pl.subplot(i, 0)
        shape = np.column_stack([x, data[f"displacement_mode_{i + 1}"][:, axis], 0 * x])
        line = pv.lines_from_points(shape)
        line["phi"] = data[f"shape_mode_{i + 1}"]
        pl.add_mesh(base, color="grey", line_width=2)
        pl.add_mesh(line, scalars="phi", cmap="coolwarm", line_width=5,
                    scalar_bar_args={"title": f"phi {i + 1}", "vertical": True,
                                     "position_x": 0.9, "position_y": 0.12, "width": 0.04,
                                     "height": 0.76, "color": "black", "fmt": "%.2f",
                                     "title_font_size": 12, "label_font_size": 11})
        note = " (axial u drawn along y)" if axis == 0 else ""
        pl.add_text(f"{modes.family} ({modes.source}) mode {i + 1}: beta = "
                    f"{modes.wavenumbers[i]:.5g}, shown 0.1 L x phi{note}", font_size=9,
                    color="black")
        pl.set_background("white")
        amplitude = np.abs(shape[:, 1]).max()
        _fit_xy(pl, (0.0, -amplitude), (modes.length, amplitude), width / (height / count),
                right=0.14)
    return _save(pl, path)


def _read_frames(pv, pvd):
    reader = pv.get_reader(str(pvd))
    grids = []
    for k in range(reader.number_time_points):
        reader.set_active_time_point(k)
        grids.append(reader.read()[0])
    return grids


def key_frames(grids) -> dict:
    """Frame indices: before contact, peak force, separation (last), end."""
    force = np.array([np.sum(g.field_data["contact_force"]) for g in grids])
    peak = int(np.argmax(force))
    loaded = np.nonzero(force > 1e-9 * max(force[peak], 1e-300))[0]
    if len(loaded) == 0:
        return {"start": 0, "end": len(grids) - 1}
    return {"before contact": max(int(loaded[0]) - 1, 0), "peak force": peak,
            "separation": min(int(loaded[-1]) + 1, len(grids) - 1), "end": len(grids) - 1}


def render_frames_png(pvd_or_result, path, frame_indices=None, magnification=None,
                      window_size=None) -> Path:
    """PNG of impact frames, one panel each, from a .pvd of `write_impact_vtk` or a result.

    frame_indices: frame numbers, or None for the key frames (before contact, peak force,
    separation, end). magnification: factor on the elastic displacement; None picks a
    1-2-5 value making the largest elastic displacement ~5 % of the scene's size. Colour:
    axial stress (Pa) or bending moment (N·m). Returns the path."""
    pv = _pyvista()
    if isinstance(pvd_or_result, (str, os.PathLike)):
        grids = _read_frames(pv, pvd_or_result)
    else:
        with tempfile.TemporaryDirectory() as tmp:
            grids = _read_frames(pv, write_impact_vtk(pvd_or_result, Path(tmp) / "frames"))
    labels = key_frames(grids) if frame_indices is None else {f"frame {k}": k for k in frame_indices}
    for k in labels.values():
        if not -len(grids) <= k < len(grids):
            raise ValueError(f"frame_indices: {k} is out of range, there are {len(grids)} frames")
    chosen = [(label, grids[k]) for label, k in labels.items()]
    size = max(np.linalg.norm(np.ptp(grids[0].points, axis=0)), 1e-12)
    elastic = max(np.abs(g["elastic_displacement"]).max() for _, g in chosen)
    factor = float(magnification) if magnification else (_nice(0.05 * size / elastic) if elastic > 0 else 1.0)
    field = next((f for f in ("axial_stress", "bending_moment") if f in grids[0].point_data), None)
    clim = None
    if field:
        peak = max(np.nanmax(np.abs(g[field])) for _, g in chosen) or 1.0
        clim = [-peak, peak]
    width, height = window_size or (1000, 240 * len(chosen))
    pl = pv.Plotter(off_screen=True, shape=(len(chosen), 1), border=False, window_size=(width, height))
    shown_all = []
    for _, grid in chosen:
        shown = grid.copy()
        shown.points = grid.points + (factor - 1.0) * grid["elastic_displacement"]
        shown_all.append(shown)
    every = np.concatenate([s.points[:, :2] for s in shown_all])
    lo, hi = every.min(axis=0), every.max(axis=0)
    for row, ((label, grid), shown) in enumerate(zip(chosen, shown_all)):
        pl.subplot(row, 0)
        pl.add_mesh(shown, scalars=field, cmap="coolwarm", clim=clim, line_width=6,
                    point_size=14, render_points_as_spheres=True, nan_color="black",
                    show_scalar_bar=row == len(chosen) - 1,
                    scalar_bar_args={"title": f"{field} ({'Pa' if field == 'axial_stress' else 'N m'})",
                                     "color": "black"} if field else None, color=None if field else "steelblue")
        t = float(grid.field_data["time"][0])
        force = float(np.sum(grid.field_data["contact_force"]))
        pl.add_text(f"{label}: t = {t * 1e6:.2f} µs, contact force {force:.4g} N",
                    font_size=9, color="black")
        if row == 0:
            pl.add_text(f"elastic displacement magnified x{factor:g}, rigid motion to scale",
                        position="upper_right", font_size=9, color="black")
        pl.set_background("white")
        _fit_xy(pl, lo, hi, width / (height / len(chosen)))
    return _save(pl, path)
