"""Equations of motion of a scene: M(q) q̈ = Q_v + Q_elastic + Q_gravity − Σ F_k ∂γ_k/∂q.

Held reference coordinates are eliminated (kept at their initial values). Each effect is
assembled only when the scene calls for it (see `resolve_effects`); with no
configuration-dependent inertia the mass matrix is factored once.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.linalg import cho_factor, cho_solve

from fem_impact.bodies import FlexibleModel, flexible_model, rigid_body_model
from fem_impact.contact import hertz_energy, hertz_force
from fem_impact.contact_geometry import ContactModel, Side
from fem_impact.errors import SceneError
from fem_impact.scene import EFFECTS, FlexibleBody, Scene
from fem_impact.scene_io import GROUND

_COORDS = ("x", "y", "theta")


@dataclass(frozen=True)
class System:
    scene: Scene
    names: tuple
    models: tuple
    offsets: tuple
    free: np.ndarray                 # indices of free full coordinates
    q_base: np.ndarray               # full coordinates at t = 0
    qd_base: np.ndarray
    contacts: tuple
    effects: dict                    # effect -> simulated (bool)
    applicable: dict                 # effect -> the scene has the term at all
    gravity: np.ndarray
    theta0: tuple
    mass_factor: object              # Cholesky factor of the constant reduced M, or None

    @property
    def nfree(self):
        return len(self.free)

    @cached_property
    def free_block(self):
        return np.ix_(self.free, self.free)

    def full(self, y):
        q, qd = self.q_base.copy(), self.qd_base.copy()
        q[self.free] = y[:self.nfree]
        qd[self.free] = y[self.nfree:2 * self.nfree]
        return q, qd

    def block(self, i, v):
        return v[self.offsets[i]:self.offsets[i] + self.models[i].ndof]

    def held(self, i):
        return self.scene.bodies[self.names[i]].held

    @cached_property
    def _plan(self):
        """Per body: its slice, model, whether flexible, whether θ moves (fixed per scene)."""
        return tuple((slice(o, o + m.ndof), m, isinstance(m, FlexibleModel),
                      "theta" not in self.held(i), self.theta0[i],
                      not {"x", "y"} <= set(self.held(i)))
                     for i, (o, m) in enumerate(zip(self.offsets, self.models)))

    def _inertia(self, q, qd=None):
        """Assembled full M and (with qd) the quadratic-velocity forces of all bodies."""
        N = q.shape[0]
        M, q_v = np.zeros((N, N)), np.zeros(N)
        eff = self.effects
        deformation, rotation_terms = eff["deformation_dependent_inertia"], eff["rotation_dependent_inertia"]
        quadratic = qd is not None and eff["quadratic_velocity"]
        for s, model, flexible, turning, theta0, translating in self._plan:
            if flexible:
                M[s, s], qv = model.inertia(q[s], qd[s] if quadratic and turning else None,
                                            deformation, rotation_terms, theta0, translating)
                if qv is not None:
                    q_v[s] = qv
            else:
                M[s, s] = model.mass_matrix(q[s])
        return M, q_v

    def mass_matrix(self, q):
        return self._inertia(q)[0]

    def applied_forces(self, q, qd, active):
        """Elastic, damping, gravity and contact generalized forces (full coordinates)."""
        Q = np.zeros(q.shape[0])
        eff = self.effects
        for s, model, flexible, *_ in self._plan:
            if flexible:
                Q[s][3:] += model.elastic_force(q[s], qd[s], eff["modal_damping"])
            if eff["gravity"]:
                Q[s] += model.gravity_force(q[s], self.gravity)
        for k, contact in enumerate(self.contacts):
            if active[k]:
                gamma, grad = contact.indentation_gradient(self.models, q)
                Q -= hertz_force(gamma, contact.stiffness) * grad
        return Q

    @cached_property
    def _blocks(self):
        """Per body, for block elimination: slice, model, flexible, free reference indices
        (local), their and the modal coordinates' positions in the reduced vector, and
        M_ff⁻¹ (constant for every flexible body)."""
        position = {int(j): k for k, j in enumerate(self.free)}
        out = []
        for (s, model, flexible, *_), offset in zip(self._plan, self.offsets):
            ref = np.array([j for j in range(3) if offset + j in position], dtype=int)
            ref_pos = np.array([position[offset + j] for j in ref], dtype=int)
            modal_pos = np.arange(position.get(offset + 3, 0), position.get(offset + 3, 0) + model.ndof - 3)
            inverse = np.linalg.inv(model.m_ff) if flexible else None
            constant = None
            if flexible and list(ref) == [2] and not model.coupled:
                # a pinned body: M_θf = m_θf is constant, so M_ff⁻¹ m_θf and m_θfᵀ M_ff⁻¹ m_θf are too
                x_r = inverse @ model.m_theta_f
                constant = (x_r[:, None], float(model.m_theta_f @ x_r))
            out.append((s, model, flexible, ref, ref_pos, modal_pos, inverse, constant))
        return tuple(out)

    def _block_accelerations(self, q, qd, Q):
        """q̈ by eliminating each body's modal block: M_ff is constant, so only the ≤ 3
        reference rows are solved per call (Schur complement S = M_rr − M_rf M_ff⁻¹ M_fr).
        Bodies couple only through the contact forces already in Q."""
        eff = self.effects
        quadratic = eff["quadratic_velocity"]
        qdd = np.empty(self.nfree)
        for (s, model, flexible, ref, ref_pos, modal_pos, inverse, constant), plan in zip(self._blocks, self._plan):
            if not flexible:
                qdd[ref_pos] = Q[s][ref] / model.mass_matrix(q[s]).diagonal()[ref]
                continue
            turning, theta0, translating = plan[3], plan[4], plan[5]
            M, qv = model.inertia(q[s], qd[s] if quadratic and turning else None,
                                  eff["deformation_dependent_inertia"], eff["rotation_dependent_inertia"],
                                  theta0, translating)
            Qb = Q[s] + qv if qv is not None else Q[s]
            x_q = inverse @ Qb[3:]
            if constant is not None:
                x_r, coupling = constant
                a = (Qb[2] - model.m_theta_f @ x_q) / (M[2, 2] - coupling)
                qdd[ref_pos] = a
                qdd[modal_pos] = x_q - x_r[:, 0] * a
            elif len(ref):
                m_rf = M[ref, 3:]
                x_r = inverse @ m_rf.T
                schur = M[np.ix_(ref, ref)] - m_rf @ x_r
                a_r = np.linalg.solve(schur, Qb[ref] - m_rf @ x_q)
                qdd[ref_pos] = a_r
                qdd[modal_pos] = x_q - x_r @ a_r
            else:
                qdd[modal_pos] = x_q
        return qdd

    def rhs(self, y, active):
        q, qd = self.full(y)
        Q = self.applied_forces(q, qd, active)
        if self.mass_factor is not None:
            if self.effects["quadratic_velocity"]:
                Q += self._inertia(q, qd)[1]
            qdd = cho_solve(self.mass_factor, Q[self.free])
        else:
            qdd = self._block_accelerations(q, qd, Q)
        return np.concatenate([y[self.nfree:2 * self.nfree], qdd, [self.dissipation_rate(qd)]])

    def dissipation_rate(self, qd):
        if not self.effects["modal_damping"]:
            return 0.0
        return sum(self.block(i, qd)[3:] @ m.c_ff @ self.block(i, qd)[3:]
                   for i, m in enumerate(self.models) if isinstance(m, FlexibleModel))

    def indentations(self, y):
        q, _ = self.full(y)
        return np.array([c.indentation(self.models, q) for c in self.contacts])

    def indentation_rates(self, y):
        q, qd = self.full(y)
        return np.array([c.indentation_gradient(self.models, q)[1] @ qd for c in self.contacts])

    def contact_energy(self, q):
        return sum(float(hertz_energy(c.indentation(self.models, q), c.stiffness)) for c in self.contacts)

    def stiffness_matrix(self):
        """Reduced modal stiffness (N/m), zero on the reference coordinates."""
        N = len(self.q_base)
        K = np.zeros((N, N))
        for i, model in enumerate(self.models):
            if isinstance(model, FlexibleModel):
                s = slice(self.offsets[i] + 3, self.offsets[i] + model.ndof)
                K[s, s] = model.k_ff
        return K[self.free_block]

    def linear_part(self):
        """Modes of (M(q₀), K) in the reduced coordinates, for exponential methods."""
        from fem_impact.exponential import LinearPart
        return LinearPart.from_matrices(self.mass_matrix(self.q_base)[self.free_block],
                                        self.stiffness_matrix())

    def initial_state(self):
        return np.concatenate([self.q_base[self.free], self.qd_base[self.free], [0.0]])


def resolve_effects(scene: Scene, models):
    """Which effects the scene has at all (applicable) and which are simulated."""
    turning = [isinstance(m, FlexibleModel) and "theta" not in scene.bodies[m.name].held for m in models]
    translating_and_turning = [t and len(set(scene.bodies[m.name].held) & {"x", "y"}) < 2
                               for t, m in zip(turning, models)]
    applicable = {
        "rotation_dependent_inertia": any(translating_and_turning),
        "quadratic_velocity": any(turning),
        "deformation_dependent_inertia": any(turning),
        "gravity": any(g != 0.0 for g in scene.gravity),
        "modal_damping": any(s.damping_ratio > 0 for b in scene.bodies.values()
                             if isinstance(b, FlexibleBody) for s in b.mode_specs),
    }
    simulated = {k: applicable[k] and scene.effects[k] is not False for k in EFFECTS}
    return applicable, simulated


def build_system(scene: Scene) -> System:
    names = tuple(scene.bodies)
    models, offsets, q0, qd0, free, theta0 = [], [], [], [], [], []
    offset = 0
    for name in names:
        body = scene.bodies[name]
        model = flexible_model(body) if isinstance(body, FlexibleBody) else rigid_body_model(body)
        held = body.held
        if "theta" not in held and len(set(held) & {"x", "y"}) == 1:
            raise SceneError(f"bodies.{name}.held", 'hold both "x" and "y" (a pin) or neither '
                             "when theta is free")
        models.append(model)
        offsets.append(offset)
        theta0.append(body.angle)
        q0 += [*body.position, body.angle] + [0.0] * (model.ndof - 3)
        qd0 += [*body.velocity, body.angular_velocity] + [0.0] * (model.ndof - 3)
        free += [offset + j for j in range(model.ndof) if j >= 3 or _COORDS[j] not in held]
        offset += model.ndof
    q0, qd0 = np.array(q0), np.array(qd0)
    contacts = tuple(_contact_model(c, names, models, offsets, q0) for c in scene.contacts.values())
    applicable, effects = resolve_effects(scene, models)
    system = System(scene, names, tuple(models), tuple(offsets), np.array(free), q0, qd0,
                    contacts, effects, applicable, np.array(scene.gravity), tuple(theta0), None)
    factor = _check_mass_matrix(system)
    constant = not any(effects[k] for k in ("deformation_dependent_inertia", "rotation_dependent_inertia"))
    if constant:
        object.__setattr__(system, "mass_factor", factor)
    return system


def _check_mass_matrix(system: System):
    M = system.mass_matrix(system.q_base)[system.free_block]
    try:
        factor = cho_factor(M)
        scale = np.sqrt(np.diag(M))
        smallest = np.linalg.eigvalsh(M / np.outer(scale, scale))[0]
        if smallest > 1e-13:
            return factor
    except np.linalg.LinAlgError:
        smallest = -1.0
    for name in system.names:
        body = system.scene.bodies[name]
        if isinstance(body, FlexibleBody) and body.moment_of_inertia is not None:
            exact = body.mass_per_length * body.length**3 / 3
            raise SceneError(f"bodies.{name}.moment_of_inertia",
                             f"the mass matrix is not positive definite (smallest scaled eigenvalue "
                             f"{smallest:.3g}): the given I_O = {body.moment_of_inertia:.6g} kg·m² is "
                             f"below what the modes carry; the body itself has ρA·L³/3 = {exact:.6g}. "
                             "Remove the field to derive I_O from the geometry.")
    raise SceneError("bodies", f"the mass matrix is not positive definite (smallest scaled eigenvalue "
                     f"{smallest:.3g}); check masses, moments of inertia and mode counts")


def _contact_model(contact, names, models, offsets, q0) -> ContactModel:
    sides = []
    for name in contact.bodies:
        if name == GROUND:
            sides.append(None)
            continue
        i = names.index(name)
        flexible = isinstance(models[i], FlexibleModel)
        material = contact.position if flexible else None
        shape = models[i].shape_matrix(material) if flexible else None
        sides.append(Side(i, offsets[i], models[i].ndof, material, shape=shape))
    if None in sides:
        other = sides[1 - sides.index(None)]
        point = (np.array(contact.ground_point) if contact.ground_point is not None else
                 models[other.body].point(q0[other.offset:other.offset + other.ndof], other.material)[0])
        sides[sides.index(None)] = Side(None, 0, 0, None, point)
    b = sides[1]
    theta_b0 = q0[b.offset + 2] if b.body is not None else 0.0
    return ContactModel(contact.name, sides[0], sides[1], np.array(contact.normal),
                        contact.stiffness, contact.surface, theta_b0)
