"""One step of exponential Lobatto collocation (docs/kernel.md §3).

Over a step [t, t + h] the modal forcing f(τ) is the cubic through its values at the four
Lobatto points s = τ/h ∈ {0, c₁, c₂, 1}; the modes respond to it exactly (`basis`). The
value at s = 0 is known (continuity with the previous step); the other three are solved:

* contact forces u_k(sᵢ), one scalar per contact and node, by Newton's method on
  u = F_law(γ(u)) with the exact linear response of the indentations, ∂γ/∂u = −H;
* for a nonlinear scene, the remaining forcing (inertia terms, the contact direction turning
  away from its initial one) by fixed-point iteration on the node states (`fem_impact.model.motion`).

A linear scene never forms the node states: the indentations at the nodes are projections
of the free motion plus H u. The local error estimate is the response at the step end to
the cubic minus the quadratic through three of its nodes (an embedded lower-order force
model), measured on each indentation, its rate and the rigid-body part of that rate (which
fixes e).
"""

from __future__ import annotations

import numpy as np

from fem_impact.model import motion
from fem_impact.contact import dispatch as laws
from fem_impact.solvers.kernel.basis import AT_MID, LAG, QUAD_AT_C2, WEIGHTS
from fem_impact.solvers.kernel.form import to_modal, to_physical
from fem_impact.solvers.kernel.oscillators import free_motion, monomial_responses, velocity_squares

MAX_ITERATIONS = 40
ANDERSON_DEPTH = 5


def contact_law(F, k, gamma, rate, memory):
    """(F, ∂F/∂γ, ∂F/∂γ̇) of contact k's law (fem_impact.contact.laws) at one node (N, N/m, N·s/m)."""
    return laws.contact_force(F.law[k], F.law_params[k], gamma, rate, memory[k])


def free_nodes(F, C, s, eta0, vel0):
    """Free motion (η, η̇) at nodes 1..3 and the midpoint (4, modes), from slot s."""
    zw = F.z * F.w
    eta = C.A[s] * eta0 + C.B[s] * (vel0 + zw * eta0)
    vel = C.A[s] * vel0 - C.B[s] * (F.w * F.w * eta0 + zw * vel0)
    return eta, vel


def forcing(F, rest, u):
    """Modal forcing node values (4, modes): the rest minus the contact forces along β."""
    return rest - u.T @ F.beta


def node_states(F, C, s, eta0, vel0, f):
    """(η, η̇) at the four nodes (4, modes) for node forcing values f (4, modes)."""
    fe, fv = free_nodes(F, C, s, eta0, vel0)
    eta = np.empty((4, F.n))
    vel = np.empty((4, F.n))
    eta[0], vel[0] = eta0, vel0
    for i in range(1, 4):
        eta[i] = fe[i - 1] + C.RL[s, 0, i] * f[0] + C.RL[s, 1, i] * f[1] + C.RL[s, 2, i] * f[2] + C.RL[s, 3, i] * f[3]
        vel[i] = fv[i - 1] + C.RLV[s, 0, i] * f[0] + C.RLV[s, 1, i] * f[1] + C.RLV[s, 2, i] * f[2] + C.RLV[s, 3, i] * f[3]
    return eta, vel


def newton_update(F, C, s, u, gamma, rate, active, memory):
    """`contact_newton` with the laws of F, the responses of slot s and fresh scratch."""
    n3 = 3 * u.shape[0]
    return contact_newton(F.law, F.law_params, C.H[s], C.HV[s], u, gamma, rate, active, memory,
                          np.empty((n3, n3)), np.empty(n3), np.empty(n3), np.empty(n3),
                          np.empty(n3, dtype=np.int64), np.empty(n3))


def contact_newton(law, law_params, H, HV, u, gamma, rate, active, memory, J, r, slope,
                   slope_rate, sel, du):
    """One Newton step on the active contacts' node forces u (N, in place); returns |Δu|∞.
    J = I + ∂F/∂γ·H + ∂F/∂γ̇·H_v (H, H_v: the indentations' and rates' responses to the node
    forces, m/N, m/(N·s)), 3 unknowns per active contact. J, r, slope, slope_rate, sel, du
    are scratch of size 3K."""
    a = 0
    for k in range(active.shape[0]):
        if not active[k]:
            continue
        for i in range(3):
            force, d_gamma, d_rate = laws.contact_force(law[k], law_params[k], gamma[k, 1 + i],
                                                        rate[k, 1 + i], memory[k])
            sel[3 * a + i] = 3 * k + i
            r[3 * a + i] = u[k, 1 + i] - force
            slope[3 * a + i], slope_rate[3 * a + i] = d_gamma, d_rate
        a += 1
    n3 = 3 * a
    if n3 == 0:
        return 0.0
    for row in range(n3):
        for c in range(n3):
            J[row, c] = slope[row] * H[sel[row], sel[c]] + slope_rate[row] * HV[sel[row], sel[c]]
        J[row, row] += 1.0
    small_solve(J, r, du, n3)
    change = 0.0
    a = 0
    for k in range(active.shape[0]):
        if not active[k]:
            continue
        for i in range(3):
            u[k, 1 + i] -= du[3 * a + i]
            change = max(change, abs(du[3 * a + i]))
        a += 1
    return change


def small_solve(A, b, x, n):
    """x[:n] with A[:n, :n] x = b[:n] for a small dense system (Gaussian elimination,
    partial pivoting); A and b are overwritten."""
    for c in range(n):
        p = c
        for r in range(c + 1, n):
            if abs(A[r, c]) > abs(A[p, c]):
                p = r
        if p != c:
            for j in range(n):
                A[c, j], A[p, j] = A[p, j], A[c, j]
            b[c], b[p] = b[p], b[c]
        for r in range(c + 1, n):
            f = A[r, c] / A[c, c]
            for j in range(c, n):
                A[r, j] -= f * A[c, j]
            b[r] -= f * b[c]
    for r in range(n - 1, -1, -1):
        acc = b[r]
        for j in range(r + 1, n):
            acc -= A[r, j] * x[j]
        x[r] = acc / A[r, r]


def embedded_defect(u, k):
    """The cubic's node value at s = c₂ minus the embedded quadratic's through the other
    three nodes, for row k of node values u (the local error's force, N)."""
    return u[k, 2] - (QUAD_AT_C2[0] * u[k, 0] + QUAD_AT_C2[1] * u[k, 1] + QUAD_AT_C2[2] * u[k, 3])


def collocate(F, L, C, s, eta, vel, u0, rest0, u_guess, rest_guess, active, tol_force, tol_rest,
              memory):
    """Collocation of one step from (η, η̇) with the basis in slot s, from guesses of the
    node forces and rest: (converged, u, rest, γ and γ̇ at the nodes)."""
    u = u_guess.copy()
    u[:, 0] = u0
    for k in range(u.shape[0]):
        if not active[k]:
            u[k, 1:] = 0.0
    rest = rest_guess.copy()
    rest[0] = rest0
    ok, gamma, rate = solve_nonlinear(F, L, C, s, eta, vel, u, rest, active, tol_force, tol_rest,
                                      memory)
    return ok, u, rest, gamma, rate


def nonlinear_forcing(F, L, eta, vel, u):
    """Total modal forcing f = η̈ + 2ζω η̇ + ω² η of the full equations at a modal state
    with contact forces u (N), and the indentations and their rates there."""
    x, xd = to_physical(F, eta), to_physical(F, vel)
    q, qd = motion.full_state(L, x, xd)
    gamma = np.zeros(L.nc)
    rate = np.zeros(L.nc)
    acc = motion.accelerations(L, q, qd, u.copy(), False, np.zeros(L.nc, dtype=np.bool_), gamma, rate)
    return to_modal(F, acc) + 2.0 * F.z * F.w * vel + F.w * F.w * eta, gamma, rate


def solve_nonlinear(F, L, C, s, eta0, vel0, u, rest, active, tol, rest_scale, memory):
    """Newton on the contact forces, fixed point on the rest (4, modes; row 0 known), both
    overwritten. The fixed point is Anderson-accelerated (depth ANDERSON_DEPTH): a clamped
    frame couples the rest strongly to the state, and plain iteration then needs dozens of
    passes. Returns (converged, γ and γ̇ at the nodes (contacts, 4))."""
    nc = F.beta.shape[0]
    gamma = np.zeros((nc, 4))
    rate = np.zeros((nc, 4))
    _, gamma[:, 0], rate[:, 0] = nonlinear_forcing(F, L, eta0, vel0, u[:, 0])
    d = 3 * F.n
    m = ANDERSON_DEPTH
    past_g = np.zeros((m, d))
    past_r = np.zeros((m, d))
    stored = 0
    for it in range(MAX_ITERATIONS):
        eta, vel = node_states(F, C, s, eta0, vel0, forcing(F, rest, u))
        x = rest[1:].ravel().copy()
        g_new = np.empty(d)
        for i in range(1, 4):
            f, g, gd = nonlinear_forcing(F, L, eta[i], vel[i], u[:, i])
            gamma[:, i], rate[:, i] = g, gd
            g_new[(i - 1) * F.n:i * F.n] = f + u[:, i] @ F.beta
        r = g_new - x
        change = max(np.abs(r).max() / rest_scale,
                     newton_update(F, C, s, u, gamma, rate, active, memory) / tol)
        if change <= 1.0:
            rest[1:] = g_new.reshape(3, F.n)
            return True, gamma, rate
        slot = it % m
        past_g[slot], past_r[slot] = g_new, r
        stored = min(stored + 1, m)
        rest[1:] = anderson(past_g, past_r, stored, slot, g_new, r).reshape(3, F.n)
    return False, gamma, rate


def anderson(past_g, past_r, stored, last, g, r):
    """Anderson mixing of the last `stored` fixed-point evaluations (g, residual r):
    g − Σ γⱼ Δgⱼ with γ minimising |r − Σ γⱼ Δrⱼ| (differences to the newest, normal
    equations with a small ridge for safety)."""
    k = stored - 1
    if k == 0:
        return g
    dg = np.empty((k, g.shape[0]))
    dr = np.empty((k, g.shape[0]))
    j = 0
    for i in range(stored):
        if i != last:
            dg[j] = g - past_g[i]
            dr[j] = r - past_r[i]
            j += 1
    A = dr @ dr.T
    A += 1e-12 * max(np.trace(A), 1e-300) * np.eye(k)
    coef = np.linalg.solve(A, dr @ r)
    return g - coef @ dg


def end_state(F, C, s, eta0, vel0, u, rest):
    """(η, η̇) at the step end of a nonlinear scene."""
    h = C.h[s]
    eta, vel = free_motion(F.w, F.z, eta0, vel0, h)
    f = forcing(F, rest, u)
    for m in range(4):
        eta = eta + C.RL[s, m, 3] * f[m]
        vel = vel + C.RLV[s, m, 3] * f[m]
    return eta, vel


def error_norm(F, C, s, u, rest, tol_gamma, tol_rate):
    """Scaled local error (≤ 1 accepts the step) of a nonlinear scene: response at the step
    end to the cubic minus the embedded quadratic (contact forces and the rest forcing), on
    γ, γ̇ and the rigid part of γ̇ of every contact."""
    d = np.empty(u.shape[0])
    for k in range(u.shape[0]):
        d[k] = embedded_defect(u, k)
    d_gamma = -(C.HE[s] @ d)
    d_rate = -(C.HEV[s] @ d)
    d_rigid = -(C.HER[s] @ d)
    defect = rest[2] - (QUAD_AT_C2[0] * rest[0] + QUAD_AT_C2[1] * rest[1] + QUAD_AT_C2[2] * rest[3])
    d_gamma = d_gamma + F.beta @ (C.RE[s] * defect)
    d_rate = d_rate + F.beta @ (C.REV[s] * defect)
    d_rigid = d_rigid + (F.beta * F.rigid) @ (C.REV[s] * defect)
    return max(np.abs(d_gamma).max() / tol_gamma, np.abs(d_rate).max() / tol_rate,
               np.abs(d_rigid).max() / tol_rate)


def midpoint_error(F, L, C, s, eta0, vel0, eta1, vel1, u, rest, tol_gamma, tol_rate, tol_energy,
                   memory):
    """Scaled error from the defect between the nodes of a nonlinear scene: the forcing of
    the full equations at s = ½ against the cubic's value there. It catches a forcing that
    oscillates faster than the step resolves (the strongly coupled mode of a clamped frame),
    which the node values alone cannot show. Measured on γ, γ̇, the rigid part of γ̇ and the
    energy the defect would put into the modes."""
    f = forcing(F, rest, u)
    fe, fv = free_nodes(F, C, s, eta0, vel0)
    eta = fe[3] + C.RL[s, 0, 4] * f[0] + C.RL[s, 1, 4] * f[1] + C.RL[s, 2, 4] * f[2] + C.RL[s, 3, 4] * f[3]
    vel = fv[3] + C.RLV[s, 0, 4] * f[0] + C.RLV[s, 1, 4] * f[1] + C.RLV[s, 2, 4] * f[2] + C.RLV[s, 3, 4] * f[3]
    u_mid = u @ AT_MID
    true, gamma, rate = nonlinear_forcing(F, L, eta, vel, u_mid)
    defect = true - (AT_MID[0] * f[0] + AT_MID[1] * f[1] + AT_MID[2] * f[2] + AT_MID[3] * f[3])
    for k in range(u.shape[0]):
        law, _, _ = contact_law(F, k, gamma[k], rate[k], memory)
        if u_mid[k] != 0.0 or law != 0.0:
            defect = defect - (law - u_mid[k]) * F.beta[k]
    d_eta, d_vel = C.RQ[s] * defect, C.RQV[s] * defect
    energy = np.abs(vel1 * d_vel + F.w * F.w * eta1 * d_eta).sum()
    return max(np.abs(F.beta @ d_eta).max() / tol_gamma, np.abs(F.beta @ d_vel).max() / tol_rate,
               np.abs((F.beta * F.rigid) @ d_vel).max() / tol_rate, energy / tol_energy)


def dissipated(F, h, eta0, vel0, f, node_vel):
    """Energy the modal damping took over a step of length h with node forcing f (J):
    Σ 2ζⱼωⱼ ∫η̇ⱼ² dτ on the exact motion (`oscillators.velocity_squares`), plus, where the
    damping is not proportional in the scene's modes, the off-diagonal part η̇ᵀD_off η̇ by
    Lobatto quadrature on the node velocities `node_vel` (4, modes)."""
    if not F.damping_on:
        return 0.0
    coef = LAG.T @ f
    total = (2.0 * F.z * F.w) @ velocity_squares(F.w, F.z, h, eta0, vel0, coef)
    if F.damping_off.shape[0] > 0:
        for i in range(4):
            v = node_vel[i, :F.nr]
            total += h * WEIGHTS[i] * (v @ (F.damping_off @ v))
    return total


def dense(F, h, eta0, vel0, f, s):
    """(η, η̇) at s = τ/h inside a step with node forcing values f (4, modes)."""
    D, V = monomial_responses(F.w, F.z, h, np.array([s]), 3)
    eta, vel = free_motion(F.w, F.z, eta0, vel0, s * h)
    for p in range(4):
        coef = LAG[0, p] * f[0] + LAG[1, p] * f[1] + LAG[2, p] * f[2] + LAG[3, p] * f[3]
        eta = eta + coef * D[p, 0]
        vel = vel + coef * V[p, 0]
    return eta, vel

