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
    w, phi = _eigen(M, K, direct)
    n = len(K)
    assert np.max(np.abs(phi.T @ M @ phi - np.eye(n))) < 1e-9
    assert np.max(np.abs(phi.T @ (K[:, None] * phi) - np.diag(w ** 2))) < 1e-9 * w.max() ** 2
    reference = np.sqrt(np.clip(sla.eigh(np.diag(K), M, eigvals_only=True), 0.0, None))
    assert np.max(np.abs(w - reference)) < 1e-8 * w.max()
    with pytest.raises(np.linalg.LinAlgError, match="not positive definite"):
        _eigen(M - 2.0 * np.eye(n) * np.abs(np.diag(M)).max(), K, direct)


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
    a run shorter than the threshold prints nothing."""
    from fem_impact.solvers.kernel import relinearised
    scene = fem_impact.load_scene("transverse-rigid", ["solver.jit=false"])
    fem_impact.simulate(scene)
    assert capsys.readouterr().err == ""
    monkeypatch.setattr(relinearised, "LONG_RUN_NOTICE_S", 0.0)
    fem_impact.simulate(scene)
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1 and "still running" in lines[0]
    assert "31 coordinates" in lines[0] and "1 split so far" in lines[0]
