"""Equations of motion of a scene: M(q) q̈ = Q_v + Q_elastic + Q_gravity − Σ F_k ∂γ_k/∂q.

Held reference coordinates are eliminated (kept at their initial values). Each effect is
assembled only when the scene calls for it (see `resolve_effects`). The terms themselves are
in `fem_impact.model.equations`; each body's constant modal block is eliminated, so a right-hand
side costs O(n).
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from fem_impact.model import equations, motion
from fem_impact.model.equations import rotation
from fem_impact.model.bodies import FlexibleModel, flexible_model, model_is_pure, rigid_body_model
from fem_impact.contact.hertz import hertz_energy
from fem_impact.model.contact_geometry import ContactModel, Side
from fem_impact.errors import SceneError
from fem_impact.scene.description import EFFECTS, FlexibleBody, Scene
from fem_impact.scene.loading import GROUND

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
    # what depends on the structure only (every field but qd_base): shared by the systems
    # `build_system` makes of scenes that differ in initial velocities alone; not an init
    # field, so `dataclasses.replace` (another model, another q_base) starts an empty one
    _structural: dict = field(default_factory=dict, init=False, repr=False, compare=False)
    # values at states of this system's run, keyed on the state (`body_momenta`)
    state_values: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def structural(self, key, build):
        """`build()` once per structure (`key` names it): for values that depend on the
        models, positions, contacts and effects of the system, never on its velocities."""
        store = self._structural
        if key not in store:
            store[key] = build()
        return store[key]

    @property
    def nfree(self):
        return len(self.free)

    @property
    def constant_mass(self):
        """True when M does not depend on the configuration (no inertia effect simulated)."""
        return not (self.effects["deformation_dependent_inertia"] or self.effects["rotation_dependent_inertia"])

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
        """Per body (fixed per scene): slice, model, flexible, θ moves, θ₀, free reference
        indices (local) and the positions of its free coordinates in the reduced vector."""
        return self.structural("plan", self._build_plan)

    def _build_plan(self):
        position = {int(j): k for k, j in enumerate(self.free)}
        out = []
        for i, (o, m) in enumerate(zip(self.offsets, self.models)):
            local = [j for j in range(m.ndof) if o + j in position]
            ref = np.array([j for j in local if j < 3], dtype=np.int64)
            out.append((slice(o, o + m.ndof), m, isinstance(m, FlexibleModel),
                        "theta" not in self.held(i), self.theta0[i], ref,
                        np.array([position[o + j] for j in local], dtype=np.int64)))
        return tuple(out)

    @cached_property
    def layout(self):
        """The scene as flat arrays for `fem_impact.model.motion` (and the kernel)."""
        from fem_impact.model.layout import build_layout
        return self.structural("layout", lambda: build_layout(self))._replace(qd_base=self.qd_base.copy())

    def inertia_rows(self, i, q, qd=None):
        """(M_rr, M_rf, Q_v) of flexible body i with the scene's effects."""
        s, model, _, turning, theta0, _, _ = self._plan[i]
        eff = self.effects
        moving = qd is not None and eff["quadratic_velocity"] and turning
        return model.inertia_rows(q[s], qd[s] if moving else None, eff["deformation_dependent_inertia"],
                                  eff["rotation_dependent_inertia"], theta0)

    def rhs(self, y, active):
        q, qd = self.full(y)
        nc = len(self.contacts)
        qdd = motion.accelerations(self.layout, q, qd, np.zeros(nc), True, np.asarray(active),
                                   np.zeros(nc), np.zeros(nc))
        return np.concatenate([y[self.nfree:2 * self.nfree], qdd, [self.dissipation_rate(qd)]])

    def dissipation_rate(self, qd):
        if not self.effects["modal_damping"]:
            return 0.0
        return sum((m.c_diag * self.block(i, qd)[3:]) @ self.block(i, qd)[3:]
                   for i, m in enumerate(self.models) if isinstance(m, FlexibleModel))

    def kinetic_energy(self, q, qd):
        """½ q̇ᵀ M(q) q̇ (J), with the scene's inertia effects; where they leave M constant,
        from M formed once (the equations' sum costs ten times the product)."""
        if self.constant_mass:
            M = self.structural("mass_matrix", lambda: self.mass_matrix(self.q_base))
            return 0.5 * float(qd @ M @ qd)
        return motion.kinetic_energy(self.layout, q, qd)

    def mass_matrix(self, q):
        """The dense full M(q) (checks and tests; the equations never form it)."""
        N = q.shape[0]
        M = np.zeros((N, N))
        for i, (s, model, flexible, *_) in enumerate(self._plan):
            if flexible:
                M_rr, M_rf, _ = self.inertia_rows(i, q)
                M[s, s] = equations.flexible_mass_matrix(M_rr, M_rf, model.m_diag)
            else:
                M[s, s] = model.mass_matrix(q[s])
        return M

    def indentations(self, y):
        q, _ = self.full(y)
        return np.array([c.indentation(self.models, q) for c in self.contacts])

    def indentation_rates(self, y):
        q, qd = self.full(y)
        return np.array([c.indentation_gradient(self.models, q)[1] @ qd for c in self.contacts])

    def contact_energy(self, q):
        return sum(float(hertz_energy(c.indentation(self.models, q), c.stiffness)) for c in self.contacts)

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


# structures (scenes but for their velocities) `build_system` keeps: at most this many, and
# while the sum of their squared reduced sizes N² stays within the budget (a clamped frame's
# form holds dense N × N matrices: 4e6 is one of 2000 coordinates, ~32 MB each)
STRUCTURES_KEPT = 32
STRUCTURE_BUDGET = 4_000_000
_STRUCTURES = OrderedDict()
_LOCK = threading.Lock()
_VELOCITIES = ("velocity", "angular_velocity")


def structure_key(scene: Scene):
    """What a System depends on besides the bodies' initial velocities, as a hashable key;
    None when the scene cannot be kept: a flexible body whose model is built anew each time
    (`bodies.model_is_pure`: FE modes read files) or a field that is not hashable."""
    bodies = []
    for name, body in scene.bodies.items():
        if isinstance(body, FlexibleBody) and not model_is_pure(body):
            return None
        bodies.append((name, type(body), tuple(v for k, v in vars(body).items() if k not in _VELOCITIES)))
    key = (tuple(bodies), tuple(scene.contacts.items()), tuple(scene.gravity), tuple(scene.effects.items()))
    try:
        hash(key)
    except TypeError:
        return None
    return key


def build_system(scene: Scene) -> System:
    """The System of a scene. Scenes that differ only in the bodies' initial velocities (a
    loop over `simulate`, a sweep over velocities) share one structure: its models, checks
    and `System.structural` values are built once (the last STRUCTURES_KEPT kept)."""
    key = structure_key(scene)
    with _LOCK:
        template = _STRUCTURES.get(key) if key is not None else None
        if template is not None:
            _STRUCTURES.move_to_end(key)
    if template is None:
        system = _assemble(scene)
        if key is not None:
            _keep(key, system)
        return system
    system = replace(template, scene=scene, qd_base=_initial_velocities(scene, template.models))
    object.__setattr__(system, "_structural", template._structural)
    return system


def _keep(key, system):
    with _LOCK:
        _STRUCTURES[key] = system
        while len(_STRUCTURES) > 1 and (len(_STRUCTURES) > STRUCTURES_KEPT or sum(
                s.nfree ** 2 for s in _STRUCTURES.values()) > STRUCTURE_BUDGET):
            _STRUCTURES.popitem(last=False)


def _initial_velocities(scene: Scene, models):
    qd0 = []
    for body, model in zip(scene.bodies.values(), models):
        qd0 += [*body.velocity, body.angular_velocity] + [0.0] * (model.ndof - 3)
    return np.array(qd0)


def _assemble(scene: Scene) -> System:
    names = tuple(scene.bodies)
    models, offsets, q0, free, theta0 = [], [], [], [], []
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
        free += [offset + j for j in range(model.ndof) if j >= 3 or _COORDS[j] not in held]
        offset += model.ndof
    q0 = np.array(q0)
    contacts = tuple(_contact_model(c, names, models, offsets, q0) for c in scene.contacts.values())
    applicable, effects = resolve_effects(scene, models)
    system = System(scene, names, tuple(models), tuple(offsets), np.array(free), q0,
                    _initial_velocities(scene, models), contacts, effects, applicable,
                    np.array(scene.gravity), tuple(theta0))
    _check_mass_matrix(system)
    return system


def reference_inertia_margins(system: System):
    """Per flexible body with free reference rows: the smallest eigenvalue of its Schur
    complement S = M_rr − M_rf M_ff⁻¹ M_fr at t = 0, scaled by diag(M_rr) (1 for decoupled
    modes; it tends to 0 as clamped-frame modes become complete). M is positive definite
    iff every margin is positive."""
    out = {}
    for i, (s, model, flexible, _, _, ref, _) in enumerate(system._plan):
        if flexible and len(ref):
            M_rr, M_rf, _ = system.inertia_rows(i, system.q_base)
            m_rf = M_rf[ref]
            schur = M_rr[np.ix_(ref, ref)] - (m_rf / model.m_diag) @ m_rf.T
            scale = np.sqrt(np.diag(M_rr)[ref])
            out[system.names[i]] = float(np.linalg.eigvalsh(schur / np.outer(scale, scale))[0])
    return out


def _check_mass_matrix(system: System):
    for name, margin in reference_inertia_margins(system).items():
        if margin > 1e-13:
            continue
        body = system.scene.bodies[name]
        if isinstance(body, FlexibleBody) and body.moment_of_inertia is not None:
            exact = body.mass_per_length * body.length**3 / 3
            raise SceneError(f"bodies.{name}.moment_of_inertia",
                             f"the mass matrix is not positive definite (the reference inertia left "
                             f"beside the modes, scaled, is {margin:.3g}): the given I_O = "
                             f"{body.moment_of_inertia:.6g} kg·m² is below what the modes carry; the body "
                             f"itself has ρA·L³/3 = {exact:.6g}. Remove the field to derive I_O from the geometry.")
        raise SceneError(f"bodies.{name}", f"the mass matrix is not positive definite (scaled reference "
                         f"inertia beside the modes {margin:.3g}); check mass, moment of inertia and mode count")


def _contact_model(contact, names, models, offsets, q0) -> ContactModel:
    sides = []
    for name in contact.bodies:
        if name == GROUND:
            sides.append(None)
            continue
        i = names.index(name)
        flexible = isinstance(models[i], FlexibleModel)
        if not flexible:
            sides.append(Side(i, offsets[i], models[i].ndof, None, label=name))
            continue
        # the point faces the other body: outward along n on A, against it on B (frame axes)
        outward = rotation(q0[offsets[i] + 2]).T @ np.array(contact.normal)
        x, y, shape = models[i].contact_point(contact.position, outward if not sides else -outward)
        label = f"{name}'s point at x = {x:g} m" + (f", y = {y:g} m" if y else "")
        sides.append(Side(i, offsets[i], models[i].ndof, x, shape=shape, label=label, material_y=y))
    if None in sides:
        other = sides[1 - sides.index(None)]
        point = (np.array(contact.ground_point) if contact.ground_point is not None else
                 models[other.body].point(q0[other.offset:other.offset + other.ndof], other.material,
                                          y=other.material_y)[0])
        sides[sides.index(None)] = Side(None, 0, 0, None, point)
    b = sides[1]
    theta_b0 = q0[b.offset + 2] if b.body is not None else 0.0
    return ContactModel(contact.name, sides[0], sides[1], np.array(contact.normal),
                        contact.stiffness, contact.surface, theta_b0)
