"""Equations of motion of the planar floating frame as plain array functions (docs/model.md §1).

The one implementation of the inertia, elastic, gravity and contact-geometry terms: the SciPy
right-hand side (`fem_impact.model.system`) and the modal kernel (`fem_impact.solvers.kernel`, compiled by
numba when it runs compiled) both call these. Numbers and arrays in, arrays out.

A flexible body has full coordinates [X, Y, θ, q₁…qₙ] (m, m, rad, m). Its modes are
orthonormal (`fem_impact.modal.modeset`: ρA∫φᵢφⱼ = m δᵢⱼ), so the modal mass, stiffness and
damping blocks are diagonal: `m_diag` (kg), `k_diag` (N/m), `c_diag` (N·s/m). The mass matrix

    M = [[m I,   A J c,                     A S̄        ],
         [sym,   I_O + (2 s_x + M_ff q)·q,  m_θf + G q ],
         [sym,   sym,                       M_ff       ]],   c = (c₀ + S̄ₓq, S̄ᵧq)

is kept as its reference rows M_rr (3, 3) and M_rf (3, n), so every operation on it costs
O(n): the modal block is eliminated, only the ≤ 3 reference rows are solved.
"""

from __future__ import annotations

import math

import numpy as np


def matmul(a, b):
    """a @ b of the equations' short vectors and small matrices (1-D or 2-D each). Compiled,
    it is a plain loop (`vector_dot` … below, chosen by `fem_impact.solvers.kernel.jit`):
    at these sizes numba's call into BLAS costs several times the product itself."""
    return a @ b


def matmul_pair(a, b, m):
    """(a @ m, b @ m) of two vectors and one matrix. Compiled, it is one pass over m
    (`vector_pair_matrix`): a dense block of a few hundred coordinates is read from
    memory, not cache, and the products are those of `matmul`, in its order."""
    return a @ m, b @ m


def vector_dot(a, b):
    total = 0.0
    for i in range(a.shape[0]):
        total += a[i] * b[i]
    return total


def matrix_vector(a, b):
    out = np.zeros(a.shape[0])
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            out[i] += a[i, j] * b[j]
    return out


def vector_matrix(a, b):
    out = np.zeros(b.shape[1])
    for i in range(b.shape[0]):
        for j in range(b.shape[1]):
            out[j] += a[i] * b[i, j]
    return out


def vector_pair_matrix(a, b, m):
    out_a, out_b = np.zeros(m.shape[1]), np.zeros(m.shape[1])
    for i in range(m.shape[0]):
        ai, bi = a[i], b[i]
        for j in range(m.shape[1]):
            out_a[j] += ai * m[i, j]
            out_b[j] += bi * m[i, j]
    return out_a, out_b


def matrix_matrix(a, b):
    out = np.zeros((a.shape[0], b.shape[1]))
    for i in range(a.shape[0]):
        for k in range(a.shape[1]):
            for j in range(b.shape[1]):
                out[i, j] += a[i, k] * b[k, j]
    return out


def rotation(theta):
    """A(θ): local-to-global rotation (2, 2). A diverging trial state (θ = ±inf) gives NaN,
    which the integrators reject, instead of math's domain error."""
    if not math.isfinite(theta):
        theta = math.nan
    c, s = math.cos(theta), math.sin(theta)
    out = np.empty((2, 2))
    out[0, 0], out[0, 1], out[1, 0], out[1, 1] = c, -s, s, c
    return out


def flexible_inertia(q, qd, mass, c0, inertia_origin, sbar, s_x, m_tf, m_diag, gyro, coupled,
                     deformation, rotation_terms, theta0, quadratic):
    """Reference rows of M(q) and the quadratic-velocity forces of a flexible body.

    Returns M_rr (3, 3), M_rf (3, n) and Q_v (3 + n) (N, N·m); Q_v is zero unless
    `quadratic` (Coriolis and centrifugal terms exist only while θ moves):
        Q_v = [A (θ̇² c − 2θ̇ J S̄ q̇),  −2θ̇ (s_x + M_ff q)·q̇,  θ̇² (s_x + M_ff q) − 2θ̇ G q̇]
    `deformation` keeps the q-dependent terms, `rotation_terms` the θ in A (else θ₀).
    """
    n = m_diag.shape[0]
    qf, qdf = q[3:], qd[3:]
    theta = q[2] if rotation_terms else theta0
    if not math.isfinite(theta):
        theta = math.nan
    co, si = math.cos(theta), math.sin(theta)
    cx, cy = c0, 0.0
    if deformation:
        cx += matmul(sbar[0], qf)
        cy += matmul(sbar[1], qf)
    M_rr = np.zeros((3, 3))
    M_rf = np.zeros((3, n))
    M_rr[0, 0] = M_rr[1, 1] = mass
    M_rr[0, 2] = M_rr[2, 0] = -co * cy - si * cx          # A J c
    M_rr[1, 2] = M_rr[2, 1] = -si * cy + co * cx
    M_rf[0] = co * sbar[0] - si * sbar[1]                  # A S̄
    M_rf[1] = si * sbar[0] + co * sbar[1]
    moment = s_x + m_diag * qf if deformation else s_x
    M_rr[2, 2] = inertia_origin + (matmul(s_x + moment, qf) if deformation else 0.0)
    M_rf[2] = m_tf + matmul(gyro, qf) if (coupled and deformation) else m_tf
    q_v = np.zeros(3 + n)
    if quadratic:
        w = qd[2]
        sqd0, sqd1 = matmul(sbar[0], qdf), matmul(sbar[1], qdf)
        fx = w * w * cx + 2.0 * w * sqd1
        fy = w * w * cy - 2.0 * w * sqd0
        q_v[0] = co * fx - si * fy
        q_v[1] = si * fx + co * fy
        q_v[2] = -2.0 * w * matmul(moment, qdf)
        q_v[3:] = w * w * moment
        if coupled:
            q_v[3:] -= 2.0 * w * matmul(gyro, qdf)
    return M_rr, M_rf, q_v


def flexible_mass_matrix(M_rr, M_rf, m_diag):
    """The dense (3 + n)² mass matrix from its reference rows (for checks and tests)."""
    n = m_diag.shape[0]
    M = np.zeros((3 + n, 3 + n))
    M[:3, :3] = M_rr
    M[:3, 3:] = M_rf
    M[3:, :3] = M_rf.T
    for j in range(n):
        M[3 + j, 3 + j] = m_diag[j]
    return M


def flexible_kinetic_energy(M_rr, M_rf, m_diag, qd):
    """½ q̇ᵀ M q̇ (J) in O(n)."""
    r, f = qd[:3], qd[3:]
    return 0.5 * matmul(r, matmul(M_rr, r)) + matmul(r, matmul(M_rf, f)) + 0.5 * matmul(m_diag * f, f)


def flexible_accelerations(M_rr, M_rf, m_diag, Q, ref):
    """Accelerations (free reference coordinates `ref` (local indices), then all modes) of
    M q̈ = Q by eliminating the modal block: S = M_rr − M_rf M_ff⁻¹ M_fr on the ≤ 3 rows."""
    x_q = Q[3:] / m_diag
    r = ref.shape[0]
    out = np.empty(r + m_diag.shape[0])
    if r == 0:
        out[:] = x_q
        return out
    m_rf = M_rf[ref]
    X = m_rf / m_diag                       # rows of (M_ff⁻¹ M_fr)ᵀ
    schur = M_rr[ref][:, ref] - matmul(X, m_rf.T)
    a = np.linalg.solve(schur, Q[ref] - matmul(X, Q[3:]))
    out[:r] = a
    out[r:] = x_q - matmul(X.T, a)
    return out


def elastic_force(q, qd, k_diag, c_diag, damping):
    """−K q − C q̇ on the modal coordinates (N)."""
    f = -k_diag * q[3:]
    if damping:
        f -= c_diag * qd[3:]
    return f


def flexible_gravity_force(q, mass, c0, sbar, g):
    """Generalized weight [m g, (A J c)·g, S̄ᵀ Aᵀ g] of a flexible body in uniform g (m/s²)."""
    A = rotation(q[2])
    cx, cy = c0 + matmul(sbar[0], q[3:]), matmul(sbar[1], q[3:])
    out = np.empty(q.shape[0])
    out[0], out[1] = mass * g[0], mass * g[1]
    jc0, jc1 = A[0, 0] * -cy + A[0, 1] * cx, A[1, 0] * -cy + A[1, 1] * cx
    out[2] = jc0 * g[0] + jc1 * g[1]
    local = matmul(A.T, g)
    out[3:] = sbar[0] * local[0] + sbar[1] * local[1]
    return out


def flexible_point(q, x, shape, y=0.0):
    """Global position of material point (x, y) (m) and its Jacobian (2, 3 + n); shape =
    S(x, y). y = 0 on the mid-line (every point of a 1D body; plane-stress faces are not)."""
    A = rotation(q[2])
    u = matmul(shape, q[3:])
    u[0] += x
    u[1] += y
    jac = np.empty((2, q.shape[0]))
    jac[0, 0], jac[0, 1], jac[1, 0], jac[1, 1] = 1.0, 0.0, 0.0, 1.0
    jac[0, 2] = A[0, 0] * -u[1] + A[0, 1] * u[0]             # A J u
    jac[1, 2] = A[1, 0] * -u[1] + A[1, 1] * u[0]
    jac[:, 3:] = matmul(A, shape)
    return q[:2] + matmul(A, u), jac


def rigid_point(q):
    """Centre of mass of a rigid body and its Jacobian (2, 3)."""
    jac = np.zeros((2, 3))
    jac[0, 0] = jac[1, 1] = 1.0
    return q[:2].copy(), jac


def contact_normal(normal0, flat, theta_b, theta_b0):
    """Unit normal from A into B: fixed, or turning with body B ("flat")."""
    if not flat:
        return normal0.copy()
    return matmul(rotation(theta_b - theta_b0), normal0)


def indentation(normal, ra, rb):
    """γ = n·(r_A − r_B) (m); positive while the bodies overlap (paper Eqs. 24, 31)."""
    return normal[0] * (ra[0] - rb[0]) + normal[1] * (ra[1] - rb[1])


def flat_turning_gradient(normal, ra, rb):
    """∂γ/∂θ_B of a flat turning with B: (J n)·(r_A − r_B)."""
    return -normal[1] * (ra[0] - rb[0]) + normal[0] * (ra[1] - rb[1])
