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
from fem_impact.model.equations import matmul
from fem_impact.contact import dispatch as laws
from fem_impact.solvers.kernel.basis import AT_MID, LAG, QUAD_AT_C2, WEIGHTS
from fem_impact.solvers.kernel.form import to_modal_into, to_physical_into
from fem_impact.solvers.kernel.oscillators import damping_work, free_motion, free_motion_into, monomial_responses

MAX_ITERATIONS = 40
ANDERSON_DEPTH = 5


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


# ---- the nonlinear step (docs/kernel.md §3, §5), numba-shaped: plain arrays in, results
# and scratch in arrays the caller allocated once per run. The modal transform T enters as
# (nr, r_idx, e_idx, phi_r_t, phi_r_inv_t, e_scale), the Form's with its dense blocks
# transposed (`form.to_modal_into`); L is the scene's Layout (fem_impact.model.motion's
# equations).

def forcing_into(beta, rest, u, f):
    """Modal forcing node values f (4, modes): the rest minus the contact forces along β."""
    f[:4] = rest - matmul(u.T, beta)


def forcing(F, rest, u):
    """`forcing_into` as a new array (Python callers: the trajectory's dense output)."""
    f = np.empty(rest.shape)
    forcing_into(F.beta, rest, u, f)
    return f


def node_states_into(w, z, A, B, RL, RLV, eta0, vel0, f, eta, vel, points):
    """(η, η̇) at the points 0..points−1 of a step (0: the start; then nodes 1..3 and the
    midpoint 4) for node forcing values f (4, modes), into eta, vel (points, modes), from
    the slot's free-motion coefficients A, B and responses RL, RLV (array expressions over
    the modes: one loop each where numba compiles them, numpy's where it does not)."""
    zw = z * w
    eta[0], vel[0] = eta0, vel0
    for i in range(1, points):
        eta[i] = A[i - 1] * eta0 + B[i - 1] * (vel0 + zw * eta0) + RL[0, i] * f[0] + RL[1, i] * f[1] \
            + RL[2, i] * f[2] + RL[3, i] * f[3]
        vel[i] = A[i - 1] * vel0 - B[i - 1] * (w * w * eta0 + zw * vel0) + RLV[0, i] * f[0] \
            + RLV[1, i] * f[1] + RLV[2, i] * f[2] + RLV[3, i] * f[3]


def nonlinear_forcing(w, z, nr, r_idx, e_idx, phi_r_t, phi_r_inv_t, e_scale, L, eta, vel, u, f,
                      gamma, rate, phys, no_contact):
    """Total modal forcing f = η̈ + 2ζω η̇ + ω² η of the full equations (`fem_impact.model.motion`)
    at a modal state (η, η̇) with contact forces u (K,) (N), into f, and the indentations
    and their rates there into gamma, rate (K,). phys (2, reduced coordinates) is scratch,
    no_contact an all-False (K,) mask; u is not modified."""
    x, xd = phys[0], phys[1]
    to_physical_into(nr, r_idx, e_idx, phi_r_t, e_scale, eta, vel, x, xd)
    q, qd = motion.full_state(L, x, xd)
    acc = motion.accelerations(L, q, qd, u.copy(), False, no_contact, gamma, rate)
    to_modal_into(nr, r_idx, e_idx, phi_r_inv_t, e_scale, acc, f)
    f[:] = f + 2.0 * z * w * vel + w * w * eta


def solve_nonlinear(law, law_params, w, z, beta, nr, r_idx, e_idx, phi_r_t, phi_r_inv_t, e_scale, L,
                    A, B, RL, RLV, H, HV, eta0, vel0, u, rest, active, tol, rest_scale, memory,
                    gamma, rate, nodes, past, kvec, phys, no_contact, J, scratch, sel):
    """Newton on the contact forces u (K, 4), fixed point on the rest (4, modes; row 0
    known), both overwritten; γ, γ̇ at the nodes into gamma, rate (K, 4). The fixed point is
    Anderson-accelerated (depth ANDERSON_DEPTH): a clamped frame couples the rest strongly
    to the state, and plain iteration then needs dozens of passes. True when converged.
    Scratch: nodes (3, 5, modes), past (2, depth + 1, 3·modes: the last evaluations and
    their residuals, then the newest), kvec (3, K), phys (2, reduced coordinates), J,
    scratch (4, 3K), sel (3K). Start (`start_guess`) with the guesses in u and rest."""
    N, K = w.shape[0], beta.shape[0]
    f, eta, vel, fx = nodes[0], nodes[1], nodes[2], nodes[0, 4]
    depth = past.shape[1] - 1
    g_new, res = past[0, depth], past[1, depth]
    uk, gk, rk = kvec[0], kvec[1], kvec[2]
    for k in range(K):
        uk[k] = u[k, 0]
    nonlinear_forcing(w, z, nr, r_idx, e_idx, phi_r_t, phi_r_inv_t, e_scale, L, eta0, vel0, uk, fx, gk,
                      rk, phys, no_contact)
    for k in range(K):
        gamma[k, 0], rate[k, 0] = gk[k], rk[k]
    stored = 0
    for it in range(MAX_ITERATIONS):
        forcing_into(beta, rest, u, f)
        node_states_into(w, z, A, B, RL, RLV, eta0, vel0, f, eta, vel, 4)
        for i in range(1, 4):
            for k in range(K):
                uk[k] = u[k, i]
            nonlinear_forcing(w, z, nr, r_idx, e_idx, phi_r_t, phi_r_inv_t, e_scale, L, eta[i], vel[i],
                              uk, fx, gk, rk, phys, no_contact)
            for k in range(K):
                gamma[k, i], rate[k, i] = gk[k], rk[k]
            g_new[(i - 1) * N:i * N] = fx + matmul(uk, beta)
        res[:] = g_new - rest[1:].ravel()
        change = max(np.abs(res).max() / rest_scale,
                     contact_newton(law, law_params, H, HV, u, gamma, rate, active, memory, J,
                                    scratch[0], scratch[1], scratch[2], sel, scratch[3]) / tol)
        if change <= 1.0:
            for i in range(1, 4):
                for j in range(N):
                    rest[i, j] = g_new[(i - 1) * N + j]
            return True
        slot = it % depth
        for a in range(3 * N):
            past[0, slot, a], past[1, slot, a] = g_new[a], res[a]
        stored = min(stored + 1, depth)
        mixed = anderson(past[0], past[1], stored, slot, g_new, res)
        for i in range(1, 4):
            for j in range(N):
                rest[i, j] = mixed[(i - 1) * N + j]
    return False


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
    A = matmul(dr, dr.T)
    A += 1e-12 * max(np.trace(A), 1e-300) * np.eye(k)
    coef = np.linalg.solve(A, matmul(dr, r))
    return g - matmul(coef, dg)


def start_guess(u0, rest0, u_guess, rest_guess, active, u, rest):
    """The unknowns of a nonlinear step before `solve_nonlinear`: node forces u (K, 4) and
    rest (4, modes) from their guesses, with the known start values u0, rest0 in column /
    row 0 and no force at the nodes of an inactive contact."""
    for k in range(u.shape[0]):
        u[k, 0] = u0[k]
        for i in range(1, 4):
            u[k, i] = u_guess[k, i] if active[k] else 0.0
    for j in range(rest.shape[1]):
        rest[0, j] = rest0[j]
        for i in range(1, 4):
            rest[i, j] = rest_guess[i, j]


def end_state_into(w, z, RL, RLV, h, eta0, vel0, f, eta, vel):
    """(η, η̇) at the end of a nonlinear step of length h (s) with node forcing f (4, modes),
    into eta, vel (not eta0, vel0)."""
    free_motion_into(w, z, eta0, vel0, h, eta, vel)
    for m in range(4):
        eta[:] = eta + RL[m, 3] * f[m]
        vel[:] = vel + RLV[m, 3] * f[m]


def error_norm(beta, rigid, HE, HEV, HER, RE, REV, u, rest, tol_gamma, tol_rate):
    """Scaled local error (≤ 1 accepts the step) of a nonlinear scene: response at the step
    end to the cubic minus the embedded quadratic (contact forces and the rest forcing), on
    γ, γ̇ and the rigid part of γ̇ of every contact."""
    d = np.empty(u.shape[0])
    for k in range(u.shape[0]):
        d[k] = embedded_defect(u, k)
    defect = rest[2] - (QUAD_AT_C2[0] * rest[0] + QUAD_AT_C2[1] * rest[1] + QUAD_AT_C2[2] * rest[3])
    d_gamma = -matmul(HE, d) + matmul(beta, RE * defect)
    d_rate = -matmul(HEV, d) + matmul(beta, REV * defect)
    d_rigid = -matmul(HER, d) + matmul(beta * rigid, REV * defect)
    return max(np.abs(d_gamma).max() / tol_gamma, np.abs(d_rate).max() / tol_rate,
               np.abs(d_rigid).max() / tol_rate)


def midpoint_state(w, z, A, B, RL, RLV, eta0, vel0, u, f, nodes, u_mid):
    """The state at the midpoint s = ½ of a nonlinear step with node forcing f (4, modes)
    into nodes[1, 4], nodes[2, 4] (η, η̇; rows 1..3 are overwritten with the nodes'), and
    the contact forces' cubic there into u_mid (K,)."""
    node_states_into(w, z, A, B, RL, RLV, eta0, vel0, f, nodes[1], nodes[2], 5)
    for k in range(u.shape[0]):
        u_mid[k] = u[k, 0] * AT_MID[0] + u[k, 1] * AT_MID[1] + u[k, 2] * AT_MID[2] + u[k, 3] * AT_MID[3]


def midpoint_error(law, law_params, w, rigid, beta, RQ, RQV, eta1, vel1, u_mid, f, true, gamma,
                   rate, tol_gamma, tol_rate, tol_energy, memory):
    """Scaled error from the defect between the nodes of a nonlinear scene: the forcing of
    the full equations at s = ½ (`true`, with the indentations and rates there: `midpoint_state`
    and `nonlinear_forcing`) against the cubic's value there (node forcing f). It catches
    a forcing that oscillates faster than the step resolves (the strongly coupled mode of a
    clamped frame), which the node values alone cannot show. Measured on γ, γ̇, the rigid
    part of γ̇ and the energy the defect would put into the modes."""
    defect = true - (AT_MID[0] * f[0] + AT_MID[1] * f[1] + AT_MID[2] * f[2] + AT_MID[3] * f[3])
    for k in range(beta.shape[0]):
        law_force = laws.contact_force(law[k], law_params[k], gamma[k], rate[k], memory[k])[0]
        if u_mid[k] != 0.0 or law_force != 0.0:
            defect = defect - (law_force - u_mid[k]) * beta[k]
    d_eta, d_vel = RQ * defect, RQV * defect
    energy = np.abs(vel1 * d_vel + w * w * eta1 * d_eta).sum()
    return max(np.abs(matmul(beta, d_eta)).max() / tol_gamma, np.abs(matmul(beta, d_vel)).max() / tol_rate,
               np.abs(matmul(beta * rigid, d_vel)).max() / tol_rate, energy / tol_energy)


def dissipated(w, z, damping_off, h, eta0, vel0, f, node_vel, coef, D8, V8, work):
    """Energy the modal damping took over a step of length h with node forcing f (4, modes)
    (J): Σ 2ζⱼωⱼ ∫η̇ⱼ² dτ on the exact motion (`oscillators.damping_work`), plus, where the
    damping is not proportional in the scene's modes, the off-diagonal part η̇ᵀD_off η̇ by
    Lobatto quadrature on the node velocities `node_vel` (4, modes). coef (4, modes), D8,
    V8 and work are scratch."""
    for j in range(w.shape[0]):
        for p in range(4):
            coef[p, j] = LAG[0, p] * f[0, j] + LAG[1, p] * f[1, j] + LAG[2, p] * f[2, j] + LAG[3, p] * f[3, j]
    total = damping_work(w, z, h, eta0, vel0, coef, D8, V8, work)
    nr = damping_off.shape[0]
    for i in range(4 if nr > 0 else 0):
        quad = 0.0
        for a in range(nr):
            acc = 0.0
            for b in range(nr):
                acc += damping_off[a, b] * node_vel[i, b]
            quad += node_vel[i, a] * acc
        total += h * WEIGHTS[i] * quad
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

