"""Time series of one run as a CSV table and a figure (`fem-impact run --csv / --plot`).

Both come from `fem_impact.history(result)` (`fem_impact.results.history`): uniform samples over the run plus the
contact start and end instants. Column names are ASCII, with the unit last:

    t_s                                   time (s)
    CONTACT.force_N, CONTACT.indentation_m    per contact: Hertz force (N), indentation γ (m)
    BODY.vx_m_s, BODY.vy_m_s, BODY.omega_rad_s
                                          rigid-body-equivalent velocities (docs/model.md §2)
    BODY.ref_vx_m_s, BODY.ref_vy_m_s, BODY.ref_omega_rad_s
                                          reference velocities of the frame (Ẋ, Ẏ, θ̇)
    energy.TERM_J                         energy terms of `energy_balance` (J)

A held coordinate keeps its column, at zero.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fem_impact.outputs.atomic import atomic_path
from fem_impact.errors import SceneError

_COMPONENTS = ("vx_m_s", "vy_m_s", "omega_rad_s")
PLOT_EXTRA = "plot"


def history_table(hist) -> tuple[list[str], np.ndarray]:
    """(column names, array of shape (len(t), len(names))) from a `History`."""
    names, columns = ["t_s"], [hist.t]
    for contact in hist.force:
        names += [f"{contact}.force_N", f"{contact}.indentation_m"]
        columns += [hist.force[contact], hist.indentation[contact]]
    for body in hist.rigid_velocity:
        for k, comp in enumerate(_COMPONENTS):
            names.append(f"{body}.{comp}")
            columns.append(hist.rigid_velocity[body][:, k])
        for k, comp in enumerate(_COMPONENTS):
            names.append(f"{body}.ref_{comp}")
            columns.append(hist.reference_velocity[body][:, k])
    for term, values in hist.energy.items():
        names.append(f"energy.{term}_J")
        columns.append(values)
    return names, np.column_stack(columns)


def write_csv(hist, path) -> None:
    """The table of `history_table` as CSV (header line, then one row per sample), atomically."""
    names, data = history_table(hist)
    with atomic_path(path, "--csv") as tmp:
        np.savetxt(tmp, data, delimiter=",", header=",".join(names), comments="", fmt="%.10g")


def require_matplotlib(option: str = "--plot", note: str = ""):
    """matplotlib's FigureCanvasBase, or a SceneError of `option` naming the extra that
    installs it (every plot of the CLI: a run's, a sweep's map); `note` ends the message."""
    try:
        from matplotlib.backend_bases import FigureCanvasBase
    except ImportError:
        raise SceneError(option, "plotting needs matplotlib: "
                         f"pip install \"fem-impact[{PLOT_EXTRA}]\"{note}") from None
    return FigureCanvasBase


def check_plot_path(path, option: str = "--plot") -> str:
    """The figure format of `path` (its suffix), refused early (before a long run) when
    matplotlib is missing (naming the extra to install) or cannot write that format."""
    formats = require_matplotlib(option).get_supported_filetypes()
    suffix = Path(path).suffix.lstrip(".").lower()
    if suffix not in formats:
        raise SceneError(option, f"cannot tell the figure format from {str(path)!r}; end the "
                         f"name with one of {', '.join('.' + f for f in sorted(formats))}")
    return suffix


def _moving(series) -> bool:
    return bool(np.any(series != 0.0))


def plot_history(hist, path, title: str = "") -> None:
    """Contact force, velocities (rigid-equivalent solid, reference dashed) and energy
    terms against time (ms), one panel each, written atomically (format from the suffix)."""
    fmt = check_plot_path(path)
    from matplotlib.figure import Figure
    t_ms = hist.t * 1e3
    panels = [("contact force (N)", [(c, hist.force[c], "-", None) for c in hist.force])]
    lines = {"velocity (m/s)": [], "angular velocity (rad/s)": []}
    for body in hist.rigid_velocity:
        for k, comp in enumerate(("vx", "vy", "omega")):
            rigid, ref = hist.rigid_velocity[body][:, k], hist.reference_velocity[body][:, k]
            if _moving(rigid) or _moving(ref):
                entries = lines["angular velocity (rad/s)" if comp == "omega" else "velocity (m/s)"]
                colour = f"C{len(entries) // 2}"      # one colour per body and component
                entries += [(f"{body} {comp} rigid-equivalent", rigid, "-", colour),
                            (f"{body} {comp} reference", ref, "--", colour)]
    panels += [(axis, entries) for axis, entries in lines.items() if entries]
    panels.append(("energy (J)", [(term.replace("_", " "), v, ":" if term == "total" else "-", None)
                                  for term, v in hist.energy.items() if _moving(v)]))
    fig = Figure(figsize=(7.5, 2.3 * len(panels)), layout="constrained")
    axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (ylabel, entries) in zip(axes, panels):
        for label, values, style, colour in entries:
            ax.plot(t_ms, values, style, color=colour, label=label)
        ax.set_ylabel(ylabel)
        ax.ticklabel_format(axis="y", useOffset=False)
        ax.grid(alpha=0.3)
        ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axes[-1].set_xlabel("time (ms)")
    if title:
        axes[0].set_title(title)
    with atomic_path(path, "--plot") as tmp:
        fig.savefig(tmp, format=fmt, dpi=120)
