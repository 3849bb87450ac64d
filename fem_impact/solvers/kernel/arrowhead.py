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
ε ω_c² in every eigenvalue. O(n²) a solve, in loops numba compiles (`clamped_modes`; the
passes over the poles in SIMD lanes, `VECTORISED`): 0.51 ms at 300 modes against the
dense solve's 13.5 (O(n³)), 0.05 against 0.09 at 30 (`benchmarks/clamped_eigen.py`).
"""

from __future__ import annotations

import math

import numpy as np

from fem_impact.model.equations import vector_dot

ITERATIONS = 40          # the middle way converges in a few; a root still out after these: dense
POLE_GAP = 1e-12         # relative gap below which two poles count as one (the dense solve serves)
_EPS = float(np.finfo(float).eps)


def arrowhead_eigen(M, K):
    """(λ ascending (rad²/s²), Φ with Φᵀ M Φ = I and Φᵀ K Φ = diag λ, Φ⁻¹ = Φᵀ M) of the
    pencil (diag K, M), or None when it is not one coordinate without stiffness bordering
    a diagonal block with distinct frequencies, or a root did not converge: the dense
    solve serves those, and it serves where numba does not run (FEM_IMPACT_JIT=0 or no
    numba): `clamped_modes`' scalar loops interpreted take about 15 times the dense
    solve (0.27–0.52 s against 24–31 ms at 300 modes, two runs). Φ and Φ⁻¹ come as
    transposed views of C-ordered arrays, the layout the nonlinear loop reads them in
    (`form.to_modal_into`)."""
    global _CLAMPED_MODES
    n = M.shape[0]
    soft = np.flatnonzero(K == 0.0)
    if n < 2 or soft.size != 1 or (K < 0.0).any():
        return None
    a = int(soft[0])
    f = np.flatnonzero(np.arange(n) != a)
    diag, border = np.diag(M).copy(), M[:, a].copy()
    border[a] = 0.0
    # nothing off the diagonal but row and column a (counted, as M is n² and the rest O(n))
    if np.count_nonzero(M) != np.count_nonzero(diag) + np.count_nonzero(border) + np.count_nonzero(M[a, f]):
        return None
    m, k, b = diag[f], K[f], border[f]
    schur = M[a, a] - np.sum(b * b / m)
    if not (m > 0.0).all() or not schur > 0.0:
        raise np.linalg.LinAlgError("the reduced mass matrix is not positive definite (the reference "
                                    f"inertia beside the modes is {schur:.3g})")
    d = k / m
    c = b * b * d / m
    coupled = np.flatnonzero(c > 0.0)
    poles = coupled[np.argsort(d[coupled], kind="stable")]
    if not poles.size or np.any(np.diff(d[poles]) <= POLE_GAP * d[poles][1:]):
        return None
    if _CLAMPED_MODES is None:
        from fem_impact.solvers.kernel import jit
        _CLAMPED_MODES = jit.compiled_function(clamped_modes)
    if _CLAMPED_MODES is clamped_modes:      # not compiled: its loops would cost 15× the dense solve
        return None
    lam, phi_t, mass_phi = np.empty(n), np.zeros((n, n)), np.empty((n, n))
    try:
        solved = _CLAMPED_MODES(a, f, diag, border, d, c, poles, float(schur), lam, phi_t, mass_phi)
    except ZeroDivisionError:        # a root on a pole (Python's division, or compiled 1/√): dense
        solved = False
    if not solved:
        return None
    order = np.argsort(lam, kind="stable")
    if (order != np.arange(n)).any():             # modes the rotation does not reach, in between
        lam, phi_t, mass_phi = lam[order], phi_t[order], mass_phi[:, order]
    return lam, phi_t.T, mass_phi.T


_CLAMPED_MODES = None


def clamped_modes(a, f, diag, border, d, c, poles, s, lam, phi_t, mass_phi):
    """The modes of the pencil, unsorted, into lam, the rows of phi_t (Φᵀ, zeroed) and
    mass_phi (M Φ): the rigid rotation, the coupled modes from the secular equation with
    the poles d[poles] (ascending, distinct) and the modes the rotation does not reach
    (c = 0). Compiled where numba is installed (`jit.compiled_function`): loops over the
    n² entries, 0.51 ms at 300 modes where the same iteration written in NumPy over all
    roots at once took 5.2 (docs/kernel.md §5). False if a root did not converge."""
    n, N = diag.shape[0], poles.shape[0]
    dp, cp = np.empty(N), np.empty(N)
    for j in range(N):
        dp[j], cp[j] = d[poles[j]], c[poles[j]]
    top = dp[N - 1] + cp.sum() / s                  # the last root lies below
    g, ratio, cols = np.empty(N), np.empty(N), np.empty(N, dtype=np.int64)
    for j in range(N):
        cols[j] = f[poles[j]]
        ratio[j] = border[cols[j]] / diag[cols[j]]
    lam[0], phi_t[0, a] = 0.0, 1.0 / math.sqrt(diag[a])
    for i in range(N):
        if N == 1:
            root = dp[0] + cp[0] / s
            g[0] = dp[0] - root
        else:
            root = secular_root(dp, cp, s, i, top, g)
        if not math.isfinite(root):
            return False
        # x = [1, λ bⱼ / (kⱼ − λ mⱼ)] = [1, λ bⱼ / (mⱼ (dⱼ − λ))], normed by xᵀMx = λ f′(λ);
        # g becomes 1/(dⱼ − λ)
        slope = inverted_slope(cp, g)
        unit = 1.0 / math.sqrt(root * slope)
        lam[1 + i], phi_t[1 + i, a] = root, unit
        mode = phi_t[1 + i]
        scale = root * unit
        for j in range(N):
            mode[cols[j]] = scale * ratio[j] * g[j]
    r = 1 + N
    for j in range(f.shape[0]):
        if c[j] == 0.0:
            lam[r], phi_t[r, f[j]] = d[j], 1.0 / math.sqrt(diag[f[j]])
            r += 1
    # M Φ, M diagonal but for row and column a, a mode (a row of Φᵀ, read along) at a time:
    # 0.11 ms at 300 modes against 0.27 reading Φᵀ down its columns
    for q in range(n):
        mode = phi_t[q]
        at_a = mode[a]
        for i in range(n):
            mass_phi[i, q] = diag[i] * mode[i] + border[i] * at_a
        mass_phi[a, q] += vector_dot(border, mode)
    return True


def secular_root(d, c, s, i, top, g):
    """Root i (NaN if it did not converge) between poles dᵢ and dᵢ₊₁ (the last: below
    `top`), found relative to its nearer pole, and the differences dⱼ − λ into g (N,).
    The middle way pairs the root's two neighbouring poles (the last root: the top two);
    the poles below the pair and above it are summed apart: ψ < 0 < φ, no cancellation.
    The first iterate is the middle between the poles, whose sign says which is nearer:
    that pole becomes the origin, and the first step starts from there (a pass over the
    poles fewer than testing the middle apart: 4.5 passes a root at 300 modes, not 5.3)."""
    N = d.shape[0]
    half = 0.5 * ((d[i + 1] if i < N - 1 else top) - d[i])
    p = min(i, N - 2)
    origin, tau, lo, hi = d[i], half, 0.0, 2.0 * half       # the last root: about the top pole
    for iteration in range(ITERATIONS):
        psi, dpsi = pole_sums(d[:p + 1], c[:p + 1], origin, tau, g[:p + 1])
        phi, dphi = pole_sums(d[p + 1:], c[p + 1:], origin, tau, g[p + 1:])
        w = s + psi + phi
        if iteration == 0 and i < N - 1 and w < 0.0:        # above the middle: origin dᵢ₊₁
            origin, tau, lo, hi = d[i + 1], -half, -half, 0.0
        if math.isfinite(w) and abs(w) <= 16.0 * _EPS * (s + phi - psi + abs(tau) * (dpsi + dphi)):
            return origin + tau
        if w < 0.0:
            lo = tau
        elif w > 0.0:
            hi = tau
        step = tau + _middle_way_step(w, g[p], g[p + 1], dpsi, dphi)
        tau = step if lo < step < hi else 0.5 * (lo + hi)
    return math.nan


def pole_sums(d, c, origin, tau, g):
    """(Σ cⱼ/gⱼ, Σ cⱼ/gⱼ²) over the poles d (weights c), gⱼ = (dⱼ − origin) − τ into g:
    one division a pole, the solve's cost. Compiled with its sums reassociated and IEEE
    division (`VECTORISED`), on whole arrays (slices: an index from 0 needs no negative
    wraparound, which would make its loads gathers), its loop runs in SIMD lanes; the
    terms of each sum share one sign, so their order moves it by rounding only."""
    s = ds = 0.0
    for j in range(d.shape[0]):
        g[j] = (d[j] - origin) - tau
        inverse = 1.0 / g[j]
        t = c[j] * inverse
        s += t
        ds += t * inverse
    return s, ds


def inverted_slope(c, g):
    """f′(λ)'s sum Σ cⱼ/gⱼ², g = dⱼ − λ replaced by its inverse (`VECTORISED` alike)."""
    slope = 0.0
    for j in range(g.shape[0]):
        g[j] = 1.0 / g[j]
        slope += c[j] * g[j] * g[j]
    return slope


# numba's options of the functions above (`compiling.register_jitable`): a sum that may be
# reassociated, and division without Python's zero check (whose branch keeps a loop
# scalar): a trial on a pole (the bracket excludes the poles, so only by a bug) would give
# an infinite w, which `secular_root` never accepts and bisects away
VECTORISED = {"fastmath": {"reassoc"}, "error_model": "numpy"}
pole_sums.jit_options = inverted_slope.jit_options = VECTORISED


def _middle_way_step(w, gp, gq, dpsi, dphi):
    """The correction of τ from the rational model through the two neighbouring poles (gaps
    gp, gq to the current τ), or Newton's where that model's root is not finite or points
    the wrong way (NaN if neither is: the caller bisects)."""
    A = (gp + gq) * w - gp * gq * (dpsi + dphi)
    B = gp * gq * w
    C = w - gp * dpsi - gq * dphi
    root = math.sqrt(abs(A * A - 4.0 * B * C))
    eta = math.nan
    if C == 0.0:
        if A != 0.0:
            eta = B / A
    elif A <= 0.0:
        eta = (A - root) / (2.0 * C)
    elif A + root != 0.0:
        eta = 2.0 * B / (A + root)
    if math.isfinite(eta) and w * eta < 0.0:
        return eta
    return -w / (dpsi + dphi) if dpsi + dphi > 0.0 else math.nan
