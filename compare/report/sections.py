"""The report's result sections (`Section` of blocks) from a `ReportData`.

Every number comes from the data; the texts only say what was measured and compare it.
The raw run tables go to the appendix (`runs_appendix`), collapsed in HTML.
"""

from __future__ import annotations

from fem_impact.compare.report import figures as rf
from fem_impact.compare.references.continuum import AGREEMENT_FLOOR, agreement
from fem_impact.compare.convergence.study import NOISE_RTOL_FACTOR
from fem_impact.compare.convergence.fit import LSQ_WINDOW
from fem_impact.compare.report.document import Section
from fem_impact.compare.report.format import (Details, Estimate, Figure, Heading, Paragraph,
                                              Table, number)
from fem_impact.compare.report.summary import SMOKE_TEST, verdict_column, verdict_word
from fem_impact.paper import FIGURES


def _lookup(data, key):
    for k in key:
        data = data[k]
    return data


def paper_section(data) -> Section:
    rows = []
    for fig in FIGURES:
        sd = next((s for s in data.scenes if s.scene.name == fig.scene), None)
        if sd is None:
            continue
        ours = float(_lookup(sd.result_dict, fig.key))
        rows.append((fig.scene, fig.quantity, fig.paper, ours,
                     f"{(ours - fig.paper) / abs(fig.paper):+.2%}", fig.note))
    if not rows:
        blocks = (Paragraph("None of the scenes is one of the paper's (§5.1, §5.2)."),)
    else:
        counts = {sd.scene.name: sd.scene.bodies[sd.study.body].modes.count for sd in data.scenes}
        blocks = (Paragraph("Our values from the scenes as given ("
                            + ", ".join(f"{k}: {v} modes" for k, v in counts.items()) + ")."),
                  Table(("scene", "quantity", "paper", "ours", "rel. diff", "note"), tuple(rows)))
    return Section("paper", "The paper's figures beside ours", blocks)


def _blended_rates(rep) -> str:
    rates = rep.get("rates_blended")
    if rates is None:
        return ""
    return (f' With the blended mass matrix (mass = "blended", {rates["elements"]} '
            "elements): " + ", ".join(f"mode {m}: {r:.3f}" for m, r in rates["rates"].items())
            + f" (expected {rates['expected']}).")


def modes_section(data) -> Section:
    blocks = []
    for rep in data.mode_reports:
        n = min(len(rep["wavenumbers_fe"]), 10)
        rows = tuple((i + 1, rep["wavenumbers_fe"][i], rep["wavenumbers_analytic"][i],
                      rep["frequency_errors"][i], rep["mac_diagonal"][i],
                      rep["shape_errors"]["value"][i]) for i in range(n))
        rates = rep["rates"]
        blocks += [Heading(rep["description"]),
                   Table(("mode", "β FE", "β analytic", "freq. error", "MAC", "shape error"), rows,
                         f"first {n} of {rep['count']} modes, L = {rep['length']:g} m"),
                   Paragraph(f"Max frequency error {number(rep['frequency_error_max'])}; MAC "
                             f"diagonal min {rep['mac']['diag_min']:.12f}, off-diagonal max "
                             f"{number(rep['mac']['offdiag_max'])}. Fitted frequency-error rates "
                             f"in h ({rates['element']}, {rates['elements']} elements): "
                             + ", ".join(f"mode {m}: {r:.3f}" for m, r in rates['rates'].items())
                             + f" (expected {rates['expected']})." + _blended_rates(rep))]
    if not data.mode_reports:
        blocks.append(Paragraph("No mode comparison (see [the notes](#software))."))
    return Section("modes", "FE modes against the analytic families", tuple(blocks))


def _fit_row(s):
    f = s.extrapolation
    shift = lambda v: None if v is None else v - f.e_inf
    return (s.scene, s.source + (f" {s.element}" if s.element else ""), s.family,
            f"{s.counts[0]}…{s.counts[-1]} ({len(s.runs)} runs)",
            Estimate(f.e_inf, f.error_estimate), f.rate, shift(f.e_dropped),
            shift(f.e_least_squares), f.noise, s.wall_time_s)


def studies(data) -> list:
    return [s for sd in data.scenes for s in (sd.study, sd.fe_study)]


def convergence_section(data) -> Section:
    blocks = [Paragraph("e(n) is extrapolated with e(n) = e∞ + C n^−p through the last three "
                        "counts (p fitted, not assumed). Error estimate: the larger change of e∞ "
                        "when the last count is dropped or when the model is least-squares "
                        f"fitted on the last {LSQ_WINDOW}, plus the integration error |e(rtol) − "
                        f"e(rtol/{NOISE_RTOL_FACTOR:g})| at the third-from-last count and half "
                        "the spread of e read at the step states after the last separation "
                        "(largest of the last three runs), plus δ², δ the largest rigid rotation "
                        "the modal coordinates store relative to the frame (frame drift): the "
                        "linear modal field misses the O(δ²) foreshortening of that rotation, "
                        "a model error that no mode count removes (zero for a free attachment). "
                        "Every run: [appendix](#runs)."),
              Table(("scene", "modes", "family", "n", "e∞ ± error", "rate p",
                     "Δe∞ last dropped", "Δe∞ least squares", "noise (rtol + spread/2 + δ²)",
                     "wall time (s)"),
                    tuple(_fit_row(s) for s in studies(data)), "extrapolation to n → ∞")]
    if data.agreements:
        rows = tuple((a["a"], a["b"], a["difference"], a["combined_error"], a["agree"],
                      a["difference"] <= AGREEMENT_FLOOR) for a in data.agreements)
        blocks += [Heading("Do the free and the rigid attachment converge to the same e∞?",
                           anchor="attachments"),
                   Table(("study A", "study B", "|Δe∞|", "err A + err B",
                          verdict_column(data, "within estimates"),
                          verdict_column(data, f"within {AGREEMENT_FLOOR:g}")), rows)]
        blocks += [Paragraph(_verdict(a, data.settings.quick)) for a in data.agreements]
    for kind in ("axial", "transverse"):
        group = [s for sd in data.scenes if sd.kind == kind for s in (sd.study, sd.fe_study)]
        if group:
            blocks += [Figure(f"convergence-{kind}", data.figure(rf.convergence_figure, group),
                              f"{kind}: e against the mode count; the last {LSQ_WINDOW} counts "
                              "with e∞ ± its error estimate; the distance to e∞"),
                       Figure(f"cost-{kind}", data.figure(rf.cost_figure, group),
                              f"{kind}: wall time per run against the mode count")]
    meshes = [sd.mesh for sd in data.scenes]
    blocks += [Heading("FE modes: convergence in the mesh size", anchor="mesh"),
               Paragraph("e with the same mode count from FE modes on refined uniform meshes "
                         "and from analytic modes (runs: [appendix](#runs)). Fitted slopes of "
                         "|Δe| in h on the three finest meshes: " + "; ".join(
                             f"{m.scene}: {m.rate:.2f}" for m in meshes) + "."),
               Figure("mesh", data.figure(rf.mesh_figure, meshes, data.mode_reports),
                      "left: e with FE modes against h; right: FE frequency errors against h")]
    return Section("convergence", "Convergence in the mode count and the mesh", tuple(blocks))


def runs_appendix(data) -> Section:
    """Every run of the studies, one collapsible table per study."""
    blocks = []
    for s in studies(data):
        rows = tuple((r.count, r.e, abs(r.e - s.extrapolation.e_inf), r.wall_time_s,
                      r.e_spread, r.energy_error, r.steps, r.elements) for r in s.runs)
        blocks.append(Details(f"runs of {s.label}: {len(rows)}", (Table(
            ("n", "e", "|e − e∞|", "wall time (s)", "e spread after", "energy error", "steps",
             "elements"), rows),)))
    for m in (sd.mesh for sd in data.scenes):
        rows = tuple((k, e, d) for k, e, d in zip(m.elements, m.e, m.differences))
        blocks.append(Details(f"mesh runs of {m.scene}: {m.count} {m.element} modes", (Table(
            ("elements", "e (FE modes)", "|e(FE) − e(analytic)|"), rows,
            f"e with {m.count} analytic modes: {number(m.e_analytic)}"),)))
    return Section("runs", "Appendix: every run", tuple(blocks))


def _verdict(a, quick=False):
    if quick:
        text = (f"{a['a']} and {a['b']}: |Δe∞| = {number(a['difference'], 2)}, combined error "
                f"estimate {number(a['combined_error'], 2)} ({SMOKE_TEST}).")
    elif a["agree"]:
        text = (f"{a['a']} and {a['b']}: yes, e∞ agree within their error estimates "
                f"(|Δ| = {number(a['difference'], 2)} ≤ {number(a['combined_error'], 2)}).")
    else:
        floor = "within" if a["difference"] <= AGREEMENT_FLOOR else "NOT within"
        text = (f"{a['a']} and {a['b']}: no, e∞ differ by {number(a['difference'], 2)}, more "
                f"than their combined error estimate {number(a['combined_error'], 2)} ({floor} "
                f"{AGREEMENT_FLOOR:g}).")
    drifts = [d or 0.0 for d in (a.get("frame_drift_a"), a.get("frame_drift_b"))]
    if max(drifts) > 1e-6:
        text += (f" The modal coordinates carry a rigid rotation of up to {number(drifts[0], 2)}"
                 f" rad ({a['a']}) and {number(drifts[1], 2)} rad ({a['b']}) relative to the "
                 "frame. A linear modal field stores such a rotation as a transverse "
                 "displacement without foreshortening, which stretches the body and changes "
                 f"its inertia by O(δ²) ≈ {number(max(drifts) ** 2, 2)}, the order of the "
                 "offset; the estimates include this δ². The attachment whose frame follows "
                 "the body (free) does not carry it.")
    return text


def continuum_section(data) -> Section:
    blocks = []
    for kind, table in data.tables.items():
        rows = tuple((r.route, Estimate(r.e_inf, r.error_estimate), r.detail, r.wall_time_s)
                     for r in table.rows)
        pairs = tuple((p["a"], p["b"], p["difference"], p["combined_error"], p["agree"])
                      for p in table.pairs)
        blocks += [Heading(f"{kind} impact", anchor=f"continuum-{kind}"),
                   Table(("route", "e∞ ± error", "how", "wall time (s)"), rows),
                   Paragraph(f"Spread of e∞ over the routes: {number(table.spread, 3)} "
                             f"({'within' if table.within_floor else 'NOT within'} "
                             f"{AGREEMENT_FLOOR:g}). All pairs within their combined error "
                             f"estimates: {verdict_word(data, table.agree, 'yes', 'no')}."),
                   Details(f"{kind}: every pair of routes ({len(pairs)})", (Table(
                       ("route A", "route B", "|Δe∞|", "err A + err B",
                        verdict_column(data, "agree")), pairs),))]
        blocks += _subset_verdicts(table, data)
    if not data.tables:
        blocks.append(Paragraph("No scene is one of the two reference problems."))
    return Section("continuum", "Continuum references: e∞ from every route", tuple(blocks))


def _subset_verdicts(table, data):
    """Agreement of the routes without the rigid-attachment rows, and without the free."""
    out = []
    for left_out in ("rigid attachment", "free attachment"):
        rows = [r for r in table.rows if left_out not in r.route]
        if len(rows) == len(table.rows) or len(rows) < 2:
            continue
        pairs = agreement(rows)
        values = [r.e_inf for r in rows]
        out.append(Paragraph(f"Without the {left_out} rows: spread "
                             f"{number(max(values) - min(values), 3)}; all pairs within their "
                             "combined estimates: "
                             f"{verdict_word(data, all(p['agree'] for p in pairs), 'yes', 'no')}."))
    return out
