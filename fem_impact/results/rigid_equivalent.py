"""Rigid-body-equivalent velocities (Part I, docs/model.md §2) and the energy balance.

V_RB = p/m is the velocity of the current centre of mass; ω_RB = H/I with H and I about
the pin for a pinned body and about the centre of mass for a free one. They are the
velocities of the rigid body carrying the same momenta.
"""

from __future__ import annotations

import numpy as np

from fem_impact.model.bodies import J, FlexibleModel, rotation


def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def body_momenta(system, q, qd):
    """Per body, its model's `momenta` (p, H and I about the frame origin, centre-of-mass
    offset) at the full state (q, q̇): evaluated once per state of a System (the initial
    state is asked for by the time scales, the velocities before the impact and the
    conservation check) and read by the rigid-equivalent motion, the energy balance and
    the momentum totals; the arrays returned are shared, not to be changed."""
    key = (q.tobytes(), qd.tobytes())
    known = system.state_values
    momenta = known.get(key)
    if momenta is None:         # kept, and returned as computed: another thread may clear the store
        momenta = [m.momenta(system.block(i, q), system.block(i, qd)) for i, m in enumerate(system.models)]
        if len(known) >= STATES_KEPT:
            known.clear()
        known[key] = momenta
    return momenta


STATES_KEPT = 16


def _rigid_motion(system, i, momenta):
    """(p, H, I) of body i's rigid-equivalent motion from its `momenta`: linear momentum,
    and the angular momentum and moment of inertia about the pin (pinned) or the centre of
    mass (free); H = I = None when θ is held (translation only)."""
    model = system.models[i]
    p, h, inertia, cm_offset = momenta
    held = system.held(i)
    if "theta" in held:
        return p, None, None
    if "x" in held:                       # pinned at the frame origin
        return p, h, inertia
    return p, h - _cross(cm_offset, p), inertia - model.mass * cm_offset @ cm_offset


def _velocity(system, i, momenta):
    p, h, inertia = _rigid_motion(system, i, momenta)
    v = p / system.models[i].mass
    return np.array([v[0], v[1], 0.0 if h is None else h / inertia])


def rigid_equivalent_velocity(system, i, q, qd):
    """[vx, vy, ω] of body i: centre-of-mass velocity p/m (m/s) and ω_RB = H/I (rad/s)."""
    return _velocity(system, i, system.models[i].momenta(system.block(i, q), system.block(i, qd)))


def rigid_equivalent_velocities(system, q, qd, momenta=None):
    """`rigid_equivalent_velocity` of every body, one momenta evaluation per body
    (`momenta`: `body_momenta` at (q, q̇), if already known)."""
    momenta = body_momenta(system, q, qd) if momenta is None else momenta
    return [_velocity(system, i, m) for i, m in enumerate(momenta)]


def _rigid_kinetic(system, i, momenta):
    p, h, inertia = _rigid_motion(system, i, momenta)
    translation = 0.5 * p @ p / system.models[i].mass
    if h is None:
        return translation
    if "x" in system.held(i):             # rotation about the pin is the whole motion
        return 0.5 * h * h / inertia
    return translation + 0.5 * h * h / inertia


def rigid_kinetic_energy(system, i, q, qd):
    """Kinetic energy of the rigid-body-equivalent motion of body i (J)."""
    return _rigid_kinetic(system, i, system.models[i].momenta(system.block(i, q), system.block(i, qd)))


def linear_momentum(system, q, qd, momenta=None):
    """Total linear momentum (kg·m/s); `momenta`: `body_momenta` at (q, q̇), if known."""
    momenta = body_momenta(system, q, qd) if momenta is None else momenta
    return sum(m[0] for m in momenta)


def angular_momentum(system, q, qd, point=(0.0, 0.0), momenta=None):
    """Total angular momentum about a fixed point (kg·m²/s); `momenta` as in
    `linear_momentum`."""
    momenta = body_momenta(system, q, qd) if momenta is None else momenta
    total = 0.0
    for i, (p, h, _, _) in enumerate(momenta):
        total += h + _cross(system.block(i, q)[:2] - np.asarray(point), p)
    return total


def energy_balance(system, y, contact_state=None, momenta=None):
    """Energy terms in J: rigid kinetic, vibration kinetic, strain, contact (elastic, held
    in the contact), gravity potential, dissipated (modal damping), plastic work and viscous
    (contact damping) and their total. `contact_state` = (law codes, law parameters,
    memories, viscous energy so far) for laws other than Hertz (fem_impact.contact.laws);
    `momenta`: `body_momenta` at the state, if already known."""
    q, qd = system.full(y)
    kinetic = system.kinetic_energy(q, qd)
    momenta = body_momenta(system, q, qd) if momenta is None else momenta
    rigid = sum(_rigid_kinetic(system, i, m) for i, m in enumerate(momenta))
    strain = sum(m.strain_energy(system.block(i, q)) for i, m in enumerate(system.models)
                 if isinstance(m, FlexibleModel))
    plastic, viscous = 0.0, 0.0
    if contact_state is None:
        contact = system.contact_energy(q)
    else:
        contact, plastic, viscous = contact_ledger(system, q, *contact_state)
    potential = 0.0
    if system.effects["gravity"]:
        for i, model in enumerate(system.models):
            cm = momenta[i][3]
            potential -= model.mass * system.gravity @ (system.block(i, q)[:2] + cm)
    terms = dict(rigid_kinetic=rigid, vibration_kinetic=kinetic - rigid, strain=strain,
                 contact=contact, gravity_potential=potential, dissipated=float(y[-1]),
                 plastic_work=plastic, viscous=viscous)
    terms["total"] = sum(terms.values())
    return {k: float(v) for k, v in terms.items()}


def contact_ledger(system, q, codes, params, memory, viscous):
    """(elastic energy held in the contacts, plastic work so far, viscous work so far) in J."""
    from fem_impact.contact import laws
    elastic = plastic = 0.0
    for k, c in enumerate(system.contacts):
        gamma = c.indentation(system.models, q)
        elastic += laws.elastic_energy(codes[k], params[k], gamma, memory[k])
        plastic += laws.plastic_work(codes[k], params[k], memory[k])
    return elastic, plastic, float(viscous)


def vibration_energy(system, i, q, qd):
    """Energy of body i not carried by its rigid-equivalent motion (J)."""
    model = system.models[i]
    if not isinstance(model, FlexibleModel):
        return 0.0
    qs, qds = system.block(i, q), system.block(i, qd)
    kinetic = model.kinetic_energy(qs, qds)
    return kinetic - rigid_kinetic_energy(system, i, q, qd) + model.strain_energy(qs)


def rigid_content(model: FlexibleModel, held, theta0: float):
    """The rigid motions hidden in the modal coordinates, by ρA-weighted projection.

    Fields are the free rigid motions of the body in its frame: translations along the
    free global axes ("t", local direction) and the rotation about the frame origin
    ("r", field [0, x]). Returns (fields, C) with C (len(fields), n): the rigid-motion
    amplitudes (m, rad) carried by modal coordinates q are C q.
    """
    A0 = rotation(theta0)
    fields = [("t", A0.T[:, k]) for k, c in enumerate(("x", "y")) if c not in held]
    if "theta" not in held:
        fields.append(("r", None))
    gram = np.zeros((len(fields), len(fields)))
    proj = np.zeros((len(fields), model.n))
    for r, (kr, ar) in enumerate(fields):
        proj[r] = ar @ model.sbar if kr == "t" else model.m_theta_f
        for s, (ks, as_) in enumerate(fields):
            if kr == ks == "t":
                gram[r, s] = model.mass * ar @ as_
            elif kr == ks == "r":
                gram[r, s] = model.inertia_origin
            else:
                gram[r, s] = (ar if kr == "t" else as_)[1] * model.first_moment0
    return fields, (np.linalg.solve(gram, proj) if fields else np.zeros((0, model.n)))


def frame_drift(system, i, q) -> float:
    """Rotation (rad) of body i relative to its frame carried by its modal coordinates.

    The modal deformation field is linear, so a rigid rotation δ stored in q stretches the
    body by O(δ²) (no foreshortening): e from such a frame carries an error of that order.
    A free attachment keeps δ ≈ 0; a clamped (rigid) attachment does not.
    """
    row = frame_drift_row(system, i)
    return 0.0 if row is None else float(row @ system.block(i, q)[3:])


def frame_drift_row(system, i):
    """The linear functional of body i's modal coordinates that `frame_drift` evaluates
    (None when the body has no modes or θ is held)."""
    model = system.models[i]
    if not isinstance(model, FlexibleModel) or "theta" in system.held(i):
        return None
    return rigid_content(model, system.held(i), system.theta0[i])[1][-1]


def reference_point_velocity(system, i, q, qd, material, material_y=0.0):
    """Velocity of material point (x, y) moving rigidly with body i's frame (Ṙ + θ̇ J A x̄)."""
    model = system.models[i]
    qs, qds = system.block(i, q), system.block(i, qd)
    if not isinstance(model, FlexibleModel):
        return qds[:2].copy()
    return qds[:2] + qds[2] * (J @ rotation(qs[2]) @ np.array([material, material_y]))
