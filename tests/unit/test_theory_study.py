"""The theory study's overrides: depth scaling keeps the 1D and plane-stress bodies alike."""

from __future__ import annotations

import math

import pytest

from fem_impact import load_scene
from fem_impact.compare.convergence.theories import reference_depth, theory_overrides, theory_study


def test_depth_scaling_of_the_beam_keeps_i_equal_a_h2_over_12():
    over = theory_overrides("transverse-free", "plane-stress", 0.5, count=4)
    beam = load_scene("transverse-free", over).bodies["beam"]
    assert beam.theory == "plane-stress" and beam.modes.count == 4
    assert beam.second_moment_of_area == pytest.approx(beam.area * beam.height**2 / 12, rel=1e-12)
    assert beam.height == pytest.approx(0.5 * math.sqrt(12 * 2.1e-8 / 1.92e-4), rel=1e-12)
    eb = load_scene("transverse-free", theory_overrides("transverse-free", "1d", 0.5)).bodies["beam"]
    assert eb.second_moment_of_area == beam.second_moment_of_area and eb.theory == "euler-bernoulli"


def test_rod_depth_is_its_diameter_and_the_study_runs():
    assert reference_depth(load_scene("axial-free").bodies["rod"]) == pytest.approx(0.02, rel=1e-12)
    rows = theory_study("axial-free", counts=[6], theories=("1d", "plane-stress"), rtol=1e-6)
    assert [r["theory"] for r in rows] == ["1d", "plane-stress"]
    assert 0.5 < rows[0]["e"] < 0.6 and rows[1]["slenderness"] == pytest.approx(75.0)
    # the 6 lowest modes of the 2 cm strip all bend (the first axial one is the ~10th): the
    # end struck along the axis moves no mode, the rod is rigid and the impact elastic
    assert rows[1]["e"] == pytest.approx(1.0, abs=1e-6)
    with pytest.raises(ValueError, match="theory must be"):
        theory_overrides("axial-free", "timoshenko")
