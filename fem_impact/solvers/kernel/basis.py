"""Everything a step needs that depends only on its length h, computed once per length.

For a step of length h: the modes' free motion at the collocation nodes, their responses
to each node's Lagrange basis and to the error shape (`oscillators.monomial_responses`),
and, projected on the contacts, the linear response of every indentation to every node
force (H), to the known force at the step start (H0) and to the constant forcing (gravity).
Step lengths are taken from a geometric ladder h_j = h_ref·2^(j/4), so the controller
revisits lengths and these arrays come from a small cache (SLOTS slots per array, slot
j mod (SLOTS − 1), allocated by each time loop) instead of being recomputed; a step
shortened to an event uses its exact length in the last, uncached slot.
"""

from __future__ import annotations

import math
import numpy as np

from fem_impact.solvers.kernel.oscillators import mode_responses, point_oscillation, point_oscillations

_ROOT5 = 1.0 / math.sqrt(5.0)
NODES = np.array([0.0, 0.5 * (1.0 - _ROOT5), 0.5 * (1.0 + _ROOT5), 1.0])
LAG = np.linalg.inv(np.vander(NODES, 4, increasing=True)).T      # ℓ_m(s) = Σ_p LAG[m, p] s^p
MID = 0.5                      # a check point between the nodes (nonlinear scenes)
POINTS = np.append(NODES, MID)
AT_MID = LAG @ MID ** np.arange(4)                                # ℓ_m(½)
# the quartic vanishing at the nodes and equal to 1 at s = ½: the shape of the defect there
QUARTIC = np.polynomial.polynomial.polyfromroots(NODES)
QUARTIC = QUARTIC / np.polynomial.polynomial.polyval(MID, QUARTIC)
# the cubic through the nodes minus the quadratic through nodes 0, 1, 3: a multiple of this
ERROR_SHAPE = np.polynomial.polynomial.polyfromroots([0.0, NODES[1], 1.0])
ERROR_SHAPE = ERROR_SHAPE / np.polynomial.polynomial.polyval(NODES[2], ERROR_SHAPE)
_Q = NODES[np.array([0, 1, 3])]
QUAD_AT_C2 = np.array([np.prod([(NODES[2] - _Q[j]) / (_Q[i] - _Q[j]) for j in range(3) if j != i])
                       for i in range(3)])
WEIGHTS = np.array([1.0, 5.0, 5.0, 1.0]) / 12.0                  # Lobatto quadrature on [0, 1]
# node values of the next step (same length) from this step's cubic: u_next = u @ NEXT.T
NEXT = np.array([[np.prod([(1.0 + NODES[m] - NODES[i]) / (NODES[j] - NODES[i]) for i in range(4) if i != j])
                  for j in range(4)] for m in range(4)])
# d/ds of the cubic at the nodes from the node values: P'(s_i) = DERIV[i] @ values
DERIV = np.array([[sum(LAG[j, p] * p * NODES[i] ** (p - 1) for p in range(1, 4)) for j in range(4)]
                  for i in range(4)])
LEVELS_PER_OCTAVE = 2
SLOTS = 24

def ladder(h_ref, h):
    """(level j, h_j): the largest rung h_j = h_ref·2^(j/4) not above h."""
    j = int(math.floor(LEVELS_PER_OCTAVE * math.log2(h / h_ref) + 1e-9))
    return j, h_ref * 2.0 ** (j / LEVELS_PER_OCTAVE)


def fill(w, z, rigid, beta, g_modal, h, RL, RLV, A, B, RE, REV, RQ, RQV, H, HV, H0, HV0, G, GV, HE,
         HEV, HER, g_end, gv_end, D, V, work, midpoint):
    """`fill_slot` for the nonlinear loop: run from Python (the loop interpreted) it calls a
    compiled `fill_slot` where numba is installed (`fem_impact.solvers.kernel.jit.compiled_function`);
    compiled code runs `fill_slot` itself for this function (jit registers it so)."""
    global _FILL_SLOT
    if _FILL_SLOT is None:
        from fem_impact.solvers.kernel import jit
        _FILL_SLOT = jit.compiled_function(fill_slot)
    _FILL_SLOT(w, z, rigid, beta, g_modal, h, RL, RLV, A, B, RE, REV, RQ, RQV, H, HV, H0, HV0, G, GV, HE,
               HEV, HER, g_end, gv_end, D, V, work, midpoint)


_FILL_SLOT = None


def fill_slot(w, z, rigid, beta, g_modal, h, RL, RLV, A, B, RE, REV, RQ, RQV, H, HV, H0, HV0,
              G, GV, HE, HEV, HER, g_end, gv_end, D, V, work, midpoint=True):
    """Everything a step of length h (s) needs, for modes (ω, ζ) and contacts β, written
    into one slot's arrays: the responses to each node's Lagrange basis at the points (RL,
    RLV: (4, 5, modes)), to the error shape and the midpoint quartic at the end (RE, REV,
    RQ, RQV), the free motion's coefficients at the points after the first (A, B), and
    projected on the contacts: H (3K, 3K), H0 (3K, K), their rates, the response to the
    constant forcing g_modal (G, GV at the nodes, g_end, gv_end at the end) and the error
    shape's HE, HEV, HER (K, K). D, V (5, 5, modes) and `work` are scratch. Without
    `midpoint` (a linear scene, which never checks the forcing between the nodes) the
    midpoint's entries (RL[:, 4], A[3], B[3], RQ, RQV) are left as they are."""
    N, nc = w.shape[0], beta.shape[0]
    points = POINTS if midpoint else NODES
    for j in range(N):
        # the free motion's coefficients below share the responses' cos and sin at the points
        if not mode_responses(w[j], z[j], h, points, 5 if midpoint else 4, D, V, j, work):
            point_oscillations(w[j] * h, z[j], points, work)
        for i in range(points.shape[0]):
            for m in range(4):
                acc, acc_v = 0.0, 0.0
                for p in range(4):
                    acc += LAG[m, p] * D[p, i, j]
                    acc_v += LAG[m, p] * V[p, i, j]
                RL[m, i, j], RLV[m, i, j] = acc, acc_v
        re, rev = 0.0, 0.0
        for p in range(4):
            re += ERROR_SHAPE[p] * D[p, 3, j]
            rev += ERROR_SHAPE[p] * V[p, 3, j]
        RE[j], REV[j] = re, rev
        if midpoint:
            rq, rqv = 0.0, 0.0
            for p in range(5):
                rq += QUARTIC[p] * D[p, 3, j]
                rqv += QUARTIC[p] * V[p, 3, j]
            RQ[j], RQV[j] = rq, rqv
        wd = w[j] * math.sqrt(1.0 - z[j] * z[j])
        for i in range(points.shape[0] - 1):
            decay, co, si = point_oscillation(points, i + 1, w[j] * h, z[j], work)
            A[i, j] = decay * co
            B[i, j] = decay * (si / wd if wd > 0.0 else POINTS[i + 1] * h)
        total_end, total_end_v = 0.0, 0.0
        for m in range(4):
            total_end += RL[m, 3, j]
            total_end_v += RLV[m, 3, j]
        g_end[j], gv_end[j] = total_end * g_modal[j], total_end_v * g_modal[j]
    for k in range(nc):
        for l in range(nc):
            for i in range(3):
                H0[3 * k + i, l] = _projected(beta, k, l, RL[0, i + 1])
                HV0[3 * k + i, l] = _projected(beta, k, l, RLV[0, i + 1])
                for m in range(3):
                    H[3 * k + i, 3 * l + m] = _projected(beta, k, l, RL[m + 1, i + 1])
                    HV[3 * k + i, 3 * l + m] = _projected(beta, k, l, RLV[m + 1, i + 1])
            HE[k, l] = _projected(beta, k, l, RE)
            HEV[k, l] = _projected(beta, k, l, REV)
            acc = 0.0
            for j in range(N):
                if rigid[j]:
                    acc += beta[k, j] * beta[l, j] * REV[j]
            HER[k, l] = acc
        for i in range(3):
            acc, acc_v = 0.0, 0.0
            for j in range(N):
                total = RL[0, i + 1, j] + RL[1, i + 1, j] + RL[2, i + 1, j] + RL[3, i + 1, j]
                total_v = RLV[0, i + 1, j] + RLV[1, i + 1, j] + RLV[2, i + 1, j] + RLV[3, i + 1, j]
                acc += beta[k, j] * total * g_modal[j]
                acc_v += beta[k, j] * total_v * g_modal[j]
            G[k, i], GV[k, i] = acc, acc_v


def _projected(beta, k, l, response):
    """Σⱼ β_kj β_lj r_j: a modal response seen from contact k for a force at contact l."""
    acc = 0.0
    for j in range(beta.shape[1]):
        acc += beta[k, j] * beta[l, j] * response[j]
    return acc
