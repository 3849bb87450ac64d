"""The report's figures keep their layout rules, and its summary says what the data say.

Figures are built from synthetic studies (e(n) = e∞ + C n^−p, two of them lying on each
other as analytic and FE modes do) and from short real runs, then checked on the drawn
canvas: no offset tick text, legends outside every axes, every curve inside its axes
(nothing clipped), curves in one axes differ in line style or marker (not only colour),
"µs" never written "us".
"""

import re
from types import SimpleNamespace

import numpy as np
import pytest

from fem_impact.compare.convergence.fit import extrapolate
from fem_impact.compare.convergence.runs import ModeRun
from fem_impact.compare.convergence.study import ConvergenceStudy, MeshStudy

plt = pytest.importorskip("matplotlib.pyplot")
rf = pytest.importorskip("fem_impact.compare.report.figures")


def study(scene, family, source, e_inf, constant, rate, counts=(4, 6, 8, 11, 16, 23, 32, 45, 64),
          wiggle=0.0):
    e = [e_inf + constant * n ** -rate + wiggle * (-1) ** n * n ** -4 for n in counts]
    runs = tuple(ModeRun(n, v, 0.01 * n, 1e-9, 10 * n, source, None, None, 1e-9, "DOP853", f"k{n}")
                 for n, v in zip(counts, e))
    fit = extrapolate(counts, e, noise=1e-9)
    return ConvergenceStudy(scene, "rod", family, source, "P2" if source == "fe" else None, (),
                            runs, fit, 1e-9, counts[-3])


def studies():
    return [study("axial-rigid", "bar-clamped-free", "analytic", 0.585136, 0.03, 1.2),
            study("axial-rigid", "bar-clamped-free", "fe", 0.585136, 0.03, 1.2, wiggle=1e-7),
            study("axial-free", "bar-free-free", "analytic", 0.585137, -0.05, 1.0),
            study("axial-free", "bar-free-free", "fe", 0.585139, -0.05, 1.0)]


def _display(ax, xy, transform):
    xy = np.asarray(xy, float).reshape(-1, 2)
    xy = xy[np.all(np.isfinite(xy), axis=1)]
    if ax.get_xscale() == "log":
        xy = xy[xy[:, 0] > 0] if transform is ax.transData else xy
    if ax.get_yscale() == "log":
        xy = xy[xy[:, 1] > 0] if transform is ax.transData else xy
    return transform.transform(xy) if len(xy) else xy


def layout_problems(fig) -> list:
    """Every breach of the layout rules in a drawn figure."""
    from matplotlib.collections import LineCollection
    from matplotlib.text import Text
    fig.canvas.draw()
    problems = []
    axes = fig.get_axes()
    legends = [lg for f in [fig] + list(fig.subfigs) for lg in f.legends]
    legends += [ax.get_legend() for ax in axes if ax.get_legend()]
    for ax in axes:
        box = ax.get_window_extent()
        for axis in (ax.xaxis, ax.yaxis):
            if axis.get_offset_text().get_text():
                problems.append(f"offset text {axis.get_offset_text().get_text()!r}")
        for legend in legends:
            if legend.get_window_extent().overlaps(box):
                problems.append(f"legend overlaps the axes {ax.get_title()!r}")
        styles = {}
        for line in ax.get_lines():
            pts = _display(ax, line.get_xydata(), line.get_transform())
            if len(pts) and (pts.min(axis=0) < [box.x0 - 1, box.y0 - 1]).any() or \
                    len(pts) and (pts.max(axis=0) > [box.x1 + 1, box.y1 + 1]).any():
                problems.append(f"curve {line.get_label()!r} clipped in {ax.get_title()!r}")
            if len(line.get_xydata()) >= 2 and line.get_visible():
                key = (line.get_linestyle(), line.get_marker())
                if key in styles:
                    problems.append(f"{line.get_label()!r} and {styles[key]!r} differ only in "
                                    f"colour in {ax.get_title()!r}")
                styles[key] = line.get_label()
        for coll in ax.collections:
            if isinstance(coll, LineCollection):
                for seg in coll.get_segments():
                    pts = _display(ax, seg, ax.transData)
                    if len(pts) and ((pts.min(axis=0) < [box.x0 - 1, box.y0 - 1]).any()
                                     or (pts.max(axis=0) > [box.x1 + 1, box.y1 + 1]).any()):
                        problems.append(f"error bar clipped in {ax.get_title()!r}")
    for text in fig.findobj(Text):
        if re.search(r"\bus\b", text.get_text()):
            problems.append(f"'us' for microseconds: {text.get_text()!r}")
    return problems


@pytest.fixture(scope="module")
def histories(run_scene):
    from fem_impact.compare.report.history import extended_history
    out = {}
    for name, count in (("axial-rigid", 8), ("axial-free", 8), ("transverse-rigid", 6),
                        ("transverse-free", 6)):
        result = run_scene(name, (f"bodies.{'rod' if 'axial' in name else 'beam'}.modes.count={count}",))
        duration = result.to_dict()["contact_duration_s"]
        out[name] = (extended_history(result, 10 * duration, 200), duration)
    return out


def _mesh_study(scene, rate):
    elements = (8, 16, 32, 64)
    h = tuple(1.5 / k for k in elements)
    diff = tuple(1e-3 * (x / h[0]) ** rate for x in h)
    return MeshStudy(scene, "rod", "bar-clamped-free", 8, "P2", elements, h,
                     tuple(0.585 + d for d in diff), 0.585, diff, rate, ())


def _rates(family, blended):
    h = [1 / 8, 1 / 16, 1 / 32, 1 / 64]
    p = 6 if blended else 4
    return {"h": h, "errors": {m: [m * 1e-3 * x ** p / h[0] ** p for x in h] for m in (1, 2, 3)},
            "rates": {m: float(p) for m in (1, 2, 3)}}


def _figures(histories):
    s = studies()
    ax_items = [(name, histories[name][0], "striker", "rod") for name in ("axial-free", "axial-rigid")]
    tr_items = [(name, histories[name][0], "beam", histories[name][1])
                for name in ("transverse-free", "transverse-rigid")]
    force_items = [(name, h, d) for name, (h, d) in histories.items()]
    reports = [{"family": f, "rates": _rates(f, False), "rates_blended": _rates(f, True)}
               for f in ("bar-free-free", "bar-clamped-free")]
    h, _ = histories["axial-rigid"]
    close = [study("transverse-free", "beam-pinned-free", "analytic", 0.592032, 1e-3, 3.0),
             study("transverse-rigid", "beam-cantilever", "analytic", 0.5920333, 1e-3, 2.9)]
    return {"convergence": (rf.build_convergence, (s,)), "cost": (rf.build_cost, (s,)),
            "convergence, tails within 1e-7": (rf.build_convergence, (close,)),
            "mesh": (rf.build_mesh, ([_mesh_study("axial-rigid", 3.8),
                                      _mesh_study("axial-free", 3.7)], reports)),
            "axial history": (rf.build_axial_history, (ax_items,)),
            "transverse history": (rf.build_transverse_history, (tr_items,)),
            "force": (rf.build_force, (force_items,)),
            "generic": (rf.build_generic_history, ("axial-rigid", h))}


@pytest.mark.parametrize("name", ["convergence", "convergence, tails within 1e-7", "cost", "mesh", "axial history",
                                  "transverse history", "force", "generic"])
def test_figure_keeps_the_layout_rules(histories, name):
    build, args = _figures(histories)[name]
    with plt.rc_context(rf.RC):
        fig = build(*args)
        try:
            assert layout_problems(fig) == []
        finally:
            plt.close(fig)


def test_layout_check_catches_what_it_looks_for(histories):
    """The checker itself: a zoom by set_ylim, an in-axes legend, an offset, 'us'."""
    with plt.rc_context(rf.RC):
        fig, ax = plt.subplots()
        t = np.linspace(0, 1e-4, 50)
        ax.plot(t * 1e6, 0.5851 + 1e-6 * np.sin(t * 1e5), label="a")
        ax.plot(t * 1e6, 0.5851 + 1e-6 * np.cos(t * 1e5), label="b", color="C1")
        ax.set_ylim(0.5851, 0.5851 + 5e-7)
        ax.set_xlabel("t (us)")
        ax.ticklabel_format(useOffset=True)
        ax.legend(loc="upper right")
        problems = " | ".join(layout_problems(fig))
        plt.close(fig)
    for expected in ("offset text", "legend overlaps", "clipped", "differ only in colour", "'us'"):
        assert expected in problems, expected


def test_convergence_figure_draws_the_error_band(histories):
    """e∞ ± error of each study is on the tail panel: a span and an error bar of that size."""
    s = studies()
    with plt.rc_context(rf.RC):
        fig = rf.build_convergence(s)
        tail = fig.get_axes()[1]
        spans = [p.get_extents() for p in tail.patches]
        bars = [seg for c in tail.collections for seg in c.get_segments()]
        plt.close(fig)
    assert len(spans) == len(s) and len(bars) == len(s)
    for st, seg in zip(s, bars):
        fit = st.extrapolation
        assert np.allclose(sorted(seg[:, 1]), [fit.e_inf - fit.error_estimate,
                                               fit.e_inf + fit.error_estimate], rtol=0, atol=1e-15)


def test_summary_verdict_follows_the_combined_estimates():
    from fem_impact.compare.references.continuum import ContinuumTable, RouteEstimate, agreement, study_estimate
    from fem_impact.compare.report.summary import summary_section, verdict
    s = studies()[0]
    fit = s.extrapolation
    near = RouteEstimate("full FE model (no modal truncation)", fit.e_inf + 0.5 * fit.error_estimate,
                         1e-12, "", 1.0)
    far = RouteEstimate("wave solution (d'Alembert, exact rod)", fit.e_inf + 3 * fit.error_estimate,
                        1e-12, "", 1.0)
    rows = (study_estimate(s), near, far)
    table = ContinuumTable("axial", {}, rows, agreement(rows))
    sd = SimpleNamespace(problem="axial", study=s, fe_study=s, scene=SimpleNamespace(
        name="axial-rigid", bodies={"rod": SimpleNamespace(modes=SimpleNamespace(
            count=30, source="analytic", family="bar-clamped-free"))}),
        result_dict={"e": fit.e_inf + 4e-5})
    data = SimpleNamespace(tables={"axial": table}, scenes=[sd], agreements=[],
                           settings=SimpleNamespace(quick=False))
    text = verdict(sd, data)
    assert "agrees with the full FE model" in text
    assert "differs from the wave solution" in text and "#continuum-axial" in text
    row = summary_section(data).blocks[1].rows[0]
    assert row[2] == pytest.approx(fit.e_inf + 4e-5)
    assert row[3].value == fit.e_inf and row[3].error == fit.error_estimate
    assert row[4] == pytest.approx(4e-5, rel=1e-6)                 # truncation error


def test_quick_report_gives_no_verdicts():
    """--quick is a smoke test: its summary says so first, and the comparisons that a full
    report words as "agrees"/"differs" carry the smoke-test label instead, with the numbers."""
    from fem_impact.compare.references.continuum import ContinuumTable, RouteEstimate, agreement, study_estimate
    from fem_impact.compare.report.summary import SMOKE_TEST, summary_section, verdict
    s = studies()[0]
    fit = s.extrapolation
    near = RouteEstimate("full FE model (no modal truncation)", fit.e_inf, 1e-12, "", 1.0)
    rows = (study_estimate(s), near)
    table = ContinuumTable("axial", {}, rows, agreement(rows))
    sd = SimpleNamespace(problem="axial", study=s, fe_study=s, scene=SimpleNamespace(
        name="axial-rigid", bodies={"rod": SimpleNamespace(modes=SimpleNamespace(
            count=30, source="analytic", family="bar-clamped-free"))}),
        result_dict={"e": fit.e_inf})
    pair = {"a": "axial-free", "b": "axial-rigid", "difference": 1e-7, "combined_error": 1e-6,
            "agree": True}
    data = SimpleNamespace(tables={"axial": table}, scenes=[sd], agreements=[pair],
                           settings=SimpleNamespace(quick=True))
    text = verdict(sd, data)
    assert text.startswith(SMOKE_TEST) and "agree" not in text and "|Δe∞| = " in text
    blocks = summary_section(data).blocks
    assert "smoke test, not a validation" in blocks[0].text
    paragraphs = " ".join(b.text for b in blocks if hasattr(b, "text"))
    assert ": agree " not in paragraphs and ": yes " not in paragraphs
    assert paragraphs.count(SMOKE_TEST) >= 3      # lead note, table line, attachment pair
