"""Equations of motion of a whole scene on a `Layout`: `fem_impact.model.equations`, body by body.

The SciPy right-hand side (`System.rhs`) and the modal kernel (where a scene is nonlinear:
turning bodies, configuration-dependent inertia, contacts that turn) both call these; the
kernel compiles them with itself when numba runs.
"""

from __future__ import annotations

import numpy as np

from fem_impact.model import equations as eq
from fem_impact.contact import dispatch
from fem_impact.contact.hertz import hertz_energy, hertz_force


def full_state(L, x, xd):
    q = L.q_base.copy()
    qd = L.qd_base.copy()
    q[L.free] = x
    qd[L.free] = xd
    return q, qd


def _body_inertia(L, b, qb, qdb, with_velocity):
    sl = slice(L.moff[b], L.moff[b] + L.nmod[b])
    gyro = L.gyro[sl, sl] if L.coupled[b] else L.gyro
    return eq.flexible_inertia(qb, qdb, L.mass[b], L.c0[b], L.inertia[b], L.sbar[:, sl],
                               L.s_x[sl], L.m_tf[sl], L.m_diag[sl], gyro, L.coupled[b],
                               L.deformation, L.rotation_terms, L.theta0[b],
                               with_velocity and L.quadratic and L.turning[b])


def side_point(L, k, j, q):
    """Point (2,) of side j of contact k and its Jacobian over that body's coordinates."""
    b = L.side_body[k, j]
    if b < 0:
        return L.ground[k].copy(), np.zeros((2, 0))
    qb = q[L.off[b]:L.off[b] + 3 + L.nmod[b]]
    if L.flexible[b]:
        sl = slice(L.moff[b], L.moff[b] + L.nmod[b])
        return eq.flexible_point(qb, L.side_x[k, j], L.shape[k, j][:, sl], L.side_y[k, j])
    return eq.rigid_point(qb)


def contact_geometry(L, k, q):
    """(γ_k (m), ∂γ_k/∂q over the full coordinates)."""
    ra, ja = side_point(L, k, 0, q)
    rb, jb = side_point(L, k, 1, q)
    b = L.side_body[k, 1]
    turning = L.flat[k] and b >= 0
    theta_b = q[L.off[b] + 2] if turning else 0.0
    n = eq.contact_normal(L.normal0[k], turning, theta_b, L.theta_b0[k])
    grad = np.zeros(L.nfull)
    a = L.side_body[k, 0]
    if a >= 0:
        grad[L.off[a]:L.off[a] + ja.shape[1]] += eq.matmul(n, ja)
    if b >= 0:
        grad[L.off[b]:L.off[b] + jb.shape[1]] -= eq.matmul(n, jb)
        if turning:
            grad[L.off[b] + 2] += eq.flat_turning_gradient(n, ra, rb)
    return eq.indentation(n, ra, rb), grad


def accelerations(L, q, qd, contact_force, from_law, active, gamma, gamma_rate):
    """Reduced q̈. Contact forces (N): given in `contact_force`, or, with `from_law`, set
    there from the contact law for the `active` contacts. Fills the indentations and their
    rates of every contact in `gamma`, `gamma_rate`."""
    Q = np.zeros(L.nfull)
    for k in range(L.nc):
        g, grad = contact_geometry(L, k, q)
        gamma[k] = g
        gamma_rate[k] = eq.matmul(grad, qd)
        if from_law:
            contact_force[k] = hertz_force(g, L.stiffness[k]) if active[k] else 0.0
        if contact_force[k] != 0.0:
            Q -= contact_force[k] * grad
    out = np.empty(L.free.shape[0])
    for b in range(L.nb):
        o, n = L.off[b], L.nmod[b]
        qb, qdb = q[o:o + 3 + n], qd[o:o + 3 + n]
        Qb = Q[o:o + 3 + n].copy()
        ref = L.ref[b, :L.nref[b]]
        pos = L.pos[L.posoff[b]:L.posoff[b + 1]]
        if not L.flexible[b]:
            if L.gravity_on:
                Qb[0] += L.mass[b] * L.g[0]
                Qb[1] += L.mass[b] * L.g[1]
            diag = np.array([L.mass[b], L.mass[b], L.inertia[b]])
            out[pos] = Qb[ref] / diag[ref]
            continue
        sl = slice(L.moff[b], L.moff[b] + n)
        Qb[3:] += eq.elastic_force(qb, qdb, L.k_diag[sl], L.c_diag[sl], L.damping_on)
        if L.gravity_on:
            Qb += eq.flexible_gravity_force(qb, L.mass[b], L.c0[b], L.sbar[:, sl], L.g)
        M_rr, M_rf, q_v = _body_inertia(L, b, qb, qdb, True)
        out[pos] = eq.flexible_accelerations(M_rr, M_rf, L.m_diag[sl], Qb + q_v, ref)
    return out


def kinetic_energy(L, q, qd):
    """½ q̇ᵀ M(q) q̇ (J), with the scene's inertia effects."""
    total = 0.0
    for b in range(L.nb):
        o, n = L.off[b], L.nmod[b]
        qb, qdb = q[o:o + 3 + n], qd[o:o + 3 + n]
        if L.flexible[b]:
            M_rr, M_rf, _ = _body_inertia(L, b, qb, qdb, False)
            total += eq.flexible_kinetic_energy(M_rr, M_rf, L.m_diag[L.moff[b]:L.moff[b] + n], qdb)
        else:
            total += 0.5 * (L.mass[b] * (qdb[0] ** 2 + qdb[1] ** 2) + L.inertia[b] * qdb[2] ** 2)
    return total


def strain_energy(L, q):
    """½ qᵀ K q of every flexible body (J)."""
    total = 0.0
    for b in range(L.nb):
        if L.flexible[b]:
            o, n, m = L.off[b], L.nmod[b], L.moff[b]
            total += 0.5 * eq.matmul(L.k_diag[m:m + n] * q[o + 3:o + 3 + n], q[o + 3:o + 3 + n])
    return total


def gravity_potential(L, q):
    """−Σ m g·r_cm (J) in uniform gravity, zero without it."""
    if not L.gravity_on:
        return 0.0
    total = 0.0
    for b in range(L.nb):
        o, n = L.off[b], L.nmod[b]
        total -= L.mass[b] * eq.matmul(L.g, q[o:o + 2])
        if L.flexible[b]:
            sl = slice(L.moff[b], L.moff[b] + n)
            qf = q[o + 3:o + 3 + n]
            c = eq.matmul(eq.rotation(q[o + 2]), np.array([L.c0[b] + eq.matmul(L.sbar[0, sl], qf),
                                                        eq.matmul(L.sbar[1, sl], qf)]))
            total -= eq.matmul(L.g, c)
    return total


def energy_rows(L, X, XD, with_law, law, law_params, memories, out):
    """Kinetic + strain + gravity potential + contact energy (J) of every state: row j of
    the reduced coordinates X and velocities XD, into out[j]. The contact term is the
    elastic energy held in each contact, Hertz at `L.stiffness`, or with `with_law` that
    of the laws (`law`, `law_params`, memories (states, K, ·)) plus their plastic work: the
    terms of `fem_impact.results.rigid_equivalent.energy_balance` without the dissipated
    ones, in one loop over the states (compiled with the nonlinear loop)."""
    for j in range(X.shape[0]):
        q, qd = full_state(L, X[j], XD[j])
        total = kinetic_energy(L, q, qd) + strain_energy(L, q) + gravity_potential(L, q)
        for k in range(L.nc):
            g, _ = contact_geometry(L, k, q)
            if with_law:
                total += (dispatch.elastic_energy(law[k], law_params[k], g, memories[j, k])
                          + dispatch.plastic_work(law[k], law_params[k], memories[j, k]))
            else:
                total += hertz_energy(g, L.stiffness[k])
        out[j] = total


def momentum_rows(L, X, XD, out):
    """Total linear momentum (kg·m/s, x and y) and angular momentum about the origin
    (kg·m²/s) of every state, row j of X, XD, into out[j, :3]: per body the reference rows
    of M(q) times q̇ (for a rigid body m Ṙ and I θ̇), plus R × p."""
    for j in range(X.shape[0]):
        q, qd = full_state(L, X[j], XD[j])
        px, py, h = 0.0, 0.0, 0.0
        for b in range(L.nb):
            o, n = L.off[b], L.nmod[b]
            qb, qdb = q[o:o + 3 + n], qd[o:o + 3 + n]
            if L.flexible[b]:
                M_rr, M_rf, _ = _body_inertia(L, b, qb, qdb, False)
                gen = eq.matmul(M_rr, qdb[:3]) + eq.matmul(M_rf, qdb[3:])
                bx, by, bh = gen[0], gen[1], gen[2]
            else:
                bx, by, bh = L.mass[b] * qdb[0], L.mass[b] * qdb[1], L.inertia[b] * qdb[2]
            px += bx
            py += by
            h += bh + qb[0] * by - qb[1] * bx
        out[j, 0], out[j, 1], out[j, 2] = px, py, h


def energies_of(L, states, with_law, law, law_params, memories, loop=energy_rows):
    """`energy_rows` of state rows [x, ẋ, …] (states, ≥ 2n) as an array (J), its arguments in
    the one layout every call shares (so compiled, `loop`, it has one signature)."""
    c, n = np.ascontiguousarray, L.free.shape[0]
    out = np.empty(states.shape[0])
    loop(L, c(states[:, :n]), c(states[:, n:2 * n]), bool(with_law), c(law, dtype=np.int64),
         c(law_params, dtype=np.float64), c(memories, dtype=np.float64), out)
    return out


def momenta_of(L, states, loop=momentum_rows):
    """`momentum_rows` of state rows [x, ẋ, …] as an array (states, 3), as `energies_of`."""
    c, n = np.ascontiguousarray, L.free.shape[0]
    out = np.empty((states.shape[0], 3))
    loop(L, c(states[:, :n]), c(states[:, n:2 * n]), out)
    return out


def state_loops_probe(L, energy_loop, momentum_loop):
    """Run both loops once on a zero state of L's scene (to compile them)."""
    nc, n = L.nc, L.free.shape[0]
    one = np.zeros((1, 2 * n))
    energies_of(L, one, False, np.zeros(nc), np.zeros((nc, 1)), np.zeros((1, nc, 1)), energy_loop)
    momenta_of(L, one, momentum_loop)
