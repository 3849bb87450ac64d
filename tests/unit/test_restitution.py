"""Rigid-body impulse model (paper Eqs. 6–19) on problems with closed-form answers."""

import numpy as np
import pytest

from fem_impact.results.restitution import effective_mass, kinetic_energy_loss, rigid_impulse

M = np.diag([2.0, 2.0, 0.0, 3.0, 3.0, 0.5])[[0, 1, 3, 4, 5]][:, [0, 1, 3, 4, 5]]
# body i: point mass at the origin (vx, vy); body j: (vx, vy, ω) struck at r = (0, 0.2)
B = np.array([[-1.0, 0.0, 1.0, 0.0, -0.2], [0.0, -1.0, 0.0, 1.0, 0.0]])
n = np.array([1.0, 0.0])


def test_central_collinear_impact_matches_textbook():
    m1, m2, v = 2.0, 3.0, 1.5
    Mc = np.diag([m1, m2])
    Bc = np.array([[-1.0, 1.0], [0.0, 0.0]])
    for e in (0.0, 0.5, 1.0):
        dq, impulse = rigid_impulse(Mc, Bc, n, np.array([v, 0.0]), e)
        after = np.array([v, 0.0]) + dq
        assert after[0] == pytest.approx((m1 - e * m2) * v / (m1 + m2))
        assert after[1] == pytest.approx((1 + e) * m1 * v / (m1 + m2))
        assert impulse == pytest.approx(m2 * after[1])


@pytest.mark.parametrize("e", [0.0, 0.3, 0.8, 1.0])
def test_restitution_and_energy_loss(e):
    qd = np.array([1.0, 0.2, -0.1, 0.0, 0.3])
    dq, impulse = rigid_impulse(M, B, n, qd, e)
    w = n @ B
    assert w @ (qd + dq) == pytest.approx(-e * (w @ qd))           # Eq. 8
    loss = 0.5 * qd @ M @ qd - 0.5 * (qd + dq) @ M @ (qd + dq)       # Eq. 15
    assert loss == pytest.approx(kinetic_energy_loss(M, B, n, qd, e))   # Eq. 19
    assert effective_mass(M, B, n) == pytest.approx(1 / (w @ np.linalg.solve(M, w)))
