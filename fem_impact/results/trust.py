"""When to distrust a result: the checks behind `SimulationResult.warnings`.

* **Mode count against the contact.** The modes resolve a contact only if the highest one
  oscillates several times while it lasts: its period must be at most a quarter of the
  Hertz contact time t_H of the rigid bodies (the impact's own time scale; a chattering
  contact lasts longer, but each touch takes ~t_H). And the highest tenth of the modes must
  end up with a small share (≤ 1 %) of the vibration energy: more means the truncated ones
  would have taken a part too. Either way the result names the count that would resolve
  the contact (the family's wavenumbers extrapolated to a period of t_H/4).
* **Point compliance left out (Timoshenko sets).** Under Timoshenko theory the modes' share
  wᵢ(x_c)²/kᵢ of the static point compliance at the contact falls like 1/i² (shear-dominated
  modes, ω ∝ i; EB: 1/i⁴), and e converges like 1/n in the mode count
  (docs/timoshenko.md §6). The omitted share is estimated as n times the mean term of the
  top tenth of the modes, relative to the kept sum; above TRUNCATED_COMPLIANCE the result
  says so. (Pendulum: estimated 1.3 % at 30 modes, where e is 6.7e-3 below e∞; 0.3 % at
  320, 6.2e-4 below.)
* **Energy balance.** An energy error above 100 × rtol means the integration did not meet
  its tolerance (docs/kernel.md §3 states what the methods reach); e is then suspect too.
* **The contact model's own limits** (fem_impact.results.validity): a peak indentation that is not
  small against the contact's dimensions, a viscous law's target e far from 1.

On the built-in scenes at 30 modes t_H is 6.5 (axial-free) to 215 (transverse-rigid) times
the highest period and the top tenth holds ≤ 3e-5 of the vibration energy, so they carry no
warning; on the rod with a contact 1500 times stiffer (K_h = 1e13) t_H is 0.3 of that
period and the top tenth holds 8 %: both checks fire.
"""

from __future__ import annotations

import math

import numpy as np

from fem_impact.model.bodies import FlexibleModel
from fem_impact.results.diagnostics import modal_rows
from fem_impact.model.plane_stress import PlaneStressModel
from fem_impact.results.validity import indentation_warnings, target_restitution_warnings

PERIODS_PER_CONTACT = 4.0
TOP_SHARE = 0.01
TRUNCATED_COMPLIANCE = 1e-3
ENERGY_TOLERANCE_FACTOR = 100.0
# wavenumber βₙ ≈ (n + offset) π of each family for large n
OFFSETS = {"bar-free-free": 0.0, "bar-clamped-free": -0.5, "beam-cantilever": -0.5,
           "beam-free-free": 0.5, "beam-pinned-free": 0.25}


def result_warnings(system, form, y_after, energy_error, contacts=None) -> tuple:
    """The reasons to distrust a run (empty when there are none); `contacts` are the
    result's per-contact summaries (their peak indentations are checked)."""
    out = []
    needed = modes_needed(system, form.duration)
    shortfall = {name: n for name, (have, n) in needed.items() if n > have}
    share = top_modes_share(system, form, y_after)
    if shortfall or share > TOP_SHARE:
        # at least the period criterion, and more than today's count if the energy says so
        counts = ", ".join(f"{name}: about {max(n, 2 * have) if share > TOP_SHARE else n}"
                           for name, (have, n) in needed.items())
        reasons = []
        if shortfall:
            reasons.append(f"the contact (about {form.duration * 1e6:.3g} µs) is shorter than "
                           f"{PERIODS_PER_CONTACT:g} periods of the highest retained mode")
        if share > TOP_SHARE:
            reasons.append(f"the highest tenth of the modes holds {100 * share:.2g} % of the "
                           "vibration energy")
        out.append(f"the mode count does not resolve this contact: {' and '.join(reasons)}; "
                   f"modes that would: {counts}")
    for name, share in omitted_compliance(system).items():
        if share > TRUNCATED_COMPLIANCE:
            out.append(f"{name}: the omitted Timoshenko modes hold about {100 * share:.2g} % of the "
                       "point compliance at the contact; under Timoshenko theory e converges like "
                       "1/n in the mode count (docs/timoshenko.md §6): run n and 2n modes and "
                       "extrapolate, e∞ ≈ 2e(2n) − e(n)")
    limit = max(ENERGY_TOLERANCE_FACTOR * system.scene.solver.rtol, 1e-12)
    if energy_error > limit:
        out.append(f"energy error {energy_error:.2g} exceeds {ENERGY_TOLERANCE_FACTOR:g} × rtol = "
                   f"{limit:.2g}: the integration missed its tolerance, so e is suspect too; "
                   "lower solver.rtol")
    out += indentation_warnings(system.scene, contacts or {})
    out += target_restitution_warnings(system.scene)
    return tuple(out)


def modes_needed(system, contact_time):
    """Per flexible body: (modes it has, modes whose highest period is contact_time/4)."""
    target = 2.0 * math.pi * PERIODS_PER_CONTACT / contact_time        # rad/s
    out = {}
    for model in system.models:
        if not isinstance(model, FlexibleModel):
            continue
        if isinstance(model, PlaneStressModel):
            out[model.name] = model.modes_for_frequency(target)
            continue
        have, need = 0, 0
        start = 0
        for modes in model.modes:
            count = modes.count
            w = model.frequencies[start:start + count]
            start += count
            have += count
            # ω ∝ β^p: scale the highest wavenumber to the target frequency
            p = modes.stiffness_order
            beta_needed = modes.wavenumbers[-1] * (target / w[-1]) ** (1.0 / p)
            need += max(count if w[-1] >= target else 0,
                        int(math.ceil(_mode_index(modes, beta_needed))))
        out[model.name] = (have, need)
    return out


def omitted_compliance(system) -> dict:
    """Per contact side on a Timoshenko set: estimated share of the point compliance at the
    contact point held by the omitted modes (module docstring)."""
    out = {}
    for contact in system.contacts:
        for side in (contact.a, contact.b):
            model = system.models[side.body] if side.body is not None else None
            if side.shape is None or not isinstance(model, FlexibleModel):
                continue
            start = 0
            for modes, kind in zip(model.modes, model.kinds):
                sl = slice(start, start + modes.count)
                start += modes.count
                if modes.theory != "timoshenko":
                    continue
                terms = side.shape[1, sl] ** 2 / model.k_diag[sl]
                n = modes.count
                tail = n * terms[int(0.9 * n):].mean()
                out[f"{model.name} at x = {side.material:g} m"] = float(tail / terms.sum())
    return out


def _mode_index(modes, beta):
    """≈ how many modes of the set lie below wavenumber β: β/π − offset, or for a Timoshenko
    set its phase L(b + a)/π (about one mode per unit, `modal.timoshenko`) − the same offset."""
    if modes.theory != "timoshenko":
        return beta / math.pi - OFFSETS[modes.family]
    from fem_impact.modal.timoshenko import EULER_BERNOULLI_TWIN, phase
    return (float(phase(beta, modes.radius_of_gyration / modes.length, modes.shear_ratio))
            - OFFSETS[EULER_BERNOULLI_TWIN[modes.family]])


def top_modes_share(system, form, y):
    """Share of the vibration energy held by the highest tenth of the elastic modes."""
    elastic, top = system.structural(("top_tenth", form.w.tobytes()), lambda: _top_tenth(form))
    if not top.size:
        return 0.0
    n = system.nfree
    eta, vel = modal_rows(form, np.stack((y[:n], y[n:2 * n])))
    energy = 0.5 * (vel * vel + (form.w * eta) ** 2)
    total = energy[elastic].sum()
    return float(energy[top].sum() / total) if total > 0.0 else 0.0


def _top_tenth(form):
    """(the elastic modes, the highest tenth of them by frequency) as index arrays."""
    elastic = np.flatnonzero(~form.rigid)
    by_frequency = elastic[np.argsort(form.w[elastic], kind="stable")]
    return elastic, by_frequency[-max(1, len(elastic) // 10):] if elastic.size else elastic
