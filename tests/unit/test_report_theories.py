"""The report's "Where Euler–Bernoulli stops" (compare.report.theories): the fit of where
theories part ways, the pendulum's fixed-EB slenderness, the section and its cache."""

import math
from types import SimpleNamespace

import pytest

from fem_impact.compare.convergence.runs import RunCache
from fem_impact.compare.report import theories as th
from fem_impact.compare.report.cache import Artifacts
from fem_impact.compare.report.format import Figure, Paragraph, Table

pytestmark = pytest.mark.timeout(120)


def _rows(reference, theory, law, slender=(5.0, 10.0, 20.0), count=30, e_ref=0.5):
    rows = [{"theory": reference, "count": count, "scale": 1.0, "slenderness": slender[0], "e": e_ref,
             "top_frequency": 2e5, "wall_time_s": 0.1}]
    rows += [{"theory": theory, "count": count, "scale": slender[0] / s, "slenderness": s,
              "e": e_ref + law(1.0 / s), "top_frequency": 1e5 / s, "wall_time_s": 0.1} for s in slender]
    return rows


def test_parting_brackets_the_depths_and_recovers_a_power_law():
    rows = _rows("euler-bernoulli", "timoshenko", lambda d: 0.3 * d ** 2, slender=(5.0, 10.0, 20.0, 40.0))
    fit = th.parting(rows, "euler-bernoulli", "timoshenko")
    # 0.3/L_h²: 1.2e-2, 3.0e-3, 7.5e-4, 1.9e-4 -> apart up to 10, together from 20
    assert (fit["apart"], fit["together"], fit["count"]) == (10.0, 20.0, 30)
    assert fit["exponent"] == pytest.approx(2.0, rel=1e-12)
    assert fit["constant"] == pytest.approx(0.3, rel=1e-12)
    assert fit["slenderness"] == pytest.approx(math.sqrt(0.3 / th.PART_WAYS), rel=1e-12)
    # the sign of the difference does not matter; one depth brackets but is not a fit
    minus = th.parting(_rows("bar", "plane-stress", lambda d: -0.3 * d ** 2), "bar", "plane-stress")
    assert minus["exponent"] == pytest.approx(2.0, rel=1e-12)
    one = th.parting(_rows("bar", "plane-stress", lambda d: d, slender=(5.0,)), "bar", "plane-stress")
    assert (one["apart"], one["together"], one["exponent"]) == (5.0, None, None)
    assert th.parting(rows, "euler-bernoulli", "plane-stress") is None


def test_pendulum_study_keeps_euler_bernoulli_fixed_and_thinner_beams_approach_it():
    rows = th.pendulum_rows((4,), (1.0, 0.25), rtol=1e-6)
    eb = [r for r in rows if r["theory"] == "euler-bernoulli"]
    assert len(eb) == 1 and eb[0]["slenderness"] == pytest.approx(6.9007, rel=1e-4)   # L/√(12 I/A)
    diffs = {(d["theory"], d["scale"]): abs(d["difference"]) for d in th.differences(rows, "euler-bernoulli")}
    assert set(diffs) == {(t, s) for t in ("timoshenko", "plane-stress") for s in (1.0, 0.25)}
    for theory in ("timoshenko", "plane-stress"):
        assert diffs[(theory, 0.25)] < 0.5 * diffs[(theory, 1.0)]


def _study():
    pend = (_rows("euler-bernoulli", "timoshenko", lambda d: 0.2 * d ** 2, slender=(6.9, 13.8))
            + _rows("euler-bernoulli", "plane-stress", lambda d: -0.9 * d ** 2, slender=(6.9, 13.8))[1:])
    rod = _rows("bar", "plane-stress", lambda d: -0.08 * d ** 2, slender=(75.0, 37.5))
    return {"pendulum": pend, "pendulum_paper_count": 30, "rod": rod, "rod_paper_count": 30}


def test_section_states_the_paper_settings_validity_from_the_study(monkeypatch):
    calls = []
    monkeypatch.setattr(th, "compute", lambda quick: calls.append(quick) or _study())
    data = SimpleNamespace(store=Artifacts(RunCache()), figure=lambda draw, *a: draw(*a))
    section = th.theories_section(data, True)
    again = th.theories_section(data, True)
    assert calls == [True] and again == section                      # the second one is cached
    assert section.title == "Where Euler–Bernoulli stops"
    text = " ".join(b.text for b in section.blocks if isinstance(b, Paragraph))
    # plane stress's −0.9 (h/L)² at L/h = 6.9 is the larger: 0.9/6.9² = 0.0189
    assert "holds to about 0.019" in text and f"{-0.08 / 75 ** 2:+.1e}" in text
    # |Δe| = C (h/L)² at L/h 6.9 and 13.8: 4.2e-3, 1.05e-3 (0.2) and 1.9e-2, 4.7e-3 (0.9),
    # at least 1e-3 at both; the rod's 0.08 (h/L)² at 37.5 and 75 is below it at both
    assert text.count("at least 0.001 at every depth studied (up to L/h = 13.8)") == 2
    assert "below 0.001 at every depth studied (from L/h = 37.5)" in text
    # the fit: 1e-3 at L/h = √(C/1e-3): 14.1 (0.2), 30.0 (0.9), 8.94 (0.08)
    assert all(f"0.001 at L/h = {x}" in text for x in ("14.1", "30.0", "8.94"))
    (figure,) = [b for b in section.blocks if isinstance(b, Figure)]
    assert figure.png.startswith(b"\x89PNG")
    pend_table = [b for b in section.blocks if isinstance(b, Table)][0]
    assert len(pend_table.rows) == 5
