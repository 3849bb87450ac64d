"""matplotlib figures of the report (Agg backend), each returned as PNG bytes.

Every number drawn comes from the objects passed in (studies, histories, FE reports);
nothing is typed in here. Layout rules, checked by tests/unit/test_report_figures.py:
curves that may lie on each other differ in line style and marker (`style`), legends sit
outside the axes (below them) so they cover no data, axis limits contain every curve
(a zoom is a panel of its own that draws only the zoomed data), and tick labels carry
no offset ("+5.851e-1" at the axis end). Each `*_figure` function has a `build_*` twin
returning the matplotlib Figure, for the tests.
"""

from __future__ import annotations

import io

import numpy as np

from fem_impact.compare.convergence.fit import LSQ_WINDOW

DPI = 110
RC = {"axes.formatter.useoffset": False, "axes.grid": True, "grid.alpha": 0.3,
      "legend.fontsize": 7, "legend.frameon": False, "axes.titlesize": 10}
LINES = ("-", "--", "-.", ":")
MARKERS = ("o", "s", "^", "D", "v", "P")


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def style(k: int, filled: bool = True) -> dict:
    """Line style, marker and colour of curve k: neighbours differ in all three."""
    return {"color": f"C{k % 10}", "ls": LINES[k % len(LINES)],
            "marker": MARKERS[k % len(MARKERS)], "ms": 4,
            "mfc": f"C{k % 10}" if filled else "none"}


def _png(fig) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=DPI, bbox_inches="tight")
    _plt().close(fig)
    return buffer.getvalue()


def _as_png(build):
    """`build(*args)` -> Figure made into a function returning PNG bytes, both under RC."""
    def draw(*args, **kwargs):
        plt = _plt()
        with plt.rc_context(RC):
            return _png(build(*args, **kwargs))
    draw.__doc__ = build.__doc__
    draw.__name__ = build.__name__.replace("build_", "") + "_figure"
    return draw


def legend_below(fig, axes, ncol=2):
    """One legend for the figure, below all axes (handles of every axes, no repeats);
    the figure must use the constrained layout, which makes room for it."""
    handles, labels = [], []
    for ax in np.atleast_1d(axes).ravel():
        for h, label in zip(*ax.get_legend_handles_labels()):
            if label not in labels:
                handles.append(h)
                labels.append(label)
    if handles:
        fig.legend(handles, labels, loc="outside lower center", ncol=ncol)


def _log_ticks(*axes):
    from matplotlib.ticker import FormatStrFormatter, LogLocator, NullFormatter
    for ax in axes:
        ax.xaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        ax.xaxis.set_major_formatter(FormatStrFormatter("%g"))
        ax.xaxis.set_minor_formatter(NullFormatter())


def _labels(ax, xlabel, ylabel, title=None):
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)


def build_convergence(studies):
    """e(n) (all counts); the last LSQ_WINDOW counts with e∞ ± error as a band and an
    error bar right of them; |e(n) − e∞| with the fitted C n^−p and the error estimate."""
    plt = _plt()
    fig, (a, b, c) = plt.subplots(1, 3, figsize=(14, 4.2), layout="constrained")
    for k, s in enumerate(studies):
        st, fit = style(k, filled=s.source == "analytic"), s.extrapolation
        a.semilogx(s.counts, s.e, label=s.label, **st)
        a.axhline(fit.e_inf, color=st["color"], ls=st["ls"], lw=0.8)
        tail = slice(-LSQ_WINDOW, None)
        b.plot(s.counts[tail], s.e[tail], **st)
        lo, hi = fit.e_inf - fit.error_estimate, fit.e_inf + fit.error_estimate
        b.axhspan(lo, hi, color=st["color"], alpha=0.15, lw=0)
        x_inf = s.counts[-1] * (1.15 + 0.05 * k)
        b.errorbar([x_inf], [fit.e_inf], yerr=[fit.error_estimate], color=st["color"],
                   marker=st["marker"], mfc=st["mfc"], ms=4, capsize=4, ls="none")
        err = np.abs(s.e - fit.e_inf)
        keep = err > 0
        c.loglog(s.counts[keep], err[keep], **st)
        if np.isfinite(fit.rate):
            n = np.geomspace(max(s.counts[0], 1), s.counts[-1], 50)
            c.loglog(n, abs(fit.constant) * n ** (-fit.rate), color=st["color"], ls=st["ls"],
                     lw=0.8, label=f"{s.label}: fitted p = {fit.rate:.2f}")
    _labels(a, "mode count n", "e", "e(n); lines: e∞")
    _labels(b, "mode count n", "e", f"last {LSQ_WINDOW} counts; band, bar: e∞ ± error")
    _labels(c, "mode count n", "|e(n) − e∞|", "distance to e∞; thin: fitted C n^−p")
    _log_ticks(a, c)
    legend_below(fig, (a, b, c))
    return fig


def build_cost(studies):
    """Wall time of each run against n (what accuracy costs)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4), layout="constrained")
    for k, s in enumerate(studies):
        ax.loglog(s.counts, [r.wall_time_s for r in s.runs], label=s.label,
                  **style(k, filled=s.source == "analytic"))
    _labels(ax, "mode count n", "wall time per run (s)")
    _log_ticks(ax)
    legend_below(fig, ax, ncol=1)
    return fig


def build_mesh(mesh_studies, mode_reports):
    """|e_FE − e_analytic| against h (left) and FE frequency errors against h (right)."""
    plt = _plt()
    fig = plt.figure(figsize=(12, 4.6), layout="constrained")
    left, right = fig.subfigures(1, 2, width_ratios=(1, 1.15))
    a, b = left.subplots(), right.subplots()         # a legend under each: styles repeat
    for k, m in enumerate(mesh_studies):
        d = np.array(m.differences)
        keep = d > 0
        a.loglog(np.array(m.h)[keep], d[keep], **style(k),
                 label=f"{m.scene}, {m.count} {m.element} modes: slope {m.rate:.2f}")
    _labels(a, "element size h (m)", "|e(FE modes) − e(analytic modes)|",
            "e with FE modes, same mode count")
    for k, rep in enumerate(mode_reports):
        for mass, (rates, tag) in enumerate(((rep["rates"], ""),
                                             (rep.get("rates_blended"), " blended"))):
            if rates is None:
                continue
            h = np.array(rates["h"])                     # on a unit length: h/L
            for j, (mode, errors) in enumerate(rates["errors"].items()):
                e = np.array(errors)
                keep = e > 0
                # (line, marker) unique per (family, mass, mode) for up to four families
                b.loglog(h[keep], e[keep], ls=LINES[(2 * k + mass) % len(LINES)],
                         marker=MARKERS[(3 * (k // 2) + j) % len(MARKERS)], ms=4,
                         color=f"C{k}", mfc=f"C{k}" if not tag else "none",
                         label=f"{rep['family']}{tag} mode {mode}: {rates['rates'][mode]:.2f}")
    _labels(b, "relative element size h/L", "relative frequency error",
            "FE frequencies (expected slope: 4 consistent, 6 blended mass)")
    _log_ticks(a, b)
    legend_below(left, a, ncol=1)
    legend_below(right, b, ncol=2)
    return fig


def build_axial_history(items):
    """Paper Figs. 7, 8: X₁ (striker) and X₂ (rod frame) against t, one panel per
    attachment; right: Ẋ₂ and the rod's rigid-body-equivalent V₂."""
    plt = _plt()
    fig, axes = plt.subplots(1, len(items) + 1, figsize=(4.6 * (len(items) + 1), 3.8),
                             layout="constrained")
    v = axes[-1]
    for k, (label, h, striker, rod) in enumerate(items):
        ax, t, every = axes[k], h.t * 1e3, max(len(h.t) // 12, 1)
        ax.plot(t, h.reference[striker][:, 0] * 1e3, color="k", ls="-", marker="o", ms=3,
                markevery=every, label="X₁ rigid body")
        ax.plot(t, h.reference[rod][:, 0] * 1e3, color="C3", ls="--", marker="s", ms=3,
                mfc="none", markevery=(every // 2, every), label="X₂ flexible rod frame")
        _labels(ax, "t (ms)", "reference coordinate (mm)", label)
        v.plot(t, h.reference_velocity[rod][:, 0], color=f"C{k}", ls=("-", ":")[k % 2], lw=1,
               label=f"Ẋ₂ ({label})")
        v.plot(t, h.rigid_velocity[rod][:, 0], color=f"C{k}", ls=LINES[1 + k], lw=2,
               marker=MARKERS[1 + k], ms=4, mfc="none", markevery=(k * every // 3, every),
               label=f"V₂ rigid-equivalent ({label})")
    _labels(v, "t (ms)", "rod velocity (m/s)")
    legend_below(fig, axes, ncol=3)
    return fig


def build_transverse_history(items):
    """Paper Figs. 11, 12: θ against t; θ̇ against t with the rigid-body-equivalent ω;
    ω after the separation alone (its own scale)."""
    plt = _plt()
    fig, (a, b, c) = plt.subplots(1, 3, figsize=(15, 3.9), layout="constrained")
    for k, (label, h, beam, duration) in enumerate(items):
        t, every = h.t * 1e3, max(len(h.t) // 12, 1)
        st = dict(style(k, filled=k == 0), markevery=(k * every // 2, every))
        a.plot(t, h.reference[beam][:, 2] * 1e3, label=label, **st)
        b.plot(t, h.reference_velocity[beam][:, 2], color=st["color"], ls=("-", ":")[k % 2],
               lw=1, label=f"dθ/dt reference ({label})")
        b.plot(t, h.rigid_velocity[beam][:, 2], lw=2, **{**st, "ls": LINES[2 + k % 2]},
               label=f"ω rigid-equivalent ({label})")
        after = h.t > duration
        c.plot(t[after], h.rigid_velocity[beam][after, 2], **st)
    _labels(a, "t (ms)", "reference angle θ (mrad)")
    _labels(b, "t (ms)", "angular velocity (rad/s)")
    _labels(c, "t (ms)", "ω rigid-equivalent (rad/s)", "after the separation")
    legend_below(fig, (a, b, c), ncol=3)
    return fig


def build_force(items):
    """Contact force against t for each run (label, History, contact duration s)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 3.8), layout="constrained")
    for k, (label, h, duration) in enumerate(items):
        keep = h.t <= 1.3 * duration
        force = next(iter(h.force.values()))
        every = max(int(keep.sum()) // 10, 1)
        ax.plot(h.t[keep] * 1e6, force[keep], label=label,
                **dict(style(k, filled=k % 2 == 0), markevery=(k * every // 4, every)))
    _labels(ax, "t (µs)", "contact force (N)")
    legend_below(fig, ax)
    return fig


def build_generic_history(label, h):
    """Reference coordinates and rigid-equivalent velocities of every body."""
    plt = _plt()
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 3.8), layout="constrained")
    t, every = h.t * 1e3, max(len(h.t) // 12, 1)
    for k, name in enumerate(h.reference):
        for j, coord in enumerate(("X", "Y", "θ")):
            st = dict(style(3 * k + j), markevery=every)
            a.plot(t, h.reference[name][:, j], label=f"{name}: {coord}, {('vx', 'vy', 'ω')[j]}",
                   **st)
            b.plot(t, h.rigid_velocity[name][:, j], **st)
    _labels(a, "t (ms)", "reference coordinates (m, rad)", label)
    _labels(b, "t (ms)", "rigid-body-equivalent velocities (m/s, rad/s)")
    legend_below(fig, (a, b), ncol=6)
    return fig


def build_pareto(fronts):
    """|e − e_ref| against CPU time per run, one curve per scene and method (rtol along it)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 4.2), layout="constrained")
    k = 0
    for scene, methods in fronts.items():
        for method, rows in methods.items():
            cpu = [r[1] * 1e3 for r in rows]
            err = [max(r[2], 1e-16) for r in rows]
            ax.loglog(cpu, err, label=f"{scene}, {method}", **style(k, filled=method != "DOP853"))
            k += 1
    _labels(ax, "CPU time per run (ms)", "|e − e_ref| (integrator's part)")
    _log_ticks(ax)
    legend_below(fig, ax)
    return fig


def build_loss_split(split):
    """e and the vibration / plastic shares of 1 − e² against impact velocity, per scene."""
    plt = _plt()
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    for k, (scene, rows) in enumerate(split.items()):
        v = [r["v"] for r in rows]
        a.semilogx(v, [r["e"] for r in rows], label=scene, **style(k))
        b.semilogx(v, [r["vibration"] for r in rows], label=f"{scene}: vibration", **style(2 * k))
        b.semilogx(v, [r["plastic"] for r in rows], label=f"{scene}: plastic work", **style(2 * k + 1, filled=False))
    _labels(a, "impact velocity (m/s)", "e (Thornton contact)")
    _labels(b, "impact velocity (m/s)", "share of the loss 1 − e²")
    _log_ticks(a, b)
    legend_below(fig, (a, b))
    return fig


def build_theories(study, part_ways):
    """e against the mode count at the scenes' own depth, one curve per theory (pendulum,
    rod), and |e − e_1D| against L/h at each theory's largest count, with the level
    `part_ways` (`compare.report.theories`)."""
    from fem_impact.compare.report.theories import differences
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2), layout="constrained")
    k = 0
    for ax, (scene, ref) in zip(axes, (("pendulum", "euler-bernoulli"), ("rod", "bar"))):
        rows = study[scene]
        for theory in dict.fromkeys(r["theory"] for r in rows):
            pts = sorted((r["count"], r["e"]) for r in rows if r["theory"] == theory and r["scale"] == 1.0)
            ax.plot(*zip(*pts), label=f"{scene}: {theory}", **style(k))
            k += 1
        _labels(ax, "modes", "e", f"{scene}, its own depth")
    ax = axes[2]
    for scene, ref in (("pendulum", "euler-bernoulli"), ("rod", "bar")):
        diffs = differences(study[scene], ref)
        for theory in dict.fromkeys(d["theory"] for d in diffs):
            mine = [d for d in diffs if d["theory"] == theory]
            top = max(d["count"] for d in mine)
            pts = sorted((d["slenderness"], max(abs(d["difference"]), 1e-12)) for d in mine if d["count"] == top)
            ax.loglog(*zip(*pts), label=f"{scene}: |{theory} − {ref}|, {top} modes", **style(k))
            k += 1
    ax.axhline(part_ways, color="0.4", lw=0.8, ls=":", label=f"|Δe| = {part_ways:g}")
    _labels(ax, "slenderness L/h", "|e − e_1D|", "where the theories part ways")
    _log_ticks(ax)
    legend_below(fig, axes)
    return fig


convergence_figure = _as_png(build_convergence)
cost_figure = _as_png(build_cost)
mesh_figure = _as_png(build_mesh)
axial_history_figure = _as_png(build_axial_history)
transverse_history_figure = _as_png(build_transverse_history)
force_figure = _as_png(build_force)
generic_history_figure = _as_png(build_generic_history)
pareto_figure = _as_png(build_pareto)
loss_split_figure = _as_png(build_loss_split)
theories_figure = _as_png(build_theories)
