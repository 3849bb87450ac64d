"""The report's opening section: per scene e at its own mode count, e∞ ± error, the
truncation error of that count and the verdict against the continuum references.

Every number comes from the `ReportData`; the verdict is the same test as the continuum
table's: two e∞ agree if |Δe∞| ≤ the sum of their error estimates. A quick report
(`--quick`, reduced sizes) gives no verdict: its comparisons are labelled SMOKE_TEST.
"""

from __future__ import annotations

from fem_impact.compare.references.continuum import study_estimate
from fem_impact.compare.report.document import Section
from fem_impact.compare.report.format import Estimate, Paragraph, Table, estimate, number

SMOKE_TEST = "smoke test, not a validation"
QUICK_NOTE = ("This is a quick report (--quick): reduced mode counts and meshes, to check that "
              "the report runs. It is a smoke test, not a validation: its comparisons are "
              "labelled so instead of giving verdicts. Run `fem-impact report` without "
              "--quick for the validation.")


def verdict_column(data, name: str) -> str:
    """A table column of verdicts: in a quick report, labelled a smoke test."""
    return f"{name} ({SMOKE_TEST})" if data.settings.quick else name


def verdict_word(data, agree: bool, yes: str = "agree", no: str = "differ") -> str:
    """`yes` or `no` for a full report; SMOKE_TEST for a quick one."""
    if data.settings.quick:
        return SMOKE_TEST
    return yes if agree else no


def reference_rows(table, studies) -> list:
    """The rows of a continuum table that are not modal studies (full FE, wave)."""
    modal = {study_estimate(s).route for s in studies}
    return [r for r in table.rows if r.route not in modal]


def verdict(sd, data) -> str:
    """One sentence: does the scene's e∞ agree with each continuum reference?"""
    table = data.tables.get(sd.problem) if sd.problem else None
    if table is None:
        return "no continuum reference for this scene ([convergence](#convergence))"
    ours = study_estimate(sd.study)
    studies = [s for x in data.scenes if x.problem == sd.problem for s in (x.study, x.fe_study)]
    agree, differ, measured = [], [], []
    for ref in reference_rows(table, studies):
        diff = abs(ours.e_inf - ref.e_inf)
        bound = ours.error_estimate + ref.error_estimate
        name = ref.route.split(" (")[0]
        measured.append(f"|Δe∞| = {number(diff, 2)} from the {name} (estimates {number(bound, 2)})")
        if diff <= bound:
            agree.append(name)
        else:
            differ.append(f"{name} by {number(diff, 2)} (> {number(bound, 2)})")
    link = f"[{sd.problem} table](#continuum-{sd.problem})"
    if data.settings.quick:
        return f"{SMOKE_TEST}: {'; '.join(measured)} ({link})"
    if not differ:
        return f"agrees with the {' and the '.join(agree)} within the estimates ({link})"
    text = "differs from the " + "; from the ".join(differ)
    if agree:
        text += f"; agrees with the {' and the '.join(agree)}"
    return f"{text} ({link})"


def summary_section(data) -> Section:
    rows = []
    for sd in data.scenes:
        spec = sd.scene.bodies[sd.study.body].modes
        fit = sd.study.extrapolation
        rows.append((sd.scene.name, f"{spec.count} {spec.source} {spec.family}",
                     float(sd.result_dict["e"]), Estimate(fit.e_inf, fit.error_estimate),
                     abs(float(sd.result_dict["e"]) - fit.e_inf), verdict(sd, data)))
    blocks = [Paragraph(QUICK_NOTE)] if data.settings.quick else []
    blocks += [Paragraph("Each scene as given (its own mode count), the limit e∞ of e for n → ∞ "
                        "from the analytic-mode study ([convergence](#convergence)), how far "
                        "the scene's count is from it, and whether e∞ agrees with the "
                        "references that have no modal truncation ([continuum "
                        "references](#continuum))."),
              Table(("scene", "modes", "e (scene's count)", "e∞ ± error",
                     "truncation error |e − e∞|", "verdict"), tuple(rows))]
    for kind, table in data.tables.items():
        lo, hi = min(r.e_inf for r in table.rows), max(r.e_inf for r in table.rows)
        blocks.append(Paragraph(
            f"{kind.capitalize()} impact: {len(table.rows)} routes, e∞ from "
            f"{estimate(lo, table.spread, False)} to {estimate(hi, table.spread, False)} "
            f"(spread {number(table.spread, 2)}); "
            f"every pair within its combined estimate: {verdict_word(data, table.agree, 'yes', 'no')} "
            f"([{kind} table](#continuum-{kind}))."))
    for a in data.agreements:
        blocks.append(Paragraph(
            f"{a['a']} and {a['b']}: |Δe∞| = {number(a['difference'], 2)}, combined estimate "
            f"{number(a['combined_error'], 2)}: {verdict_word(data, a['agree'])} "
            "([attachments](#attachments))."))
    return Section("summary", "Summary", tuple(blocks))
