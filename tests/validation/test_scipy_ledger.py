"""SciPy's path (DOP853, the stated reference) keeps its energy books with modal damping.

SciPy integrates the dissipated work as an extra state, ∫ Σ c_j q̇_j² dt
(`System.dissipation_rate`); the kernel accumulates it by its own quadrature
(fem_impact/solvers/kernel/collocation.py), and the ledger's loss comes from neither: it is the
initial energy minus what the states hold at the last separation (rigid-equivalent kinetic,
vibration, contact). Three checks:

* the balance closes: the ledger's modal damping equals the loss not held as vibration, to
  1e-5 of itself (measured 3.5e-7 and 2.3e-7 at DOP853's default rtol 1e-9; 1.4e-8 at
  1e-11, so it is the integrator's error);
* the whole run's energy error (every state) below 1e-6 (measured 4.9e-8, 1.6e-8);
* the dissipated work equals the kernel's to 2e-6 (measured 1.1e-7, 4.0e-8).

Halving SciPy's dissipation rate would leave half of it out of the balance (0.5 of itself).
"""

import pytest

pytestmark = pytest.mark.validation
DAMPED = [("axial-free", ("bodies.rod.modes.count=8", "bodies.rod.modes.damping_ratio=0.02")),
          ("transverse-free", ("bodies.beam.modes.count=8", "bodies.beam.modes.damping_ratio=0.02"))]


@pytest.mark.parametrize("scene, overrides", DAMPED)
def test_scipy_modal_damping_ledger_balances(run_scene, scene, overrides):
    scipy = run_scene(scene, overrides + ('solver.method="DOP853"',))
    kernel = run_scene(scene, overrides)
    ledger = scipy.ledger
    assert scipy.solver["method"] == "DOP853" and "modal_damping" in scipy.effects
    dissipated = ledger["modal_damping"]
    assert dissipated > 0.03 * ledger["initial"]      # ~4 % and 7 % of the energy: not negligible
    assert abs(ledger["balance_error"]) < 1e-5 * dissipated
    assert scipy.energy_error < 1e-6
    assert dissipated == pytest.approx(kernel.ledger["modal_damping"], rel=2e-6)
    assert ledger["share_of_loss"]["modal_damping"] == pytest.approx(
        kernel.ledger["share_of_loss"]["modal_damping"], rel=2e-6)
