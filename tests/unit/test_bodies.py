"""Floating-frame inertia of a flexible body: symmetry and the power identity of Q_v."""

import numpy as np
import pytest

from fem_impact import load_scene
from fem_impact.model.bodies import flexible_model
from fem_impact.modal import gauss_rule


@pytest.fixture(scope="module")
def coupled():
    """A free beam with both bending and axial modes (so the gyroscopic G term exists)."""
    scene = load_scene("free-beam", ['bodies.beam.axial_modes={family="bar-free-free", count=4}',
                                     "bodies.beam.modes.count=5"])
    return flexible_model(scene.bodies["beam"])


def _state(model, seed):
    rng = np.random.default_rng(seed)
    q = np.concatenate([[0.01, -0.02, 0.3], 1e-3 * rng.standard_normal(model.n)])
    qd = np.concatenate([[0.5, -0.2, 7.0], 0.3 * rng.standard_normal(model.n)])
    return q, qd


def test_mass_matrix_symmetric_positive(coupled):
    q, _ = _state(coupled, 0)
    M = coupled.mass_matrix(q)
    assert np.allclose(M, M.T, atol=0)
    assert np.linalg.eigvalsh(M).min() > 0


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_quadratic_velocity_does_no_work(coupled, seed):
    """Lagrange: q̇ᵀQ_v = −½ q̇ᵀṀq̇, so free motion conserves T. Ṁ by central differences."""
    q, qd = _state(coupled, seed)
    h = 1e-6
    m_dot = (coupled.mass_matrix(q + h * qd) - coupled.mass_matrix(q - h * qd)) / (2 * h)
    _, q_v = coupled.inertia(q, qd)
    lhs, rhs = qd @ q_v, -0.5 * qd @ m_dot @ qd
    assert lhs == pytest.approx(rhs, rel=1e-6, abs=1e-9 * abs(qd @ coupled.mass_matrix(q) @ qd))


@pytest.mark.parametrize("seed", [4, 5])
def test_quadratic_velocity_matches_lagrange(coupled, seed):
    """Q_v = −Ṁq̇ + ∂T/∂q, both sides by finite differences of M."""
    q, qd = _state(coupled, seed)
    h = 1e-6
    m_dot = (coupled.mass_matrix(q + h * qd) - coupled.mass_matrix(q - h * qd)) / (2 * h)
    grad_t = np.array([
        0.5 * qd @ (coupled.mass_matrix(q + h * e) - coupled.mass_matrix(q - h * e)) @ qd / (2 * h)
        for e in np.eye(len(q))])
    _, q_v = coupled.inertia(q, qd)
    expected = -m_dot @ qd + grad_t
    assert np.allclose(q_v, expected, rtol=1e-5, atol=1e-7 * np.abs(expected).max())


@pytest.mark.parametrize("seed", [6, 7])
def test_inertia_is_that_of_the_material_points(coupled, seed):
    """T = ½∫ρA|ṙ|², p = ∫ρA ṙ, H = ∫ρA (r − R)×ṙ, I(q) = ∫ρA|r − R|² and the centre of
    mass, with r(x) and ṙ(x) = J(x)q̇ from the point kinematics (mode shapes only), must
    be what the invariants (S̄, s_x, m_θf, M_ff, the axial–bending G) give, for a turning,
    stretched and bent beam. Gauss quadrature resolves the highest wavenumber: 1e-10.
    The power identity above cannot see a wrong sign of G (or of A S̄), which conserves a
    wrong energy; this test can."""
    q, qd = _state(coupled, seed)
    x, w = gauss_rule(coupled.length, max(ms.wavenumbers[-1] for ms in coupled.modes))
    rho_a = coupled.mass / coupled.length
    kinetic, p, h, inertia, moment = 0.0, np.zeros(2), 0.0, 0.0, np.zeros(2)
    for xi, wi in zip(x, w):
        r, jac = coupled.point(q, xi)
        v, arm, dm = jac @ qd, r - q[:2], rho_a * wi
        kinetic += 0.5 * dm * v @ v
        p += dm * v
        h += dm * (arm[0] * v[1] - arm[1] * v[0])
        inertia += dm * arm @ arm
        moment += dm * arm
    assert 0.5 * qd @ coupled.mass_matrix(q) @ qd == pytest.approx(kinetic, rel=1e-10)
    p_model, h_model, inertia_model, cm_model = coupled.momenta(q, qd)
    np.testing.assert_allclose(p_model, p, rtol=1e-10, atol=1e-12 * np.abs(p).max())
    assert h_model == pytest.approx(h, rel=1e-10)
    assert inertia_model == pytest.approx(inertia, rel=1e-10)
    np.testing.assert_allclose(cm_model, moment / coupled.mass, rtol=1e-10, atol=1e-14)
