"""The report's "Where Euler–Bernoulli stops": the paper's pendulum and rod under each body
theory, against mode count and slenderness (issue 19 item 4).

* The pendulum (transverse-free) under Euler–Bernoulli, Timoshenko and plane stress, from
  `compare.theories` (docs/timoshenko.md §6): slenderness changes at a fixed
  Euler–Bernoulli model (ρA and EI kept, r = s·r₀, so plane stress gets the depth
  h = √12·r and the thickness area/h). e_EB is then one number per mode count and every
  difference from it is what the other theory adds.
* The rod (axial-free) under the bar and plane stress, from `compare.convergence.theories`
  (docs/plane-stress.md): the depth scaled by s (the bar has none: one e per count),
  symmetric modes (the axial impact moves no other), the contact over the end face. Beam
  theories do not apply to an axial impact.
* Where they part ways: |e − e_1D| at the largest count against L/h: the sampled depths
  where it is at least `PART_WAYS` and where below, and a fit C (h/L)^p over them (the
  differences need not follow one power: plane stress adds the contact's face compliance).

Everything is computed once per settings and code (`compare.report.cache`, kind "theories").
"""

from __future__ import annotations

import math

import numpy as np

from fem_impact import load_scene
from fem_impact.compare.convergence.runs import flexible_body
from fem_impact.compare.report import cache as artefacts
from fem_impact.compare.report.document import Section
from fem_impact.compare.report.format import Figure, Heading, Paragraph, Table, number

PENDULUM, ROD = "transverse-free", "axial-free"
PART_WAYS = 1e-3          # |Δe| at which two theories are said to part ways
RTOL = 1e-8               # the integrator's error stays far below the differences shown
SQRT12 = math.sqrt(12.0)  # a rectangle's depth per radius of gyration
MODULES = ("fem_impact.compare.report.theories", "fem_impact.compare.theories",
           "fem_impact.compare.convergence.theories")


def study_settings(quick: bool) -> dict:
    """Mode counts and depth scales of the study (each scene's own count is added)."""
    if quick:
        return {"pendulum_counts": (10,), "pendulum_scales": (1.0, 0.25),
                "rod_counts": (), "rod_scales": (1.0, 2.0)}
    return {"pendulum_counts": (15, 60, 120), "pendulum_scales": (1.0, 0.5, 0.25, 0.125),
            "rod_counts": (60, 120), "rod_scales": (1.0, 2.0, 4.0)}


def _with_paper_count(scene, counts):
    paper = load_scene(scene)
    count = paper.bodies[flexible_body(paper)].modes.count
    return tuple(sorted(set(counts) | {count})), count


def pendulum_rows(counts, scales, rtol=RTOL) -> list:
    """{theory, count, scale, slenderness L/h, e, top frequency, wall time} per run."""
    from fem_impact.compare.theories import theory_study
    runs = theory_study(PENDULUM, counts, scales, ("euler-bernoulli", "timoshenko", "plane-stress"), rtol)
    return [{"theory": r.theory, "count": r.count, "scale": r.scale,
             "slenderness": r.slenderness / SQRT12, "e": r.e,
             "top_frequency": r.highest_frequency, "wall_time_s": r.wall_time_s} for r in runs]


def rod_rows(counts, scales, rtol=RTOL) -> list:
    """The same rows for the rod: the bar once per count, plane stress per scale."""
    from fem_impact.compare.convergence.theories import theory_study
    name = flexible_body(load_scene(ROD))
    bar = theory_study(ROD, counts, (1.0,), ("1d",), rtol)
    plane = theory_study(ROD, counts, scales, ("plane-stress",), rtol,
                         plane_extra=(f"bodies.{name}.modes.symmetric=true",))
    return [{**r, "theory": "bar" if r["theory"] == "1d" else r["theory"]} for r in bar + plane]


def compute(quick: bool) -> dict:
    s = study_settings(quick)
    pc, p_paper = _with_paper_count(PENDULUM, s["pendulum_counts"])
    rc, r_paper = _with_paper_count(ROD, s["rod_counts"])
    return {"pendulum": pendulum_rows(pc, s["pendulum_scales"]), "pendulum_paper_count": p_paper,
            "rod": rod_rows(rc, s["rod_scales"]), "rod_paper_count": r_paper}


def differences(rows, reference: str) -> list:
    """Rows of the other theories with `difference` = e − e_reference at the same count."""
    ref = {r["count"]: r["e"] for r in rows if r["theory"] == reference}
    return [{**r, "difference": r["e"] - ref[r["count"]]} for r in rows
            if r["theory"] != reference and r["count"] in ref]


def parting(rows, reference: str, theory: str):
    """Where |e − e_reference| at the largest count falls below PART_WAYS over the depths:
    {count, apart (largest L/h sampled with |Δe| ≥ PART_WAYS, or None), together (smallest
    L/h sampled above it, or None), exponent p, constant C and slenderness L/h where
    C (h/L)^p = PART_WAYS of the fit over all depths (None with fewer than two depths or a
    zero difference)}, or None without runs of `theory`."""
    diffs = [d for d in differences(rows, reference) if d["theory"] == theory]
    if not diffs:
        return None
    top = max(d["count"] for d in diffs)
    pts = sorted((d["slenderness"], abs(d["difference"])) for d in diffs if d["count"] == top)
    apart = max((x for x, v in pts if v >= PART_WAYS), default=None)
    together = min((x for x, _ in pts if apart is None or x > apart), default=None)
    out = {"count": top, "apart": apart, "together": together, "exponent": None,
           "constant": None, "slenderness": None}
    if len(pts) >= 2 and min(v for _, v in pts) > 0.0:
        p, log_c = np.polyfit(np.log([1.0 / x for x, _ in pts]), np.log([v for _, v in pts]), 1)
        c = math.exp(log_c)
        out.update(exponent=float(p), constant=c,
                   slenderness=float((c / PART_WAYS) ** (1.0 / p)) if p > 0 else math.inf)
    return out


def _paper(rows, reference, count):
    """{theory: e − e_reference} at the scene's own count and depth (scale 1)."""
    return {d["theory"]: d["difference"] for d in differences(rows, reference)
            if d["count"] == count and d["scale"] == 1.0}


def artefacts_of(quick) -> list:
    """The section's one cached artefact, to compute beside the runs (`compute(side=...)`)."""
    key = artefacts.artifact_key("theories", ("theories", study_settings(quick), RTOL), modules=MODULES)
    return [artefacts.Artefact("theories", key, compute, (quick,))]


def _cached(data, quick):
    if data.store is None:
        return compute(quick)
    return data.store.artefact(artefacts_of(quick)[0])


def _signed(value):
    return f"{value:+.1e}"


def _validity_text(study):
    p_count, r_count = study["pendulum_paper_count"], study["rod_paper_count"]
    pend = _paper(study["pendulum"], "euler-bernoulli", p_count)
    rod = _paper(study["rod"], "bar", r_count)
    e_eb = next(r["e"] for r in study["pendulum"] if r["theory"] == "euler-bernoulli" and r["count"] == p_count)
    e_bar = next(r["e"] for r in study["rod"] if r["theory"] == "bar" and r["count"] == r_count)
    pend_h = next(r["slenderness"] for r in study["pendulum"] if r["scale"] == 1.0)
    rod_h = next(r["slenderness"] for r in study["rod"] if r["theory"] != "bar" and r["scale"] == 1.0)
    worst = max(abs(v) for v in pend.values())
    return (f"A mode's half-wavelength, about L/n, reaches the depth at n ≈ L/h: {pend_h:.0f} modes "
            f"on the pendulum, {rod_h:.0f} on the rod. At the paper's settings the pendulum "
            f"(L/h = {pend_h:.1f}, {p_count} modes) has e_EB = {number(e_eb)}; Timoshenko differs "
            f"by {_signed(pend['timoshenko'])} and plane stress by {_signed(pend['plane-stress'])}, "
            f"so the paper's Euler–Bernoulli e of the pendulum holds to about {number(worst, 2)} "
            f"({100 * worst / e_eb:.1f} % of e). The two thicker theories "
            f"{'agree' if pend['timoshenko'] * pend['plane-stress'] > 0 else 'disagree'} on the "
            "sign (plane stress also spreads the contact over the depth and has the face's own "
            f"compliance, docs/plane-stress.md). The rod (L/h = {rod_h:.0f}, {r_count} modes) has "
            f"e_bar = {number(e_bar)}, and plane stress differs by {_signed(rod['plane-stress'])}: "
            "at the paper's settings the bar's e holds to that.")


def _parting_words(fit):
    if fit["apart"] is None:
        where = f"below {PART_WAYS:g} at every depth studied (from L/h = {fit['together']:.3g})"
    elif fit["together"] is None:
        where = f"at least {PART_WAYS:g} at every depth studied (up to L/h = {fit['apart']:.3g})"
    else:
        where = (f"at least {PART_WAYS:g} up to L/h = {fit['apart']:.3g}, below it from "
                 f"{fit['together']:.3g}")
    if fit["exponent"] is not None:
        where += (f" (a fit over the depths: {number(fit['constant'], 2)}·(h/L)^"
                  f"{fit['exponent']:.2f}, {PART_WAYS:g} at L/h = {number(fit['slenderness'], 3)})")
    return where


def _parting_text(study):
    out = []
    for scene, rows, ref, theories in (("pendulum", study["pendulum"], "euler-bernoulli",
                                        ("timoshenko", "plane-stress")),
                                       ("rod", study["rod"], "bar", ("plane-stress",))):
        for theory in theories:
            fit = parting(rows, ref, theory)
            if fit is not None:
                out.append(f"{scene}, {theory} against {ref} ({fit['count']} modes): |Δe| is "
                           + _parting_words(fit))
    return "; ".join(out)


def _table(rows, reference, frequencies=True):
    """Rows (theory, modes, L/h, e, e − e_1D (0 for the 1D theory itself)[, top ω], wall time)."""
    diffs = {(d["theory"], d["count"], d["scale"]): d["difference"] for d in differences(rows, reference)}
    out = []
    for r in sorted(rows, key=lambda r: (r["theory"] != reference, r["theory"], -r["slenderness"], r["count"])):
        diff = 0.0 if r["theory"] == reference else diffs[(r["theory"], r["count"], r["scale"])]
        out.append((r["theory"], r["count"], r["slenderness"], r["e"], diff)
                   + ((r["top_frequency"],) if frequencies else ()) + (r["wall_time_s"],))
    return tuple(out)


def theories_section(data, quick) -> Section:
    study = _cached(data, quick)
    from fem_impact.compare.report import figures as rf
    png = data.figure(rf.theories_figure, study, PART_WAYS)
    headers = ("theory", "modes", "L/h", "e", "e − e_1D", "top ω (rad/s)", "wall time (s)")
    rod_headers = headers[:5] + headers[6:]
    blocks = (
        Paragraph("Euler–Bernoulli kinematics hold while a mode's wavelength is long against "
                  "the depth; the convergence studies take the modes far past that. The same "
                  "scenes under Timoshenko beams (shear and rotary inertia, docs/timoshenko.md) "
                  "and plane stress (a 2D continuum, docs/plane-stress.md) say by how much. "
                  "Pendulum: slenderness changed at a fixed Euler–Bernoulli model (ρA, EI kept, "
                  "depth h = √12·r scaled), so e_EB is one number per mode count. Rod: the depth "
                  "of the plane-stress strip scaled (the bar has none), symmetric modes. "
                  f"rtol {RTOL:g}."),
        Paragraph(_validity_text(study)),
        Paragraph("Where they part ways, at the largest count: "
                  + (_parting_text(study) or "no runs") + "."),
        Figure("theories", png, "e against the mode count at the paper's depth; |e − e_1D| "
               "against L/h at the largest count"),
        Heading("The pendulum under each theory", anchor="theories-pendulum"),
        Table(headers, _table(study["pendulum"], "euler-bernoulli"), "transverse-free, e_1D = Euler–Bernoulli"),
        Heading("The rod under each theory", anchor="theories-rod"),
        Table(rod_headers, _table(study["rod"], "bar", frequencies=False), "axial-free, e_1D = the bar"),
    )
    return Section("theories", "Where Euler–Bernoulli stops", blocks)
