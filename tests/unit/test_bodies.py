"""Floating-frame inertia of a flexible body: symmetry and the power identity of Q_v."""

import numpy as np
import pytest

from fem_impact import load_scene
from fem_impact.bodies import flexible_model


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
