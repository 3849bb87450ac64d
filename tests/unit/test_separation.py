"""The separated-for-good bound: deviation of a material point from rigid-equivalent motion."""

import numpy as np
import pytest

from fem_impact import load_scene
from fem_impact.model.bodies import flexible_model
from fem_impact.solvers.separation import deviation_shapes


def test_free_modes_are_pure_deviation():
    """Free–free modes carry no momentum, so their rigid projection vanishes."""
    beam = flexible_model(load_scene("free-beam").bodies["beam"])
    dev = deviation_shapes(beam, (), 0.19, 0.0)
    assert np.allclose(dev, beam.shape_matrix(0.19), atol=1e-12)


def test_clamped_free_bar_end_moves_only_with_the_mean():
    """φ(0) = 0, so the struck end deviates from the centre-of-mass motion by −m_Rf/m."""
    rod = flexible_model(load_scene("axial-rigid").bodies["rod"])
    dev = deviation_shapes(rod, ("y", "theta"), 0.0, 0.0)
    assert dev[0] == pytest.approx(-rod.sbar[0] / rod.mass, rel=1e-12)


def test_cantilever_deviation_removes_rotation_about_the_pin():
    beam = flexible_model(load_scene("transverse-rigid").bodies["beam"])
    dev = deviation_shapes(beam, ("x", "y"), 0.19, 0.0)
    expected = beam.shape_matrix(0.19)[1] - 0.19 * beam.m_theta_f / beam.inertia_origin
    assert dev[1] == pytest.approx(expected, rel=1e-12, abs=1e-14)
