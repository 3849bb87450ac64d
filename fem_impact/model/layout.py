"""A scene's bodies and contacts as flat arrays, for the compiled equations (docs/kernel.md §1).

`Layout` is a namedtuple of arrays and numbers only, so numba can take it as one argument.
Per body b: its first full coordinate `off[b]`, its modes `moff[b]:moff[b] + nmod[b]` in the
concatenated modal arrays, its free reference rows `ref[b, :nref[b]]` (local 0..2) and the
reduced positions of its free coordinates `pos[posoff[b]:posoff[b + 1]]`. Per contact k and
side j (0 = A, 1 = B): the body (−1 for the ground), the material point and S(x) of a
flexible side (`shape[k, j]`, zero outside that body's modes) and its y off the mid-line (`side_y`,
zero but on the face of a plane-stress body).
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from fem_impact.model.bodies import FlexibleModel

Layout = namedtuple("Layout", [
    "nb", "flexible", "off", "nmod", "moff", "mass", "inertia", "c0", "turning", "theta0",
    "nref", "ref", "pos", "posoff", "coupled",
    "sbar", "s_x", "m_tf", "m_diag", "k_diag", "c_diag", "gyro",
    "nfull", "free", "q_base", "qd_base",
    "deformation", "rotation_terms", "quadratic", "gravity_on", "damping_on", "g",
    "nc", "side_body", "side_x", "side_y", "shape", "ground", "normal0", "flat", "theta_b0",
    "stiffness",
])


def build_layout(system) -> Layout:
    models = system.models
    nb = len(models)
    flexible = np.array([isinstance(m, FlexibleModel) for m in models])
    nmod = np.array([m.n if f else 0 for m, f in zip(models, flexible)], dtype=np.int64)
    moff = np.concatenate([[0], np.cumsum(nmod)[:-1]]).astype(np.int64)
    nm = int(nmod.sum())
    sbar, s_x, m_tf = np.zeros((2, nm)), np.zeros(nm), np.zeros(nm)
    m_diag, k_diag, c_diag = np.ones(nm), np.zeros(nm), np.zeros(nm)
    gyro = np.zeros((nm, nm)) if any(f and m.coupled for m, f in zip(models, flexible)) else np.zeros((0, 0))
    nref = np.zeros(nb, dtype=np.int64)
    ref = np.zeros((nb, 3), dtype=np.int64)
    pos, posoff = [], [0]
    for b, (_, model, flex, _, _, refs, positions) in enumerate(system._plan):
        nref[b] = len(refs)
        ref[b, :len(refs)] = refs
        pos += list(positions)
        posoff.append(len(pos))
        if flex:
            sl = slice(moff[b], moff[b] + nmod[b])
            sbar[:, sl], s_x[sl], m_tf[sl] = model.sbar, model.s_x, model.m_theta_f
            m_diag[sl], k_diag[sl], c_diag[sl] = model.m_diag, model.k_diag, model.c_diag
            if model.coupled:
                gyro[sl, sl] = model.gyro
    eff = system.effects
    contacts = system.contacts
    nc = len(contacts)
    side_body = -np.ones((nc, 2), dtype=np.int64)
    side_x = np.zeros((nc, 2))
    side_y = np.zeros((nc, 2))           # off the mid-line: plane-stress faces only
    shape = np.zeros((nc, 2, 2, nm))
    ground = np.zeros((nc, 2))
    for k, c in enumerate(contacts):
        for j, side in enumerate((c.a, c.b)):
            if side.body is None:
                ground[k] = side.ground_point
                continue
            side_body[k, j] = side.body
            if side.shape is not None:
                side_x[k, j] = side.material
                side_y[k, j] = side.material_y
                b = side.body
                shape[k, j, :, moff[b]:moff[b] + nmod[b]] = side.shape
    return _contiguous(Layout(
        nb, flexible, np.array(system.offsets, dtype=np.int64), nmod, moff,
        np.array([m.mass for m in models]),
        np.array([m.inertia_origin if f else m.inertia for m, f in zip(models, flexible)]),
        np.array([m.first_moment0 if f else 0.0 for m, f in zip(models, flexible)]),
        np.array([t for _, _, _, t, _, _, _ in system._plan]), np.array(system.theta0, float),
        nref, ref, np.array(pos, dtype=np.int64), np.array(posoff, dtype=np.int64),
        np.array([bool(f and m.coupled) for m, f in zip(models, flexible)]),
        sbar, s_x, m_tf, m_diag, k_diag, c_diag, gyro,
        int(len(system.q_base)), np.asarray(system.free, dtype=np.int64),
        system.q_base.copy(), system.qd_base.copy(),
        bool(eff["deformation_dependent_inertia"]), bool(eff["rotation_dependent_inertia"]),
        bool(eff["quadratic_velocity"]), bool(eff["gravity"]), bool(eff["modal_damping"]),
        np.asarray(system.gravity, float),
        nc, side_body, side_x, side_y, shape, ground,
        np.array([c.normal0 for c in contacts], float).reshape(nc, 2),
        np.array([c.turns_with_b for c in contacts]), np.array([c.theta_b0 for c in contacts], float),
        np.array([c.stiffness for c in contacts], float),
    ))


def _contiguous(layout):
    """Every array C-ordered: numba compiles the kernel once for one set of array types."""
    return Layout(*(np.ascontiguousarray(v) if isinstance(v, np.ndarray) else v for v in layout))
