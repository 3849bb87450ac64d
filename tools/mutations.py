"""Physics mutations for tools/mutation_test.py: each a small, plausible slip in the model.

A mutation is (name, file, old text, new text, description, hint): `old` must occur
exactly once in `file` (relative to the repository root), else the runner reports it as
"stale" (not found) or "ambiguous" (found more than once) instead of skipping it. `hint`
lists the test files expected to catch it; they run first, so a caught mutant stops early
(pytest -x), but the whole selection still runs for a mutant they miss.

After a rewrite, update `old`/`new` of the mutations reported as stale so that they
express the same slip in the new code (`python tools/mutation_test.py --list`).
"""

from __future__ import annotations

from typing import NamedTuple


class Mutation(NamedTuple):
    name: str
    file: str
    old: str
    new: str
    description: str
    hint: tuple = ()


PHYSICAL = "tests/validation/test_physical_checks.py"
BODIES = "tests/unit/test_bodies.py"
CONSERVATION = "tests/validation/test_conservation.py"
WAVE = "tests/validation/test_wave_solution.py"
PAPER = "tests/validation/test_paper.py"

MUTATIONS = (
    # ---- the four the suite used to miss (issue 9)
    Mutation("m_Rf sign", "fem_impact/model/equations.py",
             "M_rf[0] = co * sbar[0] - si * sbar[1]                  # A S̄\n"
             "    M_rf[1] = si * sbar[0] + co * sbar[1]",
             "M_rf[0] = -(co * sbar[0] - si * sbar[1])\n    M_rf[1] = -(si * sbar[0] + co * sbar[1])",
             "sign of the translation–mode coupling m_Rf = A S̄ in M (both off-diagonal blocks)",
             (PHYSICAL, BODIES)),
    Mutation("damping 2ζω -> ζω", "fem_impact/model/bodies.py",
             "c_diag[sl] = 2.0 * spec.damping_ratio", "c_diag[sl] = 1.0 * spec.damping_ratio",
             "modal damping c = ζω m instead of 2ζω m", (PHYSICAL,)),
    Mutation("gyroscopic sign", "fem_impact/model/bodies.py",
             "gyro[ia, ib] = -cross\n    gyro[ib, ia] = cross.T",
             "gyro[ia, ib] = cross\n    gyro[ib, ia] = -cross.T",
             "sign of the axial–bending coupling G = ∫ρA SᵀJS (in M and in Q_v alike)", (BODIES,)),
    Mutation("I_O for I(q) in momenta", "fem_impact/model/bodies.py",
             "return gen[:2], gen[2], M_rr[2, 2],", "return gen[:2], gen[2], self.inertia_origin,",
             "rigid-body-equivalent ω = H/I_O instead of H/I(q)", (PHYSICAL, BODIES)),
    # ---- inertia and forces of the flexible body
    Mutation("I_O for I(q) in M", "fem_impact/model/equations.py",
             "M_rr[2, 2] = inertia_origin + ((s_x + moment) @ qf",
             "M_rr[2, 2] = inertia_origin + 0.0 * ((s_x + moment) @ qf",
             "the mass matrix keeps the undeformed I_O", (BODIES,)),
    Mutation("centrifugal sign", "fem_impact/model/equations.py",
             "q_v[3:] = w * w * moment", "q_v[3:] = -w * w * moment",
             "centrifugal force on the modes pulls inward", (BODIES, PHYSICAL)),
    Mutation("no centrifugal softening", "fem_impact/model/equations.py",
             "moment = s_x + m_diag * qf if deformation else s_x", "moment = s_x",
             "centrifugal load on the undeformed body only (the u-term dropped)", (BODIES, PHYSICAL)),
    Mutation("Coriolis factor", "fem_impact/model/equations.py",
             "q_v[3:] -= 2.0 * w * (gyro @ qdf)", "q_v[3:] -= 1.0 * w * (gyro @ qdf)",
             "Coriolis force between axial and bending modes halved", (BODIES,)),
    Mutation("axial rigidity +1 %", "fem_impact/model/bodies.py",
             "rigid.append(body.youngs_modulus * body.area)",
             "rigid.append(1.01 * body.youngs_modulus * body.area)",
             "EA 1 % too stiff in the modal stiffness", (WAVE, PAPER)),
    Mutation("gravity torque sign", "fem_impact/model/equations.py",
             "out[2] = jc0 * g[0] + jc1 * g[1]", "out[2] = -(jc0 * g[0] + jc1 * g[1])",
             "gravity's moment on a flexible body reversed", ("tests/unit/test_effects.py",)),
    # ---- contact
    Mutation("Hertz exponent", "fem_impact/contact/hertz.py",
             "return stiffness * gamma * np.sqrt(gamma)", "return stiffness * gamma ** 1.4",
             "F = K_h γ^1.4 instead of γ^1.5", ("tests/unit/test_contact.py",)),
    Mutation("Hertz energy factor", "fem_impact/contact/hertz.py",
             "return 0.4 * stiffness * gamma * gamma * np.sqrt(gamma)",
             "return 0.5 * stiffness * gamma * gamma * np.sqrt(gamma)",
             "contact energy ½K_hγ^{5/2} instead of (2/5)", ("tests/unit/test_contact.py",)),
    Mutation("Hertz constant 4/3 -> 3/4", "fem_impact/contact/hertz.py",
             "return 4.0 / 3.0 * effective_modulus", "return 3.0 / 4.0 * effective_modulus",
             "K_h from the radius with the wrong factor", ("tests/unit/test_contact.py",)),
    Mutation("flat normal turns backwards", "fem_impact/model/equations.py",
             "return rotation(theta_b - theta_b0) @ normal0",
             "return rotation(theta_b0 - theta_b) @ normal0",
             "a flat contact surface turns against its body", (PHYSICAL, CONSERVATION)),
    Mutation("contact force on one side only", "fem_impact/model/contact_geometry.py",
             "grad[self.b.offset:self.b.offset + self.b.ndof] -= n @ jb",
             "grad[self.b.offset:self.b.offset + self.b.ndof] -= 0.0 * (n @ jb)",
             "body B feels no contact force (action without reaction)", (CONSERVATION,)),
    # ---- restitution and rigid-body equivalents
    Mutation("rigid-equivalent about the origin", "fem_impact/results/rigid_equivalent.py",
             "return p, h - _cross(cm_offset, p), inertia - model.mass * cm_offset @ cm_offset",
             "return p, h, inertia",
             "a free body's ω_RB from H and I about the frame origin, not the centre of mass",
             (CONSERVATION, PAPER)),
    Mutation("rigid-equivalent velocity of the origin", "fem_impact/results/rigid_equivalent.py",
             "v = p / system.models[i].mass", "v = system.block(i, qd)[:2]",
             "V_RB = Ẋ (frame origin) instead of p/m", (PAPER, PHYSICAL)),
    Mutation("e read at the end of the run", "fem_impact/results/result.py",
             "y_after = separations[-1][3] if separations else y_end", "y_after = y_end",
             "post-impact velocities read at the end, not at the last separation", (PHYSICAL,)),
    Mutation("effective mass", "fem_impact/results/restitution.py",
             "return 1.0 / float(w @ np.linalg.solve(mass_matrix, w))",
             "return float(w @ mass_matrix @ w)",
             "m̂ = nᵀBMBᵀn instead of its inverse form (Eq. 13)", (CONSERVATION,)),
    Mutation("Eq. 19 factor", "fem_impact/results/restitution.py",
             "return 0.5 * (1.0 - restitution**2) * m_hat", "return 0.5 * (1.0 - restitution) * m_hat",
             "kinetic energy loss (1 − e) instead of (1 − e²)", (CONSERVATION,)),
    Mutation("separation bound ignores vibration", "fem_impact/solvers/separation.py",
             "total += np.sqrt((c * k_inv) @ c * 2.0 * energy)",
             "total += 0.0 * np.sqrt((c * k_inv) @ c * 2.0 * energy)",
             "SciPy methods: 'separated for good' declared while vibration can still close the gap",
             ("tests/validation/test_recontact.py",)),
    Mutation("kernel certificate ignores vibration", "fem_impact/solvers/kernel/flight.py",
             "if not (g_rig - zeros[k] + B < 0.0 and nu <= 0.0):",
             "if not (g_rig - zeros[k] < 0.0 and nu <= 0.0):",
             "modal kernel: 'separated for good' while vibration can still close the gap",
             ("tests/validation/test_recontact.py",)),
    # ---- the three the suite used to miss (issue 17)
    Mutation("E* with 1 − ν₂", "fem_impact/contact/hertz.py",
             "(1 - poisson_1**2) / youngs_1 + (1 - poisson_2**2) / youngs_2",
             "(1 - poisson_1**2) / youngs_1 + (1 - poisson_2) / youngs_2",
             "effective modulus of two elastic bodies with 1 − ν₂ for 1 − ν₂²",
             ("tests/unit/test_contact.py",)),
    Mutation("SciPy modal damping halved", "fem_impact/model/system.py",
             "return sum((m.c_diag * self.block(i, qd)[3:]) @ self.block(i, qd)[3:]",
             "return 0.5 * sum((m.c_diag * self.block(i, qd)[3:]) @ self.block(i, qd)[3:]",
             "SciPy methods: the dissipated work ∫ Σ c q̇² dt integrated at half its rate",
             ("tests/validation/test_scipy_ledger.py",)),
    Mutation("SciPy certificate without its safety factor", "fem_impact/solvers/separation.py",
             "self.threshold[k] = 2.0 * MARGIN * self.bound(k, q, qd) + 1e-12",
             "self.threshold[k] = self.bound(k, q, qd) + 1e-12",
             "SciPy methods: 'separated for good' once the gap exceeds B, not 2 × 1.2 B (the "
             "deviation can swing from +B to −B)", ("tests/validation/test_separation_certificate.py",)),
    # ---- the modal kernel's exact propagation
    Mutation("kernel: damped free motion", "fem_impact/solvers/kernel/oscillators.py",
             "decay * (vel * c - (w * w * eta + z * w * vel) * sinc))",
             "decay * (vel * c - (w * w * eta - z * w * vel) * sinc))",
             "free flight of a damped mode: the velocity's damping term with the wrong sign",
             ("tests/validation/test_kernel.py",)),
    Mutation("kernel: plain reference counts never release", "fem_impact/solvers/kernel/refcounts.py",
             "br i1 %zero, label %release, label %done", "br i1 false, label %release, label %done",
             "the compiled entries' plain decref does not call the destructor at zero (a leak)",
             ("tests/unit/test_refcounts.py", "tests/examples/test_compiled_kernel.py")),
    Mutation("kernel: Taylor terms as needed, too few", "fem_impact/solvers/kernel/oscillators.py",
             "TAYLOR_TAIL = 1e-18 ", "TAYLOR_TAIL = 1e-6 ",
             "slow modes' series stopped once a term falls below 1e-6 of the leading one (not exact)",
             ("tests/unit/test_oscillators.py", "tests/validation/test_kernel.py")),
    Mutation("kernel: Taylor series cut short", "fem_impact/solvers/kernel/oscillators.py",
             "TAYLOR_TERMS = 20 ", "TAYLOR_TERMS = 4 ",
             "slow modes' forced response from 4 series terms instead of 20 (not exact)",
             ("tests/validation/test_kernel.py",)),
    Mutation("kernel: stale particular coefficients", "fem_impact/solvers/kernel/oscillators.py",
             "        for q in range(c.shape[0]):\n            c[q, p] = 0.0",
             "        c[p + 1, p] = 0.0\n        c[p + 2, p] = 0.0",
             "the scalar oscillator leaves another mode's coefficients above degree p + 2 in its "
             "scratch (the damping work then reads them)",
             ("tests/unit/test_oscillators.py",)),
    Mutation("compiled core: gravity response at the step end dropped", "fem_impact/solvers/kernel/linear.py",
             "v = A[2, j] * vel0[j] - B[2, j] * (w[j] * w[j] * eta0[j] + zw * vel0[j]) + gv_end[j]",
             "v = A[2, j] * vel0[j] - B[2, j] * (w[j] * w[j] * eta0[j] + zw * vel0[j])",
             "a linear scene's step ends without the velocity gravity adds over it",
             ("tests/validation/test_kernel.py",)),
    Mutation("clamped frame split once", "fem_impact/solvers/kernel/relinearised.py",
             "        split = x + 0.5 * (h or ctl.FIRST_STEP * form.duration) * xd",
             "        split = y0[:nf]",
             "every step of a clamped frame split at t = 0's configuration (no re-linearisation, "
             "no step cap): the frame's coupled mode goes unresolved",
             ("tests/validation/test_clamped_frame.py",)),
    Mutation("clamped frame: a split serves six steps", "fem_impact/solvers/kernel/relinearised.py",
             "STEPS_PER_SPLIT = 2\n", "STEPS_PER_SPLIT = 6\n",
             "a clamped frame's split serves six steps, beyond the two validated: e drifts past "
             "the documented accuracy (1.4e-8 at 40 modes, measured with six)",
             ("tests/validation/test_clamped_frame.py", "tests/unit/test_relinearised.py")),
    Mutation("clamped frame: later steps of a split start from its first", "fem_impact/solvers/kernel/relinearised.py",
             "                          if j else np.concatenate([x, xd]))",
             "                          if False else np.concatenate([x, xd]))",
             "the physical start states of the second step of a split taken as its first's",
             ("tests/unit/test_relinearised.py",)),
    Mutation("split eigen-solve: modes not back-transformed", "fem_impact/solvers/kernel/form.py",
             "    phi = L_inv.T @ V\n",
             "    phi = L_inv @ V\n",
             "the modes of (K, M) taken as L⁻¹V instead of L⁻ᵀV: not M-orthonormal",
             ("tests/unit/test_relinearised.py",)),
    Mutation("nonlinear loop: modal transform not transposed", "fem_impact/solvers/kernel/driver.py",
             "c(F.phi_r.T, dtype=np.float64)", "c(F.phi_r, dtype=np.float64)",
             "the nonlinear loop maps modal states to physical ones by Φᵀ instead of Φ",
             ("tests/unit/test_relinearised.py",)),
    Mutation("BLAS threads never pinned", "fem_impact/solvers/blas.py",
             "PIN_SIZE = 64 ", "PIN_SIZE = 10**9 ",
             "a clamped frame of many coordinates splits with BLAS's threads spinning (about 9× "
             "the wall time at 80 modes)",
             ("tests/unit/test_blas_threads.py",)),
    Mutation("numba's BLAS probe not deferred", "fem_impact/solvers/kernel/compiling.py",
             "    linalg.ensure_blas = lambda: None\n", "    pass\n",
             "every process that loads a compiled entry imports scipy.linalg (about 0.16 s of CPU)",
             ("tests/unit/test_jit.py",)),
    Mutation("BLAS pin released by the first run out", "fem_impact/solvers/blas.py",
             "            if _PINNED[0] == 0:\n", "            if True:\n",
             "two overlapping runs: the first to end gives BLAS its threads back while the other "
             "still splits",
             ("tests/unit/test_blas_threads.py",)),
    Mutation("energy loop without gravity", "fem_impact/model/motion.py",
             "        total = kinetic_energy(L, q, qd) + strain_energy(L, q) + gravity_potential(L, q)",
             "        total = kinetic_energy(L, q, qd) + strain_energy(L, q)",
             "a nonlinear scene's energy totals leave out the gravity potential",
             ("tests/unit/test_state_loops.py",)),
    Mutation("momentum loop about the frame origins", "fem_impact/model/motion.py",
             "            h += bh + qb[0] * by - qb[1] * bx",
             "            h += bh",
             "the angular momentum summed about each body's frame origin, not the origin",
             ("tests/unit/test_state_loops.py",)),
    Mutation("secular roots stopped short of round-off", "fem_impact/solvers/kernel/arrowhead.py",
             "        if abs(w) <= 16.0 * _EPS * (", "        if abs(w) <= 1e8 * _EPS * (",
             "a clamped frame's modes taken from roots of its secular equation 10⁷ times looser",
             ("tests/unit/test_relinearised.py",)),
    Mutation("Ctrl-C not held while numba compiles", "fem_impact/solvers/kernel/jit.py",
             "    return whole_compiles(heal_on_load(numba.njit(cache=True)(func)))",
             "    return heal_on_load(numba.njit(cache=True)(func))",
             "an interrupt during a compile raised inside llvmlite's ctypes callbacks, where it is "
             "lost or leaves a half-built library",
             ("tests/unit/test_interrupts.py",)),
    Mutation("built ahead: a module for any dtype", "fem_impact/solvers/kernel/aot.py",
             "return (a.dtype.str, a.ndim, layout, flags.writeable, flags.aligned)",
             "return (a.ndim, layout, flags.writeable, flags.aligned)",
             "modules keyed by argument types that omit an array's dtype: pycc's wrapper would "
             "read an int64 array as the float64 one it was built for",
             ("tests/unit/test_aot.py",)),
    Mutation("core built ahead: a damaged module kept", "fem_impact/solvers/kernel/aot.py",
             "        if path.is_file() and not path.is_symlink():\n            path.unlink()",
             "        if False:\n            path.unlink()",
             "a module that cannot be imported stays in the cache: every run fails to load it and "
             "rebuilds",
             ("tests/unit/test_aot.py",)),
    Mutation("peak force read only at the largest node value", "fem_impact/solvers/kernel/trajectory.py",
             "    rows = values[top + 0.5 * (LEBESGUE - 1.0) * (top - low) >= best]",
             "    rows = values[top >= best]",
             "the contact's peak force taken from the step with the largest node force only, where "
             "the Lebesgue bound says a neighbouring step's cubic may rise higher",
             ("tests/unit/test_cubic_maxima.py",)),
    Mutation("clamped-frame modes misnormalised", "fem_impact/solvers/kernel/arrowhead.py",
             "        unit = 1.0 / math.sqrt(root * slope)",
             "        unit = 1.0 / math.sqrt(1.000001 * root * slope)",
             "the M-norm xᵀMx = λ f′(λ) of a clamped frame's mode 1e-6 too large",
             ("tests/unit/test_relinearised.py",)),
    # ---- contact laws and the time series
    Mutation("Thornton plastic slope +1 %", "fem_impact/contact/thornton.py",
             "    slope = math.pi * p[YIELD_PRESSURE] * p[RADIUS]\n    return p[YIELD_FORCE]",
             "    slope = 1.01 * math.pi * p[YIELD_PRESSURE] * p[RADIUS]\n    return p[YIELD_FORCE]",
             "the elastoplastic loading slope π p_y R 1 % too stiff",
             ("tests/validation/test_law_closed_forms.py", "tests/validation/test_laws_in_kernel.py")),
    Mutation("viscous damping term dropped", "fem_impact/contact/viscous.py",
             "        return 0.0, 0.0, 0.0\n    factor = 1.0 + damping * gamma_rate",
             "        return 0.0, 0.0, 0.0\n    factor = 1.0 + 0.0 * damping * gamma_rate",
             "F = K γ^1.5 (1 + D γ̇) loses its damping (a Hertz force)",
             ("tests/validation/test_laws_in_kernel.py",)),
    Mutation("history: Hertz force for every law", "fem_impact/results/history.py",
             "    if state is None:\n        return [float(hertz_force(",
             "    if True:\n        return [float(hertz_force(",
             "the time series' force from Hertz's law whatever the contact's law",
             ("tests/validation/test_laws_in_kernel.py",)),
    # ---- references the tests compare with
    Mutation("wave: reflection factor", "compare/references/wave.py",
             "total += 2.0 * impulse(s)", "total += 1.0 * impulse(s)",
             "the free end's reflection counted once in the rod end's displacement", (WAVE,)),
)
