"""Body models for the planar floating frame: inertia from the mode-set invariants.

Each body has full coordinates [X, Y, θ, q...]: (X, Y) the frame origin (the centre of
mass of a rigid body, the material end x = 0 of a flexible one), θ the frame angle and q
the modal coordinates (m). Held coordinates are removed later by `fem_impact.model.system`.

Notation (docs/model.md §1): u = x̄ + S q is the position of a material point in the frame,
c = ∫ρA u dx the first moment (kg·m), A = A(θ) the rotation and J the 90° rotation.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, fields

import numpy as np

from fem_impact.model import equations as eq
from fem_impact.model.equations import rotation  # noqa: F401 (A(θ), with J, for the callers of bodies)
from fem_impact.errors import SceneError
from fem_impact.modal import analytic_modes
from fem_impact.scene.description import FlexibleBody, ModeSpec, RigidBody
from fem_impact.scene.theories import builder, theory_family

J = np.array([[0.0, -1.0], [1.0, 0.0]])


def build_modes(spec: ModeSpec, length: float, path: str, body: FlexibleBody = None):
    """The mode set a scene asks for: analytic, or FE twins from `modal.fe_modes`; a beam
    set under theory = "timoshenko" (`body`) is the Timoshenko family of its attachment."""
    try:
        family = spec.family
        if body is not None and not family.startswith("bar"):
            family = theory_family(family, body.theory)
        if family.startswith("timoshenko"):
            return _timoshenko_modes(spec, family, length, body)
        if spec.source == "analytic":
            return analytic_modes(spec.family, spec.count, length)
        from fem_impact.modal import fe_modes
        return fe_modes(spec.family, spec.count, length, element=spec.element,
                        elements=spec.elements, mesh=spec.mesh, mass=spec.mass)
    except ValueError as exc:
        raise SceneError(path, str(exc)) from None


def _timoshenko_modes(spec, family, length, body):
    r, e = body.radius_of_gyration, body.shear_ratio
    if spec.source == "analytic":
        from fem_impact.modal.timoshenko import timoshenko_modes
        return timoshenko_modes(family, spec.count, length, r, e)
    from fem_impact.modal.fe_timoshenko import fe_timoshenko_modes
    return fe_timoshenko_modes(family, spec.count, length, r, e, elements=spec.elements)


@dataclass(frozen=True)
class RigidBodyModel:
    """A rigid body about its centre of mass: M = diag(m, m, I)."""
    name: str
    mass: float
    inertia: float                  # about the centre of mass, kg·m²
    ndof: int = 3
    modes: tuple = ()

    def mass_matrix(self, q, deformation=True, rotation_terms=True, theta0=0.0):
        return np.diag([self.mass, self.mass, self.inertia])

    def gravity_force(self, q, g):
        return np.array([self.mass * g[0], self.mass * g[1], 0.0])

    def momenta(self, q, qd):
        """(p (kg·m/s), H about the reference point (kg·m²/s), I about it, cm offset)."""
        return self.mass * qd[:2], self.inertia * qd[2], self.inertia, np.zeros(2)

    def point(self, q, material=None, shape=None, y=0.0):
        return eq.rigid_point(q)

    def kinetic_energy(self, q, qd):
        return 0.5 * (self.mass * qd[:2] @ qd[:2] + self.inertia * qd[2] ** 2)


@dataclass(frozen=True)
class FlexibleModel:
    """Inertia and stiffness of a flexible body, assembled once from the invariants.

    The modes are orthonormal, so the modal mass, stiffness and damping are diagonal
    (`m_diag`, `k_diag`, `c_diag`); the equations themselves are in `fem_impact.model.equations`.
    """
    name: str
    mass: float
    length: float
    first_moment0: float            # ∫ρA x dx, kg·m
    inertia_origin: float           # I_O = ∫ρA x² dx about x = 0 (or the override), kg·m²
    modes: tuple                    # ModeSets: bending first (if any), then axial
    kinds: tuple                    # "axial"/"bending" per mode set
    sbar: np.ndarray                # (2, n) ∫ρA S dx
    s_x: np.ndarray                 # (n,) ∫ρA x̄ᵀS dx (axial first moments)
    m_theta_f: np.ndarray           # (n,) ∫ρA x φ_b dx (bending first moments)
    m_diag: np.ndarray              # (n,) modal masses ∫ρA φᵢ², kg
    k_diag: np.ndarray              # (n,) modal stiffnesses, N/m
    c_diag: np.ndarray              # (n,) modal damping 2ζω m, N·s/m
    gyro: np.ndarray                # (n, n) ∫ρA SᵀJS dx (axial–bending), (0, 0) if uncoupled

    @property
    def n(self):
        return self.m_diag.shape[0]

    @property
    def coupled(self):
        """True when axial and bending modes coexist (the gyroscopic G ≠ 0)."""
        return len(self.modes) == 2

    @property
    def ndof(self):
        return 3 + self.n

    @property
    def frequencies(self):
        """Natural frequencies of the modes in a fixed frame, rad/s."""
        return np.sqrt(self.k_diag / self.m_diag)

    def set_frequencies(self) -> list:
        """`frequencies` split by mode set (in the order of `modes`), rad/s."""
        ends = np.cumsum([ms.count for ms in self.modes])
        return np.split(self.frequencies, ends[:-1])

    def shape_matrix(self, x: float, y: float = 0.0) -> np.ndarray:
        """S(x): (2, n) local displacement per modal coordinate at material point x (a 1D
        body's section moves as its mid-line point: y is not used)."""
        rows = np.zeros((2, self.n))
        start = 0
        for modes, kind in zip(self.modes, self.kinds):
            rows[0 if kind == "axial" else 1, start:start + modes.count] = modes.shape([x])[:, 0]
            start += modes.count
        return rows

    def first_moment(self, q, deformation=True):
        c = np.array([self.first_moment0, 0.0])
        return c + self.sbar @ q if deformation else c

    def inertia_rows(self, q, qd=None, deformation=True, rotation_terms=True, theta0=0.0):
        """(M_rr, M_rf, Q_v) of `fem_impact.model.equations.flexible_inertia`; Q_v = 0 without qd."""
        quadratic = qd is not None
        return eq.flexible_inertia(q, qd if quadratic else q, self.mass, self.first_moment0,
                                   self.inertia_origin, self.sbar, self.s_x, self.m_theta_f,
                                   self.m_diag, self.gyro, self.coupled, deformation,
                                   rotation_terms, theta0, quadratic)

    def inertia(self, q, qd=None, deformation=True, rotation_terms=True, theta0=0.0):
        """Dense M(q) and (with qd) the quadratic-velocity forces Q_v (docs/model.md §1)."""
        M_rr, M_rf, q_v = self.inertia_rows(q, qd, deformation, rotation_terms, theta0)
        return eq.flexible_mass_matrix(M_rr, M_rf, self.m_diag), (q_v if qd is not None else None)

    def mass_matrix(self, q, deformation=True, rotation_terms=True, theta0=0.0):
        return self.inertia(q, None, deformation, rotation_terms, theta0)[0]

    def kinetic_energy(self, q, qd):
        M_rr, M_rf, _ = self.inertia_rows(q)
        return eq.flexible_kinetic_energy(M_rr, M_rf, self.m_diag, qd)

    def elastic_force(self, q, qd, damping=True):
        """-K q - C q̇ on the modal coordinates (N)."""
        return eq.elastic_force(q, qd, self.k_diag, self.c_diag, damping)

    def gravity_force(self, q, g):
        return eq.flexible_gravity_force(q, self.mass, self.first_moment0, self.sbar, np.asarray(g, float))

    def momenta(self, q, qd):
        """(p, H about the frame origin, I about it, centre-of-mass offset from the origin)."""
        M_rr, M_rf, _ = self.inertia_rows(q)
        gen = M_rr @ qd[:3] + M_rf @ qd[3:]
        # M_rθ = A J c and J commutes with A, so the offset A c / m = Jᵀ M_rθ / m
        return gen[:2], gen[2], M_rr[2, 2], np.array([M_rr[1, 2], -M_rr[0, 2]]) / self.mass

    def point(self, q, x, shape=None, y=0.0):
        """Global position of material point (x, y) and its Jacobian (2, 3+n).

        shape: S(x, y) if already known (contacts evaluate it once)."""
        return eq.flexible_point(q, x, self.shape_matrix(x, y) if shape is None else shape, y)

    def mode_summary(self):
        """What `run --json` lists under modes.BODY: one entry per mode set, with its
        natural frequencies (rad/s)."""
        return [{"family": ms.family, "theory": ms.theory, "count": ms.count,
                 "source": ms.source, "description": ms.description,
                 "frequencies_rad_s": list(omega)}
                for ms, omega in zip(self.modes, self._frequency_lists)]

    @functools.cached_property
    def _frequency_lists(self):
        """`set_frequencies` as lists of floats, once per model (`mode_summary` copies them)."""
        return tuple(omega.tolist() for omega in self.set_frequencies())

    def contact_point(self, position, outward):
        """(x, y, S) of the contact point at material coordinate `position`: the mid-line."""
        return float(position), 0.0, self.shape_matrix(position)

    def strain_energy(self, q):
        return 0.5 * (self.k_diag * q[3:]) @ q[3:]


def rigid_body_model(body: RigidBody) -> RigidBodyModel:
    return RigidBodyModel(body.name, body.mass, body.moment_of_inertia)


LINE_THEORIES = ("bar", "euler-bernoulli", "timoshenko")


def flexible_model(body: FlexibleBody) -> FlexibleModel:
    """The FlexibleModel of a body under its theory (`fem_impact.scene.theories`). A line body
    whose modes are all analytic is a pure function of its (frozen, hashable) description,
    so the same body gives the same read-only model: a loop over `simulate` of one scene,
    or a sweep that varies anything but this body, builds it once (FE modes read mesh
    files, and other theories may be plugged in: those are built every time)."""
    if model_is_pure(body):
        return _analytic_line_model(body)
    return builder(body.theory)(body)


def model_is_pure(body: FlexibleBody) -> bool:
    """True when `flexible_model(body)` depends on the description alone (a line body of
    analytic modes), so it may be built once and shared."""
    return body.theory in LINE_THEORIES and all(s.source == "analytic" for s in body.mode_specs)


@functools.lru_cache(maxsize=64)
def _analytic_line_model(body: FlexibleBody) -> FlexibleModel:
    model = builder(body.theory)(body)
    for f in fields(model):
        value = getattr(model, f.name)
        if isinstance(value, np.ndarray):
            value.flags.writeable = False             # shared by every caller of the cache
    return model


def line_model(body: FlexibleBody) -> FlexibleModel:
    """Bars, Euler–Bernoulli and Timoshenko beams from their mode sets' invariants.

    Timoshenko sets (docs/timoshenko.md) carry their rotary inertia in the invariants
    (first_moment = ∫x w + r²∫ψ, gram = ∫(ww + r²ψψ)); the rigid rotation adds ρI·L to I_O.
    """
    path = f"bodies.{body.name}"
    rho_a = body.mass_per_length
    sets, kinds, rigid = [], [], []
    for spec, key in ((body.modes, "modes"), (body.axial_modes, "axial_modes")):
        if spec is None:
            continue
        ms = build_modes(spec, body.length, f"{path}.{key}", body)
        sets.append(ms)
        kinds.append(ms.kind)
        if ms.kind == "axial":
            rigid.append(body.youngs_modulus * body.area)
        else:
            rigid.append(body.youngs_modulus * body.second_moment_of_area)
    n = sum(ms.count for ms in sets)
    sbar, s_x, m_tf = np.zeros((2, n)), np.zeros(n), np.zeros(n)
    m_diag, k_diag, c_diag = np.zeros(n), np.zeros(n), np.zeros(n)
    start = 0
    for ms, kind, rig, spec in zip(sets, kinds, rigid, body.mode_specs):
        sl = slice(start, start + ms.count)
        inv = ms.invariants
        sbar[0 if kind == "axial" else 1, sl] = rho_a * inv.integral
        (s_x if kind == "axial" else m_tf)[sl] = rho_a * inv.first_moment
        m_diag[sl] = rho_a * _diagonal(inv.gram, f"{path}.modes", "mass")
        k_diag[sl] = rig * _diagonal(inv.stiffness_gram, f"{path}.modes", "stiffness")
        omega = ms.natural_frequencies(rig, rho_a)
        c_diag[sl] = 2.0 * spec.damping_ratio * omega * m_diag[sl]
        start += ms.count
    gyro = np.zeros((0, 0))
    if len(sets) == 2:
        gyro = np.zeros((n, n))
        _coupling(gyro, sets, kinds, rho_a, body.length)
    inertia = body.moment_of_inertia if body.moment_of_inertia else rho_a * body.length**3 / 3
    if not body.moment_of_inertia and any(ms.theory == "timoshenko" for ms in sets):
        inertia += rho_a * body.radius_of_gyration ** 2 * body.length     # ∫ρI dx, the sections' spin
    return FlexibleModel(body.name, body.mass, body.length, rho_a * body.length**2 / 2, inertia,
                         tuple(sets), tuple(kinds), sbar, s_x, m_tf, m_diag, k_diag, c_diag, gyro)


def _diagonal(gram, path, what):
    """The diagonal of a modal Gram matrix, checked: orthonormal modes make it diagonal."""
    scale = np.abs(np.diag(gram)).max()
    off = np.abs(gram - np.diag(np.diag(gram))).max(initial=0.0)
    if off > 1e-9 * scale:
        raise SceneError(path, f"the modes are not {what}-orthogonal (off-diagonal {off / scale:.2g} "
                         "of the diagonal); refine the FE mesh or use fewer modes")
    return np.diag(gram).copy()


def _coupling(gyro, sets, kinds, rho_a, length):
    """∫ρA SᵀJS between an axial and a bending set: -∫ρA φ_a φ_b and its transpose."""
    from fem_impact.modal import gauss_rule
    x, w = gauss_rule(length, max(ms.wavenumbers[-1] for ms in sets))
    (a, b) = (0, 1) if kinds[0] == "axial" else (1, 0)
    na, nb = sets[a].count, sets[b].count
    cross = rho_a * (sets[a].shape(x) * w) @ sets[b].shape(x).T
    ia = slice(0, na) if a == 0 else slice(nb, nb + na)
    ib = slice(na, na + nb) if a == 0 else slice(0, nb)
    gyro[ia, ib] = -cross
    gyro[ib, ia] = cross.T
