"""The peak force of a contact step is the largest value of the collocation's force cubic
on [0, 1] (`kernel.trajectory.cubic_maxima`, critical points in closed form): checked
against the cubic sampled on a fine grid. The sampled maximum is at most the true one and
within |P''| h²/8 of it (h = 1e-4, |P''| = |2c₂ + 6c₃s| ≤ 8 max|c|: 1e-8 max|c|); the test
allows 1e-6 max|c|. Dropping one of the two roots of P' fails it."""

import numpy as np

from fem_impact.solvers.kernel.basis import LAG
from fem_impact.solvers.kernel.trajectory import cubic_maxima


def test_cubic_maxima_match_a_fine_sampling():
    rng = np.random.default_rng(1)
    values = rng.normal(size=(400, 4))
    values[:20, 1:] = values[:20, :1]                  # constant cubics (P' = 0)
    values[20:40, 3] = 2.0 * values[20:40, 2] - values[20:40, 1]   # lower degree
    s = np.linspace(0.0, 1.0, 10_001)
    c = values @ LAG
    sampled = (c[:, :1] + s * (c[:, 1:2] + s * (c[:, 2:3] + s * c[:, 3:4]))).max(axis=1)
    exact = cubic_maxima(values)
    scale = np.abs(c).max(axis=1)
    assert np.all(exact >= sampled - 1e-12 * scale)
    assert np.all(exact - sampled <= 1e-6 * scale)
    inside = exact > np.maximum(c[:, 0], c.sum(axis=1)) + 1e-3 * scale
    assert inside.sum() > 50                           # many maxima are interior points


def test_the_peak_over_steps_reads_only_the_steps_that_can_hold_it():
    """`cubic_peak` evaluates the closed form only where the Lebesgue bound lets a cubic
    exceed the largest node value; it must still be the largest of all rows' maxima, on
    random rows and on a smooth pulse sampled in steps (where the peak lies between nodes),
    exactly (the same closed form on the same rows). LEBESGUE is the nodes' Λ = 1.5 with
    its 0.1 % margin: a Λ below 1.5 could skip the row that holds the peak."""
    from fem_impact.solvers.kernel.basis import NODES
    from fem_impact.solvers.kernel.trajectory import LEBESGUE, cubic_peak
    assert 1.5 <= LEBESGUE <= 1.5015
    rng = np.random.default_rng(3)
    for values in (rng.normal(size=(50, 4)), rng.normal(size=(1, 4))):
        assert cubic_peak(values) == cubic_maxima(values).max()
    for shift in np.linspace(0.0, 1.0, 7):
        starts = (np.arange(40) + shift) / 40.0
        t = starts[:, None] + NODES[None, :] / 40.0
        pulse = np.sin(np.pi * np.clip(t, 0.0, 1.0)) ** 1.5
        assert cubic_peak(pulse) == cubic_maxima(pulse).max()
        assert cubic_peak(pulse) > pulse.max()          # the peak lies inside a step
