"""Kinematic coefficient of restitution and the rigid-body impulse model (paper §2, §4).

The rigid model of a scene has, per body, the free coordinates among (X, Y, θ) of its
reference point: the centre of mass of a free body, the pin of a pinned one.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from fem_impact.model.bodies import J, FlexibleModel
from fem_impact.results.rigid_equivalent import rigid_equivalent_velocities


@dataclass(frozen=True)
class RigidModel:
    """Rigid-body model at the impact configuration: M q̈ = Bᵀ n F (paper Eqs. 1–5)."""
    mass_matrix: np.ndarray        # diagonal, kg and kg·m²
    incidence: np.ndarray          # B, (2, n_rigid), m and dimensionless
    normal: np.ndarray             # n, unit, into body B of the contact
    labels: tuple                  # "body.vx" / "body.vy" / "body.omega" per coordinate
    columns: dict                  # body name -> (indices in the rigid vector, component ids)


def _reference_point(system, i, q):
    """Reference point of body i's rigid model (global, m) and its inertia (kg·m²)."""
    model, held = system.models[i], system.held(i)
    qs = system.block(i, q)
    if not isinstance(model, FlexibleModel):
        return qs[:2].copy(), model.inertia
    _, _, inertia_origin, cm_offset = model.momenta(qs, np.zeros_like(qs))
    if "x" in held and "theta" not in held:
        return qs[:2].copy(), inertia_origin
    return qs[:2] + cm_offset, inertia_origin - model.mass * cm_offset @ cm_offset


def _components(system, i):
    held = system.held(i)
    if "theta" not in held and "x" in held:
        return (2,)                               # pinned: rotation about the pin only
    return tuple(k for k, c in enumerate(("x", "y", "theta")) if c not in held)


RIGID_MODELS_KEPT = 8           # per structure: q_base and the first touches of recent runs


def rigid_model(system, contact_index: int, q) -> RigidModel:
    """The rigid model of contact `contact_index` at configuration q; a function of the
    structure and q alone, kept per structure for the last few q (`System.structural`)."""
    kept = system.structural("rigid_models", OrderedDict)
    key = (contact_index, q.tobytes())
    model = kept.get(key)
    if model is None:
        model = kept[key] = _rigid_model(system, contact_index, q)
        while len(kept) > RIGID_MODELS_KEPT:
            kept.popitem(last=False)           # the oldest (atomic: safe beside other threads)
    return model


def _rigid_model(system, contact_index: int, q) -> RigidModel:
    contact = system.contacts[contact_index]
    point_a, point_b = contact.points(system.models, q)
    masses, labels, columns, blocks = [], [], {}, []
    for i, name in enumerate(system.names):
        comps = _components(system, i)
        ref, inertia = _reference_point(system, i, q)
        mass = system.models[i].mass
        start = len(masses)
        masses += [(mass, mass, inertia)[k] for k in comps]
        labels += [f"{name}.{('vx', 'vy', 'omega')[k]}" for k in comps]
        columns[name] = (np.arange(start, start + len(comps)), comps)
        block = np.zeros((2, len(comps)))
        for side, point, sign in ((contact.a, point_a, -1.0), (contact.b, point_b, 1.0)):
            if side.body == i:
                full = np.hstack([np.eye(2), (J @ (point - ref))[:, None]])
                block += sign * full[:, comps]
        blocks.append(block)
    return RigidModel(np.diag(masses), np.hstack(blocks), contact.normal(q), tuple(labels), columns)


def rigid_velocities(system, model: RigidModel, q, qd, velocities=None) -> np.ndarray:
    """Rigid-body-equivalent velocities of the flexible state, in the rigid model's order;
    `velocities`: the bodies' `rigid_equivalent_velocities` at (q, q̇), if already known."""
    if velocities is None:
        velocities = rigid_equivalent_velocities(system, q, qd)
    out = np.zeros(len(model.labels))
    for i, name in enumerate(system.names):
        idx, comps = model.columns[name]
        out[idx] = velocities[i][list(comps)]
    return out


def normal_relative_velocity(model: RigidModel, qdot) -> float:
    """nᵀ B q̇: normal velocity of B's contact point relative to A's (m/s); < 0 approaching."""
    return float(model.normal @ model.incidence @ qdot)


def kinematic_restitution(model: RigidModel, qdot_before, qdot_after) -> float:
    """e = −nᵀBq̇⁺ / nᵀBq̇⁻ (paper Eqs. 8, 21; Eqs. 28 and 33 are its special cases)."""
    return -normal_relative_velocity(model, qdot_after) / normal_relative_velocity(model, qdot_before)


def effective_mass(mass_matrix, incidence, normal) -> float:
    """m̂ = [nᵀ B M⁻¹ Bᵀ n]⁻¹ (paper Eq. 13), kg."""
    w = normal @ incidence
    return 1.0 / float(w @ np.linalg.solve(mass_matrix, w))


def rigid_impulse(mass_matrix, incidence, normal, qdot_before, restitution):
    """Velocity jump Δq̇ and impulse I of a rigid impact (paper Eqs. 10–14).

    I = −(1+e) m̂ nᵀBq̇⁻ (N·s) and Δq̇ = M⁻¹ Bᵀ n I.
    """
    w = normal @ incidence
    m_hat = effective_mass(mass_matrix, incidence, normal)
    impulse = -(1.0 + restitution) * m_hat * float(w @ qdot_before)
    return np.linalg.solve(mass_matrix, w * impulse), impulse


def kinetic_energy_loss(mass_matrix, incidence, normal, qdot_before, restitution) -> float:
    """ΔT = ½(1−e²) m̂ q̇⁻ᵀ H q̇⁻ with H = Bᵀ n nᵀ B (paper Eqs. 18, 19), J."""
    w = normal @ incidence
    m_hat = effective_mass(mass_matrix, incidence, normal)
    return 0.5 * (1.0 - restitution**2) * m_hat * float(w @ qdot_before) ** 2
