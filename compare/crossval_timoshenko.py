"""Cross-validation of the FE Timoshenko beams (`modal.fe_timoshenko`) against the analytic ones.

`timoshenko_report` returns the dict of `compare.crossval.family_report` (so
`format_report` prints it), with inner products in the Timoshenko mass
⟨a, b⟩ = ∫(w_a w_b + r² ψ_a ψ_b) dx for the MAC, shape errors of w, w', w'' and of ψ
(`rotation_errors`), invariant differences and fitted rates on modes 1-3 (P4/P3: h⁶).
"""

from __future__ import annotations

import numpy as np

from fem_impact.compare.convergence.rates import fitted_rate, frequency_errors
from fem_impact.compare.crossval import (DERIVATIVES, fine_grid, invariant_errors, mac_summary)
from fem_impact.modal.fe_timoshenko import DEFAULT_DEGREE, fe_timoshenko_modes
from fem_impact.modal.modeset import gauss_rule
from fem_impact.modal.timoshenko import max_wavenumber, timoshenko_modes

RATE_SEQUENCE = (4, 6, 8, 12, 16, 24)    # h⁶: modes 1-3 from ~1e-5 down to the floor
FLOOR = 1e-11                             # 100 x the round-off floor seen (~1e-13)


def timoshenko_mac(a, b) -> np.ndarray:
    """MAC in the Timoshenko mass: (⟨a_i, b_j⟩)² / (⟨a_i, a_i⟩⟨b_j, b_j⟩)."""
    r = a.radius_of_gyration / a.length
    top = max(max_wavenumber(m.wavenumbers, r, m.shear_ratio) for m in (a, b))
    x, w = gauss_rule(a.length, top)
    r2 = a.radius_of_gyration ** 2

    def inner(p, q):
        return (p.shape(x) * w) @ q.shape(x).T + r2 * (p.section_rotation(x) * w) @ q.section_rotation(x).T

    cross = inner(a, b)
    return cross ** 2 / np.outer(np.diag(inner(a, a)), np.diag(inner(b, b)))


def _shape_errors(fe, an):
    r = an.radius_of_gyration / an.length
    x = fine_grid(an.length, max_wavenumber(an.wavenumbers, r, an.shear_ratio))
    out = {}
    for d, name in enumerate(DERIVATIVES):
        exact = an.shape(x, d)
        out[name] = np.abs(fe.shape(x, d) - exact).max(axis=1) / np.abs(exact).max(axis=1)
    exact = an.section_rotation(x)
    rotation = np.abs(fe.section_rotation(x) - exact).max(axis=1) / np.abs(exact).max(axis=1)
    return out, rotation


def timoshenko_rates(family, length, radius_of_gyration, shear_ratio, sequence=RATE_SEQUENCE,
                     modes=(1, 2, 3)) -> dict:
    """Fitted rates of the FE frequency error of `modes` over uniform meshes `sequence`."""
    reference = timoshenko_modes(family, max(modes), length, radius_of_gyration, shear_ratio)
    errors = np.array([frequency_errors(fe_timoshenko_modes(
        family, max(modes), length, radius_of_gyration, shear_ratio, elements=int(n)), reference)
        for n in sequence])
    h = length / np.asarray(sequence, dtype=float)
    fits = {m: fitted_rate(h, errors[:, m - 1], FLOOR) for m in modes}
    return {"element": f"P{DEFAULT_DEGREE + 1}/P{DEFAULT_DEGREE}", "mass": "consistent",
            "expected": 2 * DEFAULT_DEGREE, "elements": [int(n) for n in sequence],
            "h": h.tolist(), "errors": {m: errors[:, m - 1].tolist() for m in modes},
            "rates": {m: fits[m].rate for m in modes},
            "used": {m: fits[m].used.tolist() for m in modes}}


def timoshenko_report(family: str, count: int = 30, length: float = 1.0,
                      radius_of_gyration: float = 1.0 / 30.0, shear_ratio: float = 3.06,
                      elements=None, rate_sequence=None) -> dict:
    """FE against analytic for one Timoshenko family, as a JSON-ready dict (keys of
    `compare.crossval.family_report`, plus slenderness, shear_ratio, rotation_errors)."""
    fe = fe_timoshenko_modes(family, count, length, radius_of_gyration, shear_ratio,
                             elements=elements)
    an = timoshenko_modes(family, count, length, radius_of_gyration, shear_ratio)
    freq = frequency_errors(fe, an)
    mac = timoshenko_mac(fe, an)
    shapes, rotation = _shape_errors(fe, an)
    rates = timoshenko_rates(family, length, radius_of_gyration, shear_ratio,
                             RATE_SEQUENCE if rate_sequence is None else tuple(rate_sequence))
    return {
        "family": family, "count": int(count), "length": float(length),
        "slenderness": float(length / radius_of_gyration), "shear_ratio": float(shear_ratio),
        "element": rates["element"], "mass": "consistent", "description": fe.description,
        "wavenumbers_fe": fe.wavenumbers.tolist(), "wavenumbers_analytic": an.wavenumbers.tolist(),
        "frequency_errors": freq.tolist(), "frequency_error_max": float(freq.max()),
        "mac": mac_summary(mac), "mac_diagonal": np.diag(mac).tolist(),
        "shape_errors": {k: v.tolist() for k, v in shapes.items()},
        "shape_error_max": {k: float(v.max()) for k, v in shapes.items()},
        "rotation_errors": rotation.tolist(),
        "invariant_errors": invariant_errors(fe, an),
        "rates": rates,
    }
