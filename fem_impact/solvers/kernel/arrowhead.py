"""Modes of a clamped frame in O(n²): one unstiffened rotation bordering diagonal modes.

A clamped frame's reduced coordinates are its rotation θ (no stiffness) and its modes
(modal masses m, stiffnesses k, both diagonal); M couples θ to each mode through the
border b = M_θf and carries I = M_θθ. So M is diagonal but for one row and column, and
K x = λ M x reduces to one scalar equation, the secular equation of a rank-one change
of a diagonal (Golub 1973):

    x = [1, λ bⱼ / (kⱼ − λ mⱼ)],   f(λ) = S + Σ cⱼ / (dⱼ − λ) = 0,
    dⱼ = kⱼ / mⱼ,   cⱼ = bⱼ² dⱼ / mⱼ,   S = I − Σ bⱼ² / mⱼ > 0,

S the reference inertia beside the modes (docs/kernel.md §5). f rises from −∞ to +∞
between consecutive poles dⱼ, so one root lies between each pair and the last above the
highest, below d_N + Σc/S; λ = 0 is the rigid rotation, x = e_θ. The M-norm is
xᵀ M x = λ f′(λ), a sum of positive terms. Each root is found relative to its nearer pole
(LAPACK dlaed4's shifted origin) by Li's "middle way" rational iteration, bracketed, so
every λ − dⱼ keeps its relative accuracy however close λ lies to a pole; the dense solve
of L⁻¹ K L⁻ᵀ, whose norm is the coupled mode's ω_c² (10¹⁸ rad²/s² at 300 modes), errs by
ε ω_c² in every eigenvalue. O(n²) a solve, against the dense solve's O(n³) (about 90 %
of a 300-mode split's rebuild).
"""

from __future__ import annotations

import numpy as np

ITERATIONS = 40          # the middle way converges in a few; a root still out after these: dense
POLE_GAP = 1e-12         # relative gap below which two poles count as one (the dense solve serves)
_EPS = np.finfo(float).eps


def arrowhead_eigen(M, K):
    """(λ ascending (rad²/s²), Φ with Φᵀ M Φ = I and Φᵀ K Φ = diag λ, Φ⁻¹ = Φᵀ M) of the
    pencil (diag K, M), or None when it is not one coordinate without stiffness bordering
    a diagonal block with distinct frequencies, or a root did not converge: the dense
    solve serves those."""
    n = M.shape[0]
    soft = np.flatnonzero(K == 0.0)
    if n < 2 or soft.size != 1 or (K < 0.0).any():
        return None
    a = int(soft[0])
    f = np.flatnonzero(np.arange(n) != a)
    border = M.copy()
    np.fill_diagonal(border, 0.0)
    border[a, :] = border[:, a] = 0.0
    if border.any():
        return None
    m, k, b = np.diag(M)[f], K[f], M[f, a]
    schur = M[a, a] - np.sum(b * b / m)
    if not (m > 0.0).all() or not schur > 0.0:
        raise np.linalg.LinAlgError("the reduced mass matrix is not positive definite (the reference "
                                    f"inertia beside the modes is {schur:.3g})")
    d = k / m
    c = b * b * d / m
    coupled = np.flatnonzero(c > 0.0)
    roots = secular_roots(d[coupled], c[coupled], schur) if coupled.size else None
    if roots is None:
        return None
    lam, phi = _modes(M, a, f, m, b, d, c, coupled, *roots)
    return lam, phi, _mass_times(M, a, phi).T


def _modes(M, a, f, m, b, d, c, coupled, lam_c, gaps):
    """(λ ascending, Φ M-orthonormal) from the secular roots lam_c and their differences
    gaps[i, j] = d_j − λ_i (to relative accuracy) of the coupled modes."""
    n = M.shape[0]
    phi = np.zeros((n, n))
    lam = np.zeros(n)
    # the rigid rotation, the coupled modes, the modes the rotation does not reach (b = 0)
    phi[a, 0] = 1.0 / np.sqrt(M[a, a])
    x = (lam_c[:, None] / m[coupled][None, :]) * b[coupled][None, :] / gaps       # (roots, coupled)
    norm = np.sqrt(lam_c * (c[coupled][None, :] / gaps ** 2).sum(axis=1))
    columns = 1 + np.arange(coupled.size)
    phi[a, columns] = 1.0 / norm
    phi[np.ix_(f[coupled], columns)] = (x / norm[:, None]).T
    lam[columns] = lam_c
    alone = np.flatnonzero(c == 0.0)
    columns = 1 + coupled.size + np.arange(alone.size)
    phi[f[alone], columns] = 1.0 / np.sqrt(m[alone])
    lam[columns] = d[alone]
    order = np.argsort(lam, kind="stable")
    return lam[order], phi[:, order]


def _mass_times(M, a, X):
    """M X for M diagonal but for row and column a, in O(n²)."""
    border = M[:, a].copy()
    border[a] = 0.0
    out = np.diag(M)[:, None] * X + np.outer(border, X[a])
    out[a] += border @ X
    return out


def secular_roots(d, c, s):
    """Roots λ of s + Σ cⱼ/(dⱼ − λ) = 0 (c > 0, s > 0), ascending, and the differences
    dⱼ − λᵢ (roots × poles) to relative accuracy; None when two poles are closer than
    POLE_GAP or a root did not converge."""
    order = np.argsort(d)
    d, c = d[order], c[order]
    N = d.size
    if N == 1:
        return d + c / s, (-c / s).reshape(1, 1)
    if np.any(np.diff(d) <= POLE_GAP * d[1:]):
        return None
    lower, upper = d, np.append(d[1:], d[-1] + c.sum() / s)
    half = 0.5 * (upper - lower)
    at_lower = s + (1.0 / (d[None, :] - (lower + half)[:, None])) @ c >= 0.0   # root below the middle
    at_lower[-1] = True                              # the last root's origin is the highest pole
    origin = np.where(at_lower, np.arange(N), np.arange(N) + 1)
    delta = d[None, :] - d[origin][:, None]          # the poles from each root's origin
    lo = np.where(at_lower, 0.0, -half)              # the root's bracket about its origin
    hi = np.where(at_lower, half, 0.0)
    hi[-1] = 2.0 * half[-1]
    tau = 0.5 * (lo + hi)
    # the middle way pairs each root's two neighbouring poles (the last root: the top two);
    # the poles below the pair and above it are summed apart: ψ < 0 < φ, no cancellation
    p = np.minimum(np.arange(N), N - 2)
    below = np.tri(N)
    below[-1, -1] = 0.0
    above = 1.0 - below
    gaps = np.empty((N, N))
    todo = np.arange(N)                              # the roots not yet at round-off
    for _ in range(ITERATIONS):
        g = delta[todo] - tau[todo, None]
        gaps[todo] = g
        t = c[None, :] / g
        t2 = t / g
        under, over = below[todo], above[todo]
        psi, dpsi = np.einsum("ij,ij->i", t, under), np.einsum("ij,ij->i", t2, under)
        phi, dphi = np.einsum("ij,ij->i", t, over), np.einsum("ij,ij->i", t2, over)
        w = s + psi + phi
        left = np.abs(w) > 16.0 * _EPS * (s + phi - psi + np.abs(tau[todo]) * (dpsi + dphi))
        if not left.any():
            return d[origin] + tau, _unsorted(gaps, order)
        todo, w, psi, phi, dpsi, dphi = todo[left], w[left], psi[left], phi[left], dpsi[left], dphi[left]
        rows = np.flatnonzero(left)
        lo[todo] = np.where(w < 0.0, tau[todo], lo[todo])
        hi[todo] = np.where(w > 0.0, tau[todo], hi[todo])
        gp, gq = g[rows, p[todo]], g[rows, p[todo] + 1]
        A = (gp + gq) * w - gp * gq * (dpsi + dphi)
        B = gp * gq * w
        C = w - gp * dpsi - gq * dphi
        root = np.sqrt(np.abs(A * A - 4.0 * B * C))
        with np.errstate(divide="ignore", invalid="ignore"):
            eta = np.where(C == 0.0, B / A, np.where(A <= 0.0, (A - root) / (2.0 * C), 2.0 * B / (A + root)))
            newton = -w / (dpsi + dphi)
        eta = np.where(~np.isfinite(eta) | (w * eta >= 0.0), newton, eta)
        step = tau[todo] + eta
        inside = (step > lo[todo]) & (step < hi[todo])
        tau[todo] = np.where(inside, step, 0.5 * (lo[todo] + hi[todo]))
    return None


def _unsorted(gaps, order):
    """The differences dⱼ − λᵢ with the poles back in their given order."""
    out = np.empty_like(gaps)
    out[:, order] = gaps
    return out
