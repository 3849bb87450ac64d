"""Event location on the dense output, including a contact shorter than one step."""

import numpy as np
import pytest

from fem_impact.solvers.scipy_ivp import integrate


def test_contact_start_and_end_located_exactly():
    """A mass at speed v hits a linear spring wall at x = 0: contact lasts π/ω."""
    omega, v = 50.0, 1.0
    rhs = lambda y, active: np.array([y[1], -omega**2 * y[0] if active[0] else 0.0])
    traj = integrate(rhs, lambda y: np.array([y[0]]), np.array([-0.1, v]), 1.0,
                     rtol=1e-10, atol=1e-12, initially_active=(False,))
    starts = [t for t, _, d, _ in traj.events if d > 0]
    ends = [t for t, _, d, _ in traj.events if d < 0]
    assert starts[0] == pytest.approx(0.1 / v, rel=1e-10)
    assert ends[0] - starts[0] == pytest.approx(np.pi / omega, rel=1e-9)


def test_brief_overlap_inside_one_step_is_not_missed():
    """γ(t) = a − (t − 0.5)² is positive only on a window far shorter than the step."""
    width = 1e-3
    rhs = lambda y, active: np.array([1.0, 0.0])
    switching = lambda y: np.array([(width / 2) ** 2 - (y[0] - 0.5) ** 2])
    traj = integrate(rhs, switching, np.array([0.0, 0.0]), 1.0, rtol=1e-6, atol=1e-9,
                     initially_active=(False,), max_step=0.3)
    kinds = [d for _, _, d, _ in traj.events]
    assert kinds == [1, -1]
    assert traj.events[0][0] == pytest.approx(0.5 - width / 2, abs=1e-9)
