"""A clamped frame's trajectory rebuilds each step's own modal form (solvers/kernel/relinearised.py)."""

import numpy as np
import pytest

import fem_impact
from fem_impact.solvers.kernel import collocation as col
from fem_impact.solvers.kernel.form import to_physical


@pytest.mark.timeout(60)
def test_each_step_ends_where_the_next_starts_in_its_rebuilt_form():
    """The dense output of step j at s = 1, from step j's form rebuilt from its split
    configuration (`StepForms`), is the state step j + 1 starts from: to 1e-10 of each
    coordinate's scale (30 modes; measured 3.2e-13, the round-off of transforms whose
    condition grows with the frame's small reference inertia, S/I_O = 1.5e-6; read in the
    form of t = 0 instead, the step ends are off by up to 2.5e2)."""
    result = fem_impact.simulate(fem_impact.load_scene("transverse-rigid", [
        "solver.jit=false"]))
    traj, R = result.trajectory, result.trajectory.record
    states = traj.state_array[:, :-1]
    scale = np.abs(states).max(axis=0) + 1e-300
    assert traj.steps > 50
    for j in range(traj.steps - 1):
        F = traj._form_of(j)
        eta, vel = col.dense(F, R.h[j], R.eta[j], R.vel[j], col.forcing(F, R.rest[j], R.u[j]), 1.0)
        end = np.concatenate([to_physical(F, eta), to_physical(F, vel)])
        assert np.max(np.abs(end - states[j + 1]) / scale) < 1e-10, j
    samples = traj.sample(np.linspace(0.0, traj.t_end, 50))          # histories read these
    assert np.isfinite(samples).all() and samples.shape == (50, states.shape[1] + 1)


@pytest.mark.timeout(60)
def test_a_split_serves_two_steps_above_the_margin_and_one_below():
    """`relinearised.steps_per_split`: consecutive steps share a split two by two while the
    frame's scaled reference inertia beside the modes is at least 1e-7 (30 modes: 1.5e-6),
    and each step has its own below (100 modes: 4.1e-8), where a split serving two steps
    moved e by 1.4e-8 to 2.1e-8 at 300 modes (docs/kernel.md §5). Only the last call may
    end after one step (separation for good); the steps that share a split share its
    rebuilt form."""
    from fem_impact.solvers.kernel.relinearised import steps_per_split
    for modes, per in ((30, 2), (100, 1)):
        result = fem_impact.simulate(fem_impact.load_scene("transverse-rigid", [
            f"bodies.beam.modes.count={modes}", "solver.jit=false"]))
        assert steps_per_split(result.system) == per
        splits = result.trajectory._step_forms.splits
        distinct = 1 + int(np.any(splits[1:] != splits[:-1], axis=1).sum())
        assert distinct == -(-result.trajectory.steps // per), modes
        shared = result.trajectory._form_of(0) is result.trajectory._form_of(1)
        assert shared == (per == 2)                  # a shared split is rebuilt once


def _split_at_a_turned_configuration():
    from fem_impact.model.system import build_system
    from fem_impact.simulation import time_scales
    from fem_impact.solvers.kernel.form import build_form
    system = build_system(fem_impact.load_scene("transverse-rigid"))
    form = build_form(system, *time_scales(system))
    q = system.q_base.copy()
    x = system.initial_state()[:system.nfree]
    x[0] += 0.3                                   # the frame turned by 0.3 rad
    x[1:4] += np.array([1e-4, -3e-5, 1e-5])       # and bent
    q[system.free] = x
    return system, form, q


@pytest.mark.timeout(30)
@pytest.mark.parametrize("direct", [False, True])
def test_the_modes_of_a_split_are_mass_orthonormal_and_diagonalise_the_stiffness(direct):
    """`form._eigen` (through numpy, and with LAPACK called directly as a split does) on a
    clamped frame's M(q) at a turned, bent configuration (30 modes, S/I_O = 1.5e-6, M's
    condition 2.4e7): Φᵀ M Φ = I to 1e-9 (the round-off ε·cond(M) ≈ 5e-9 bounds it;
    measured 4.8e-11 and 3.0e-11) and Φᵀ K Φ = Ω² to 1e-9 of
    ω_max² (measured 1.3e-15); the frequencies those of SciPy's generalized `eigh` to 1e-8
    of ω_max (½ ε·cond(M) ≈ 3e-9 for any backward-stable solver; measured 1.6e-15). A
    mass matrix that is not positive definite is refused by a LinAlgError that says so."""
    import scipy.linalg as sla

    from fem_impact.solvers.kernel.form import _eigen, reduced_linear_part
    system, _, q = _split_at_a_turned_configuration()
    M, K, _ = reduced_linear_part(system, q)
    w, phi, _ = _eigen(M, K, direct)
    n = len(K)
    assert np.max(np.abs(phi.T @ M @ phi - np.eye(n))) < 1e-9
    assert np.max(np.abs(phi.T @ (K[:, None] * phi) - np.diag(w ** 2))) < 1e-9 * w.max() ** 2
    reference = np.sqrt(np.clip(sla.eigh(np.diag(K), M, eigvals_only=True), 0.0, None))
    assert np.max(np.abs(w - reference)) < 1e-8 * w.max()
    with pytest.raises(np.linalg.LinAlgError, match="not positive definite"):
        _eigen(M - 2.0 * np.eye(n) * np.abs(np.diag(M)).max(), K, direct)


def _secular_residuals(M, K, lam):
    """Per nonzero λ, the Newton correction f(λ)/f′(λ)/λ of the clamped frame's secular
    equation evaluated in extended precision: how far λ is from the root, relative. Its
    coefficients are formed in double precision, as `arrowhead` forms them: S = I − Σb²/m
    cancels to 1.5e-6 of I at 30 modes, so the coupled root moves by ε I/S with the data's
    own rounding, which no solver of M in double precision can remove."""
    ld = np.longdouble
    m, k, b = np.diag(M)[1:], K[1:], M[1:, 0]
    d, c = (k / m).astype(ld), (b * b * (k / m) / m).astype(ld)
    s = ld(M[0, 0] - np.sum(b * b / m))
    out = []
    for value in lam[lam > 0].astype(ld):
        gaps = d - value
        out.append(float((s + np.sum(c / gaps)) / np.sum(c / gaps ** 2) / value))
    return np.abs(out)


@pytest.mark.timeout(60)
@pytest.mark.parametrize("modes", [30, 300])
def test_a_clamped_frames_modes_are_its_secular_roots_to_round_off(modes):
    """`arrowhead.arrowhead_eigen` on the clamped frame's M(q) (its rotation bordering the
    modes) at a turned, bent configuration: every λ is a root of the secular equation to
    1e-14 relative (measured ≤ 2.3e-15 in extended precision; the dense solve of L⁻¹KL⁻ᵀ
    misses by 6.3e-11 at 30 modes and 9.0e-9 at 300, its error ε ω_c² against the lowest
    ω²); Φᵀ M Φ = I to 1e-9, the round-off ε·cond(M) ≈ 5e-9 (measured 3.4e-11 and 5.9e-12,
    as the dense solve's), Φᵀ K Φ = diag λ to 1e-12 of λ_max (measured 5e-16); Φ⁻¹ = Φᵀ M;
    and λ = 0 once, the rigid rotation."""
    from fem_impact.solvers.kernel.arrowhead import arrowhead_eigen
    from fem_impact.solvers.kernel.form import ARROWHEAD_FROM, _eigen

    M, K = _turned_bent_pencil(modes)
    lam, phi, phi_inv = arrowhead_eigen(M, K)
    n = len(K)
    assert np.all(np.diff(lam) > 0.0) and lam[0] == 0.0
    assert _secular_residuals(M, K, lam).max() < 1e-14
    assert np.max(np.abs(phi.T @ M @ phi - np.eye(n))) < 1e-9
    assert np.max(np.abs(phi.T @ (K[:, None] * phi) - np.diag(lam))) < 1e-12 * lam.max()
    assert np.max(np.abs(phi_inv - phi.T @ M)) < 1e-12 * np.abs(phi_inv).max()
    w, _, _ = _eigen(M, K, True)                 # a split's solve: this one from ARROWHEAD_FROM on
    if n >= ARROWHEAD_FROM:
        assert np.array_equal(w, np.sqrt(lam))
    else:
        assert np.max(np.abs(w - np.sqrt(lam))) < 1e-8 * w.max()


def _turned_bent_pencil(modes):
    """(M, K) of the clamped frame with `modes` cantilever modes, turned by 0.3 rad and bent."""
    from fem_impact.model.system import build_system
    from fem_impact.solvers.kernel.form import reduced_linear_part
    system = build_system(fem_impact.load_scene("transverse-rigid", [f"bodies.beam.modes.count={modes}"]))
    q = system.q_base.copy()
    x = q[system.free]
    x[0] += 0.3
    x[1:4] += np.array([1e-4, -3e-5, 1e-5])
    q[system.free] = x
    M, K, _ = reduced_linear_part(system, q)
    return M, K


@pytest.mark.timeout(60)
def test_the_clamped_modes_are_plain_python_and_the_dense_solve_serves_uncompiled(monkeypatch):
    """`arrowhead.clamped_modes` is numba-shaped Python: run interpreted it gives the
    compiled one's modes (to 1e-13 of each array's largest entry: the two may contract
    products into fused multiply-adds differently, nothing else). Where it would run
    interpreted (no numba, FEM_IMPACT_JIT=0) `arrowhead_eigen` declines: its loops would
    cost about 15 times the dense solve at 300 modes."""
    from fem_impact.solvers.kernel import arrowhead
    M, K = _turned_bent_pencil(30)
    compiled = arrowhead.arrowhead_eigen(M, K)
    monkeypatch.setattr(arrowhead, "_CLAMPED_MODES", lambda *args: arrowhead.clamped_modes(*args))
    interpreted = arrowhead.arrowhead_eigen(M, K)
    for a, b in zip(compiled, interpreted):
        assert np.max(np.abs(a - b)) <= 1e-13 * np.abs(a).max()
    monkeypatch.setattr(arrowhead, "_CLAMPED_MODES", arrowhead.clamped_modes)
    assert arrowhead.arrowhead_eigen(M, K) is None


@pytest.mark.timeout(30)
def test_other_pencils_are_left_to_the_dense_solve():
    """Two coordinates without stiffness, a coupling off the border or two equal
    frequencies: not the clamped frame's shape, so `arrowhead_eigen` declines (None) and
    `form._eigen` solves densely; one mode alone is solved in closed form."""
    from fem_impact.solvers.kernel.arrowhead import arrowhead_eigen
    M = np.array([[2.0, 0.3, 0.2], [0.3, 1.0, 0.0], [0.2, 0.0, 1.5]])
    K = np.array([0.0, 4.0, 9.0])
    assert arrowhead_eigen(M, K) is not None
    assert arrowhead_eigen(M, np.array([0.0, 0.0, 9.0])) is None
    coupled = M.copy()
    coupled[1, 2] = coupled[2, 1] = 0.1
    assert arrowhead_eigen(coupled, K) is None
    assert arrowhead_eigen(np.diag([2.0, 1.0, 1.0]) + np.pad([[0, .3, .2], [.3, 0, 0], [.2, 0, 0]], 0),
                           np.array([0.0, 4.0, 4.0])) is None
    assert arrowhead_eigen(np.diag([2.0, 1.0, 1.5]), K) is None       # nothing coupled
    lam, phi, phi_inv = arrowhead_eigen(np.array([[2.0, 0.5], [0.5, 1.0]]), np.array([0.0, 4.0]))
    assert lam[0] == 0.0 and lam[1] == 4.0 + 1.0 / 1.75    # d + c/S: d = 4, c = b²d/m = 1, S = 1.75
    assert np.abs(phi_inv @ phi - np.eye(2)).max() < 1e-15


@pytest.mark.timeout(30)
def test_a_split_keeps_its_runs_partition_and_equals_a_form_found_from_scratch():
    """`configuration_form` takes the diagonalised and decoupled coordinates and the coupled
    period from its run's form instead of finding them from M(q) again, and calls LAPACK
    directly: at a turned, bent configuration its frequencies, transforms and contact
    gradients are those of a form built from scratch there (numpy's wrappers), each mode up
    to its sign, within 1e-8 of each array's largest entry (the round-off ε·cond(M) ≈ 5e-9
    bounds them; measured 2.2e-14 on ω, 1.3e-12 on Φ⁻¹)."""
    from fem_impact.solvers.kernel.form import _modal_form, configuration_form
    system, form, q = _split_at_a_turned_configuration()
    split, scratch = configuration_form(system, form, q), _modal_form(system, q=q)
    assert np.array_equal(split.r_idx, scratch.r_idx) and np.array_equal(split.e_idx, scratch.e_idx)
    sign = np.sign(np.sum(split.phi_r * scratch.phi_r, axis=0))
    for a, b in ((split.w, scratch.w), (split.phi_r * sign, scratch.phi_r),
                 (split.phi_r_inv * sign[:, None], scratch.phi_r_inv),
                 (split.beta * sign, scratch.beta)):
        assert np.max(np.abs(a - b)) <= 1e-8 * np.abs(b).max()
    assert split.speed == form.speed and split.coupled_period == form.coupled_period


@pytest.mark.timeout(60)
def test_a_long_clamped_run_says_once_that_it_is_still_running(monkeypatch, capsys):
    """Past LONG_RUN_NOTICE_S of wall time (here 0 s) a clamped-frame run prints one line
    on stderr: its size, the splits so far and its simulated time against the contact's;
    a run shorter than the threshold prints nothing. The time counts from the first
    split's end, as that split may have compiled the nonlinear loop (a minute of CPU that
    is not the run's: it had made a 31-coordinate run say it was still running)."""
    from fem_impact.solvers.kernel import relinearised
    scene = fem_impact.load_scene("transverse-rigid", ["solver.jit=false"])
    fem_impact.simulate(scene)              # the compiled pieces it calls built (said once) or loaded
    capsys.readouterr()
    fem_impact.simulate(scene)
    assert capsys.readouterr().err == ""
    monkeypatch.setattr(relinearised, "LONG_RUN_NOTICE_S", 0.0)
    fem_impact.simulate(scene)
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1 and "still running" in lines[0]
    assert "31 coordinates" in lines[0] and "2 splits so far" in lines[0]

