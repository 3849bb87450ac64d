"""The numeric form of a scene for the modal kernel, built once (docs/kernel.md §1).

The reduced equations M(x) ẍ + C ẋ + K x = Q(x, ẋ) are split at the initial configuration:
the linear part (M₀ = M(x₀), C, K) is diagonalised, x = T η with Tᵀ M₀ T = I, Tᵀ K T = Ω²,
and solved exactly by `fem_impact.solvers.kernel.oscillators`; the rest (contact forces, and for
turning bodies the inertia nonlinearity) is the forcing the steps follow.

Most coordinates need no eigen-solve: a mode of a flexible body that M₀ does not couple to
any reference coordinate (free–free and articulated–free modes: S̄ = m_θf = 0) is already a
mode of the scene, T = 1/√mⱼ. Only the rest R (reference coordinates and the modes of a
clamped frame) is diagonalised densely; so a free attachment costs O(n), a rigid one O(n³)
once.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from fem_impact.model.bodies import FlexibleModel
from fem_impact.model.equations import matmul, matmul_pair

COUPLING_ZERO = 1e-12        # |M_rf| below this (relative) is round-off: the mode is decoupled
PROPORTIONAL = 1e-10         # |off-diagonal TᵀCT| below this (relative) counts as modal damping

Form = namedtuple("Form", [
    "n", "w", "z", "rigid", "nr", "r_idx", "e_idx", "phi_r", "phi_r_inv", "e_scale",
    "beta", "gamma_offset", "g_modal", "linear", "proportional",
    "speed", "duration", "force_scale", "energy_scale", "stiffness", "gravity_on", "damping_on", "c_red",
    "coupled_period", "damping_off",
    "law", "law_params", "memory0", "with_memory", "rate_dependent",
])


def reduced_linear_part(system, q=None):
    """(M(q) (N, N) dense, K (N,), C (N,)) of the reduced coordinates at the full
    configuration q (default: t = 0, M₀)."""
    q = system.q_base if q is None else q
    M_const, K, Cd, blocks = system.structural("linear_part", lambda: _constant_linear_part(system))
    M = M_const.copy()
    for i, ref_ref, ref, rr, rm, mr in blocks:
        M_rr, M_rf, _ = system.inertia_rows(i, q)
        M[rr] = M_rr[ref_ref]
        M[rm] = M_rf[ref]
        M[mr] = M_rf[ref].T
    return M, K.copy(), Cd.copy()


def _constant_linear_part(system):
    """What of `reduced_linear_part` is the same in every configuration: M without the
    flexible bodies' reference rows, K, C, and per flexible body the index blocks those
    rows fill (body, (ref, ref), ref, (r, r), (r, modes), (modes, r) in M)."""
    N = system.nfree
    M = np.zeros((N, N))
    K = np.zeros(N)
    Cd = np.zeros(N)
    blocks = []
    for i, (_, model, flexible, _, _, ref, pos) in enumerate(system._plan):
        r = len(ref)
        if not flexible:
            M[pos, pos] = np.array([model.mass, model.mass, model.inertia])[ref]
            continue
        rp, mp = pos[:r], pos[r:]
        blocks.append((i, np.ix_(ref, ref), ref, np.ix_(rp, rp), np.ix_(rp, mp), np.ix_(mp, rp)))
        M[mp, mp] = model.m_diag
        K[mp] = model.k_diag
        Cd[mp] = model.c_diag if system.effects["modal_damping"] else 0.0
    return M, K, Cd, tuple(blocks)


def decoupled(M0):
    """Reduced coordinates that M₀ couples to no other (and that carry mass alone)."""
    d = np.sqrt(np.diag(M0))
    off = np.abs(M0) / np.outer(d, d)
    np.fill_diagonal(off, 0.0)
    return off.max(axis=1, initial=0.0) <= COUPLING_ZERO


def is_linear(system):
    """True when M is constant, no quadratic-velocity force acts and every contact's
    indentation is linear in the coordinates (no contact point on a turning body)."""
    eff = system.effects
    if not system.constant_mass or eff["quadratic_velocity"]:
        return False
    turning = ["theta" not in system.held(i) for i in range(len(system.models))]
    for c in system.contacts:
        for side in (c.a, c.b):
            if side.body is not None and isinstance(system.models[side.body], FlexibleModel) \
                    and turning[side.body]:
                return False
        if c.turns_with_b and turning[c.b.body]:
            return False
    if eff["gravity"] and any(t and isinstance(m, FlexibleModel) for t, m in zip(turning, system.models)):
        return False
    return True


# coordinates from which a clamped frame's modes come from its secular equation (compiled:
# 4.0× faster than the dense solve at 61 coordinates, 1.9× at 31, 1.2× at 21,
# benchmarks/clamped_eigen.py, docs/kernel.md §5); below it the dense solve, whose roots err
# by < 1e-9 there, keeps the default 30-mode scenes' figures as they were published
ARROWHEAD_FROM = 64


def _eigen(M, K, direct=False):
    """Generalized eigenpairs (ω rad/s, Φ with Φᵀ M Φ = I, and Φ⁻¹ = Φᵀ M) of (diag K, M),
    the rigid modes (K v = 0) set exactly to ω = 0. A clamped frame's M (its rotation
    bordering the diagonal modes) of ARROWHEAD_FROM coordinates or more is solved by its
    secular equation (`arrowhead`): O(n²), and each ω² to round-off where the dense solve
    errs by ε ω_c² (9e-9 of the lowest mode's ω² at 300 modes, 3e-6 at 1000). Otherwise
    densely; `direct` calls LAPACK without numpy's wrappers, which cost a quarter of the
    solve at 30 modes: for a clamped frame's splits, which repeat it every step or two
    (`configuration_form`); SciPy's LAPACK module is imported there only, as scipy.linalg
    costs a fresh process 0.15 s that a run without splits need not pay."""
    from fem_impact.solvers.kernel.arrowhead import arrowhead_eigen
    solved = arrowhead_eigen(M, K) if M.shape[0] >= ARROWHEAD_FROM else None
    if solved is not None:
        lam, phi, phi_inv = solved
        return np.sqrt(lam), phi, phi_inv
    L_inv = _cholesky_inverse(M) if direct else np.linalg.inv(np.linalg.cholesky(M))
    A = (L_inv * K) @ L_inv.T
    lam, V = _symmetric_eigen(A) if direct else np.linalg.eigh(A)
    lam[:np.count_nonzero(K == 0.0)] = 0.0
    phi = L_inv.T @ V
    return np.sqrt(np.clip(lam, 0.0, None)), phi, phi.T @ M


def _cholesky_inverse(M):
    """L⁻¹ of M = L Lᵀ by LAPACK's potrf and trtri."""
    from scipy.linalg import lapack
    L, info = lapack.dpotrf(M, lower=1, clean=1)
    if info == 0:
        L_inv, info = lapack.dtrtri(L, lower=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"the reduced mass matrix is not positive definite (LAPACK info {info})")
    return L_inv


def _symmetric_eigen(A):
    """(eigenvalues ascending, eigenvectors) of the symmetric A by LAPACK's syevd, the
    routine numpy's eigh calls."""
    from scipy.linalg import lapack
    lam, V, info = lapack.dsyevd(A, compute_v=1, lower=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"the modal eigen-solve did not converge (LAPACK info {info})")
    return lam, V


def _modal_damping(w, phi, C):
    """(ζ per mode, proportional, off-diagonal part of ΦᵀCΦ or empty) of the diagonal
    damping C (N·s/m) in the modes Φ of frequencies w (rad/s)."""
    if not C.any():
        return np.zeros(w.shape[0]), True, np.zeros((0, 0))
    damping = phi.T @ (C[:, None] * phi)
    diag = np.diag(damping).copy()
    off = np.abs(damping - np.diag(diag)).max(initial=0.0)
    proportional = off <= PROPORTIONAL * max(np.abs(diag).max(initial=0.0), 1e-300) or off == 0.0
    damping_off = np.zeros((0, 0)) if proportional else damping - np.diag(diag)
    return np.where(w > 0, diag / (2.0 * np.where(w > 0, w, 1.0)), 0.0), proportional, damping_off


# what a Form holds of the run rather than of a configuration: the impact's scales and the
# contact laws (which read the approach speed only)
LAW_FIELDS = Form._fields[-5:]
RUN_FIELDS = ("speed", "duration", "force_scale", "energy_scale") + LAW_FIELDS


def build_form(system, speed, duration) -> Form:
    """The modal form; `speed` (m/s) and `duration` (s) are the impact's scales. All but
    these scales depends on the structure only, so it is built once per structure
    (`System.structural`) and shared, read-only by convention, by the forms made from it."""
    base = system.structural("form", lambda: _modal_form(system))
    return base._replace(speed=float(speed), duration=float(duration),
                         force_scale=float(force_scale(system, speed, duration)),
                         energy_scale=0.5 * min(m.mass for m in system.models) * speed ** 2,
                         **dict(zip(LAW_FIELDS, contact_laws(system, speed))))


def configuration_form(system, form, q) -> Form:
    """The modal form of `system` at the full configuration q with the run's fields
    (`RUN_FIELDS`) taken from `form`: a clamped frame split at its own configuration as
    its run goes (`relinearised`)."""
    split = _modal_form(system, q=q, run=form)
    return split._replace(**{name: getattr(form, name) for name in RUN_FIELDS})


def _modal_form(system, q=None, run=None) -> Form:
    """The Form at the full configuration q (default: t = 0) but for the impact's scales
    (speed, duration, force and energy scales, the contact laws, which read the approach
    speed): NaN and None there. With `run`, the Form of the run it splits, it keeps that
    run's diagonalised and decoupled coordinates (whatever M(q) couples beyond them is
    forcing, as is all of M(x) − M(q) between splits) and coupled period, and its
    eigen-solve calls LAPACK directly (`_eigen`); without, they are found from M(q)."""
    q0 = system.q_base if q is None else q
    M0, K, Cd = reduced_linear_part(system, q0)
    if run is None:
        free_mode = decoupled(M0) & (K > 0)
        r_idx, e_idx = np.nonzero(~free_mode)[0], np.nonzero(free_mode)[0]
    else:
        r_idx, e_idx = run.r_idx, run.e_idx
    m_e = np.diag(M0)[e_idx]
    w_e = np.sqrt(K[e_idx] / m_e)
    z_e = Cd[e_idx] / (2.0 * m_e * w_e)
    if r_idx.size:
        M_r = M0 if r_idx.size == M0.shape[0] else M0[np.ix_(r_idx, r_idx)]   # a clamped frame: all
        w_r, phi_r, phi_r_inv = _eigen(M_r, K[r_idx], direct=run is not None)
        z_r, proportional, damping_off = _modal_damping(w_r, phi_r, Cd[r_idx])
    else:
        w_r, z_r, phi_r, phi_r_inv, proportional = (np.zeros(0),) * 2 + (np.zeros((0, 0)),) * 2 + (True,)
        damping_off = np.zeros((0, 0))
    w = np.concatenate([w_r, w_e])
    z = np.concatenate([z_r, z_e])
    e_scale = 1.0 / np.sqrt(m_e)
    beta, offset = [], []
    for c in system.contacts:
        gamma, grad = c.indentation_gradient(system.models, q0)
        b = grad[system.free]
        beta.append(np.concatenate([phi_r.T @ b[r_idx], b[e_idx] * e_scale]))
        offset.append(gamma - b @ q0[system.free])
    G = np.zeros(len(q0))
    if system.effects["gravity"]:
        for s, model, *_ in system._plan:
            G[s] += model.gravity_force(q0[s], system.gravity)
    Gr = G[system.free]
    g_modal = np.concatenate([phi_r.T @ Gr[r_idx], Gr[e_idx] * e_scale])
    linear = system.structural("linear", lambda: is_linear(system))
    return Form(len(w), w, z, w == 0.0, len(r_idx), r_idx, e_idx, phi_r, phi_r_inv, e_scale,
                np.array(beta).reshape(len(system.contacts), len(w)), np.array(offset),
                g_modal, linear and proportional, proportional,
                np.nan, np.nan, np.nan, np.nan,
                np.array([c.stiffness for c in system.contacts]), bool(system.effects["gravity"]),
                bool(system.effects["modal_damping"]), Cd,
                coupled_period(system, w_r) if run is None else run.coupled_period,
                np.ascontiguousarray(damping_off), *(None,) * 5)


def contact_laws(system, speed):
    """(law codes (K,), parameters (K, 6), initial memories (K, 5), any law with memory,
    any rate-dependent law) of the scene's contacts (fem_impact.contact.laws); a viscous law with a
    target restitution takes the impact's approach speed as its v⁻."""
    from fem_impact.contact import laws
    codes, params, memory = [], [], []
    for c in system.contacts:
        code, p = laws.law_parameters(system.scene.contacts[c.name], speed)
        codes.append(code)
        params.append(p)
        memory.append(laws.initial_memory(code, p))
    K = len(codes)
    return (np.array(codes, dtype=np.int64), np.array(params).reshape(K, laws.PARAMS_SIZE),
            np.array(memory).reshape(K, laws.MEMORY_SIZE), any(laws.has_memory(c) for c in codes),
            any(laws.is_rate_dependent(c) for c in codes))


STRONG_COUPLING = 1e-2      # scaled reference inertia beside the modes below which a frame is "clamped"


def coupled_period(system, w_r):
    """1/ω_c (s) of the highest diagonalised mode when a turning body's frame is clamped
    (its reference inertia left beside the modes, `reference_inertia_margins`, is below
    STRONG_COUPLING): then M(q) changes that mode's frequency by O(1), so the kernel
    re-splits it at its own configuration as the run goes (`relinearised`). Infinite
    otherwise (and for linear scenes, where M is constant)."""
    from fem_impact.model.system import reference_inertia_margins
    if is_linear(system) or not w_r.size:
        return np.inf
    margins = reference_inertia_margins(system)
    if not margins or min(margins.values()) >= STRONG_COUPLING:
        return np.inf
    return 1.0 / w_r.max()


def force_scale(system, speed, duration):
    """Peak-force scale of the impact (N): the rigid effective mass stopped in about a
    third of the contact time; sets the collocation's convergence threshold."""
    masses = [m.mass for m in system.models]
    return 3.0 * min(masses) * speed / duration


def to_modal(F, x):
    """η = T⁻¹ x."""
    out = np.empty(F.n)
    to_modal_into(F.nr, F.r_idx, F.e_idx, F.phi_r_inv.T, F.e_scale, x, out)
    return out


def to_modal_into(nr, r_idx, e_idx, phi_r_inv_t, e_scale, x, eta):
    """η = T⁻¹ x into eta (T: the dense block phi_r on the coordinates r_idx, the scales
    e_scale on e_idx). The dense block comes transposed, (T⁻¹)ᵀ: compiled, xᵀ(T⁻¹)ᵀ is a
    loop whose inner index runs along a row, over independent sums, which vectorises;
    T⁻¹x row by row is one chain of dependent additions (7× slower at 301 coordinates,
    `benchmarks/modal_transform.py`). Both add the same products in the same order."""
    eta[:nr] = matmul(x[r_idx], phi_r_inv_t)
    eta[nr:] = x[e_idx] / e_scale


def to_physical_into(nr, r_idx, e_idx, phi_r_t, e_scale, eta, vel, x, xd):
    """x = T η and ẋ = T η̇ into x, xd, for one state (n,): one pass over the dense block,
    which comes transposed (`to_modal_into`), each sum `matmul`'s in its order."""
    x[r_idx], xd[r_idx] = matmul_pair(eta[:nr], vel[:nr], phi_r_t)
    x[e_idx] = eta[nr:] * e_scale
    xd[e_idx] = vel[nr:] * e_scale


def to_physical(F, eta):
    """x = T η; η of shape (n,), or (n, m) for m states at once (a state per column)."""
    x = np.empty(eta.shape)
    x[F.r_idx] = F.phi_r @ eta[:F.nr]
    x[F.e_idx] = (eta[F.nr:].T * F.e_scale).T
    return x
