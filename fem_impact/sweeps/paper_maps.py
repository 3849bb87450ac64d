"""e against impact velocity and against contact position, for the report's paper scenes.

    maps = restitution_maps("transverse-free")          # {"impact_velocity": ..., "contact_position": ...}
    restitution_maps_figure({"transverse-free": maps}, "maps.png")
    restitution_maps_figure(paper_restitution_maps(out="cache/maps"), "maps.png")   # all four

The impact velocity is the normal approach speed of the contact point at t = 0:
a striker's velocity component along an axis-aligned normal (axial scenes), or ω·x_c of
a pinned body rotating onto a stop (the pendulum), so one field is varied for it. The
contact position is varied only where the struck point can move along the body: on the
pendulum, at the scene's own ω (as a pendulum released from the same angle strikes
the stop at different points, so the impact velocity ω·x_c grows with x_c). An axial
striker meets the rod's end only, so axial scenes have no contact-position map.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from fem_impact.outputs.atomic import atomic_path
from fem_impact.sweeps.api import sweep
from fem_impact.sweeps.run import base_scene

VELOCITIES = tuple(0.5 * k for k in range(1, 11))      # m/s, impact velocities 0.5 ... 5
POSITIONS = tuple(0.1 * k for k in range(2, 11))       # fractions of the body length


@dataclass(frozen=True)
class RestitutionCurve:
    """e at each x (m/s or m), computed by varying `path` over `parameter` (x / factor)."""
    scene: str
    quantity: str            # "impact velocity" or "contact position"
    unit: str
    path: str
    x: tuple
    parameter: tuple
    e: tuple                 # NaN where the run failed
    status: tuple
    note: str = ""


def _impact(table: dict):
    contacts = table["contacts"]
    name = "impact" if "impact" in contacts else next(iter(contacts))
    return name, contacts[name]


def impact_velocity_field(table: dict) -> tuple[str, float]:
    """(path, factor): the field whose value times factor is the impact velocity (m/s)."""
    _, contact = _impact(table)
    striker = contact["bodies"][0]
    body = table["bodies"][striker]
    normal = contact.get("normal", [1.0, 0.0])
    velocity = body.get("velocity", [0.0, 0.0])
    axis = max((0, 1), key=lambda i: abs(normal[i]))
    if any(velocity) and normal[1 - axis] == 0:
        return f"bodies.{striker}.velocity.{axis}", float(normal[axis])
    if body.get("angular_velocity") and set(body.get("held", [])) >= {"x", "y"}:
        angle = body.get("angle", 0.0)
        tangent = (-math.sin(angle), math.cos(angle))       # ω × x_c ê for a unit ω
        factor = contact["position"] * (normal[0] * tangent[0] + normal[1] * tangent[1])
        return f"bodies.{striker}.angular_velocity", factor
    raise ValueError(f"no single field sets the impact velocity of {striker!r}: give it a "
                     "velocity along an axis-aligned normal, or make it a pinned body rotating")


def _curve(scene, quantity, unit, path, x, parameter, table, note):
    return RestitutionCurve(str(scene), quantity, unit, path, tuple(x), tuple(parameter),
                            tuple(float(v) for v in table["e"]), tuple(table["status"]), note)


def restitution_maps(scene, velocities=VELOCITIES, positions=POSITIONS, *, overrides=(),
                     out=None, jobs=None, scheduler=None, progress="quiet") -> dict:
    """{"impact_velocity": RestitutionCurve, "contact_position": RestitutionCurve or None}.

    velocities: impact velocities (m/s); positions: contact positions as fractions of
    the struck body's length. out: a folder whose sub-folders keep the two sweeps (a
    second call reuses them, like `fem-impact sweep`)."""
    base = base_scene(scene, overrides)
    path, factor = impact_velocity_field(base.table)
    folder = None if out is None else Path(out)
    parameter = [v / factor for v in velocities]
    table = sweep(scene, {path: parameter}, overrides=overrides, jobs=jobs, scheduler=scheduler,
                  out=folder and folder / "impact-velocity", progress=progress)
    maps = {"impact_velocity": _curve(scene, "impact velocity", "m/s", path, velocities,
                                      parameter, table, f"{path} = v / {factor:g}")}
    maps["contact_position"] = None
    if path.endswith("angular_velocity"):
        name, contact = _impact(base.table)
        body = base.table["bodies"][contact["bodies"][0]]
        x = [f * body["length"] for f in positions]
        where = f"contacts.{name}.position"
        table = sweep(scene, {where: x}, overrides=overrides, jobs=jobs, scheduler=scheduler,
                      out=folder and folder / "contact-position", progress=progress)
        maps["contact_position"] = _curve(scene, "contact position", "m", where, x, x, table,
                                          f"at {path} = {body['angular_velocity']:g} rad/s")
    return maps


def paper_restitution_maps(scenes=None, *, out=None, **options) -> dict:
    """{scene: restitution_maps(scene)} for the paper's scenes (those of fem_impact.paper);
    out: a folder holding one sub-folder per scene, reused by the next call."""
    from fem_impact.paper import FIGURES
    scenes = tuple(dict.fromkeys(f.scene for f in FIGURES)) if scenes is None else scenes
    return {s: restitution_maps(s, out=None if out is None else Path(out) / s, **options)
            for s in scenes}


# Scenes can give the same curve (the pendulum's two attachments agree to ~1e-6): each
# scene has its own marker, line style and marker size, so a curve on top of another
# still shows, and its legend entry says so.
MARKERS = ("o", "s", "^", "D", "v", "P")
LINES = ("-", "--", ":", "-.")
SAME_CURVE = 1e-4          # max |Δe| below which two curves are drawn on top of each other


def _on_top_of(curve, drawn) -> str:
    """' (on top of SCENE: max |Δe| = ...)' when `curve` coincides with a drawn one."""
    import numpy as np
    for scene, other in drawn:
        if len(other.x) == len(curve.x) and np.allclose(other.x, curve.x):
            gap = float(np.nanmax(np.abs(np.asarray(other.e) - np.asarray(curve.e))))
            if gap <= SAME_CURVE:
                return f" (on top of {scene}: max |Δe| = {gap:.1e})"
    return ""


def maps_figure(maps_by_scene: dict):
    """The matplotlib Figure of `restitution_maps_figure`."""
    from matplotlib.figure import Figure
    from fem_impact.sweeps.maps import E_LABEL
    fig = Figure(figsize=(10, 4), layout="constrained")
    panels = fig.subplots(1, 2)
    for key, ax, label in (("impact_velocity", panels[0], "impact velocity (m/s)"),
                           ("contact_position", panels[1], "contact position x_c (m)")):
        drawn = []
        for i, (scene, maps) in enumerate(maps_by_scene.items()):
            curve = maps.get(key)
            if curve is not None:                  # one colour per scene in both panels
                ax.plot(curve.x, curve.e, color=f"C{i}", marker=MARKERS[i % len(MARKERS)],
                        ls=LINES[i % len(LINES)], ms=max(7 - 1.5 * i, 2.5), mfc="none",
                        label=scene + _on_top_of(curve, drawn))
                drawn.append((scene, curve))
        ax.set_xlabel(label)
        ax.set_ylabel(E_LABEL)
        ax.grid(alpha=0.3)
        if ax.lines:
            ax.legend(fontsize=8)
        else:
            ax.text(0.5, 0.5, "no scene with a movable contact point", ha="center",
                    transform=ax.transAxes)
    return fig


def restitution_maps_figure(maps_by_scene: dict, path) -> Path:
    """A PNG of e against impact velocity (left) and contact position (right), one line
    per scene; `maps_by_scene` {scene: restitution_maps(scene)}. Returns the file."""
    target = Path(path)
    with atomic_path(target) as tmp:
        maps_figure(maps_by_scene).savefig(tmp, format=target.suffix.lstrip(".") or "png", dpi=130)
    return target
