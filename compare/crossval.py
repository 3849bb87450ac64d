"""Cross-validation of FE mode sets against the analytic families.

* `frequency_errors(fe, reference)`: |ω_fe/ω_an − 1| per mode.
* `mac_matrix(a, b)`: modal assurance criterion, MAC_ij = (∫a_i b_j)² / (∫a_i² ∫b_j²),
  integrals on a fine composite Gauss grid (`modal.modeset.gauss_rule`).
* `shape_errors(fe, reference)`: max |φ_fe^(d) − φ_an^(d)| / max |φ_an^(d)| on a fine
  uniform grid, d = 0 (value), 1 (slope), 2 (curvature; piecewise for Lagrange bars).
* `invariant_errors(fe, reference)`: FE-matrix invariants against analytic quadrature ones.
* `family_report(family, ...)`: all of the above plus fitted convergence rates
  (`fem_impact.compare.convergence.rates`) as a plain dict; `format_report` prints it as a table.
"""

from __future__ import annotations

import numpy as np

from fem_impact.compare.convergence.rates import frequency_convergence, frequency_errors
from fem_impact.modal import analytic_modes, fe_modes
from fem_impact.modal.fe_assembly import normalise_element, normalise_mass
from fem_impact.modal.modeset import gauss_rule

__all__ = ["family_report", "fine_grid", "format_report", "frequency_errors",
           "invariant_errors", "mac_matrix", "shape_errors"]

DERIVATIVES = ("value", "slope", "curvature")
# What the columns of format_report's table are (also `fem-impact modes --help`).
COLUMNS = ("columns: beta_fe, beta_an = wavenumber βL of the FE and the analytic mode; "
           "freq err = |ω_fe/ω_an − 1|; MAC = modal assurance criterion of the pair (1: the "
           "same shape); value, slope, curv = max |φ_fe − φ_an| / max |φ_an| of the mode "
           "shape, its slope φ' and its curvature φ'' on a fine grid")


def fine_grid(length: float, max_wavenumber: float, per_half_wave: int = 50,
              minimum: int = 2001) -> np.ndarray:
    """Uniform points on [0, L], at least `per_half_wave` per half-wave π/β of the top mode."""
    n = max(minimum, int(np.ceil(per_half_wave * max_wavenumber / np.pi)) + 1)
    return np.linspace(0.0, length, n)


def mac_matrix(a, b) -> np.ndarray:
    """MAC between the modes of `a` (rows) and `b` (columns): 1 for parallel shapes."""
    x, w = gauss_rule(a.length, max(a.wavenumbers[-1], b.wavenumbers[-1]))
    pa, pb = a.shape(x), b.shape(x)
    cross = (pa * w) @ pb.T
    na = np.einsum("ij,ij,j->i", pa, pa, w)
    nb = np.einsum("ij,ij,j->i", pb, pb, w)
    return cross ** 2 / np.outer(na, nb)


def mac_summary(mac: np.ndarray) -> dict:
    """min of the diagonal and max off the diagonal of a square MAC matrix."""
    off = mac - np.diag(np.diag(mac))
    return {"diag_min": float(np.diag(mac).min()), "offdiag_max": float(np.abs(off).max())}


def shape_errors(fe, reference, points=None) -> dict:
    """{'value'|'slope'|'curvature': per-mode max error relative to the reference's max}."""
    n = min(fe.count, reference.count)
    x = fine_grid(fe.length, reference.wavenumbers[n - 1]) if points is None else points
    out = {}
    for d, name in enumerate(DERIVATIVES):
        exact = reference.shape(x, d)[:n]
        out[name] = np.abs(fe.shape(x, d)[:n] - exact).max(axis=1) / np.abs(exact).max(axis=1)
    return out


def invariant_errors(fe, reference) -> dict:
    """Max differences of the invariants, made dimensionless: integral/L, first_moment/L²,
    gram/L, stiffness_gram relative to the reference's diagonal (per mode pair)."""
    n = min(fe.count, reference.count)
    a, b, L = fe.invariants, reference.invariants, fe.length
    k = np.sqrt(np.diag(b.stiffness_gram)[:n])
    return {
        "integral": float(np.abs(a.integral[:n] - b.integral[:n]).max() / L),
        "first_moment": float(np.abs(a.first_moment[:n] - b.first_moment[:n]).max() / L ** 2),
        "gram": float(np.abs(a.gram[:n, :n] - b.gram[:n, :n]).max() / L),
        "stiffness_gram": float((np.abs(a.stiffness_gram[:n, :n] - b.stiffness_gram[:n, :n])
                                 / np.outer(k, k)).max()),
    }


def family_report(family: str, count: int = 30, length: float = 1.0, element=None,
                  elements=None, mesh=None, rate_sequence=None, rate_modes=(1, 2, 3),
                  mass=None) -> dict:
    """FE against analytic for one family, as a plain (JSON-ready) dict.

    Keys: family, count, length, element, mass, description, wavenumbers_fe/_analytic,
    frequency_errors (per mode), frequency_error_max, mac {diag_min, offdiag_max},
    mac_diagonal, shape_errors {value, slope, curvature: per mode}, shape_error_max,
    invariant_errors, rates {element, expected, elements, rates, ...}.
    """
    name = normalise_element(element, family)
    mass = normalise_mass(mass)
    fe = fe_modes(family, count, length, element=name, elements=elements, mesh=mesh, mass=mass)
    an = analytic_modes(family, count, length)
    freq = frequency_errors(fe, an)
    mac = mac_matrix(fe, an)
    shapes = shape_errors(fe, an)
    kwargs = {} if rate_sequence is None else {"sequence": tuple(rate_sequence)}
    rates = frequency_convergence(family, name, modes=tuple(rate_modes), mass=mass, **kwargs)
    return {
        "family": family,
        "count": int(count),
        "length": float(length),
        "element": name,
        "mass": mass,
        "description": fe.description,
        "wavenumbers_fe": fe.wavenumbers.tolist(),
        "wavenumbers_analytic": an.wavenumbers.tolist(),
        "frequency_errors": freq.tolist(),
        "frequency_error_max": float(freq.max()),
        "mac": mac_summary(mac),
        "mac_diagonal": np.diag(mac).tolist(),
        "shape_errors": {k: v.tolist() for k, v in shapes.items()},
        "shape_error_max": {k: float(v.max()) for k, v in shapes.items()},
        "invariant_errors": invariant_errors(fe, an),
        "rates": rates,
    }


def format_report(report: dict) -> str:
    """The report as a text table: one row per mode, then summary lines."""
    lines = [f"{report['description']} (L = {report['length']:g} m)",
             f"{'mode':>4} {'beta_fe':>14} {'beta_an':>14} {'freq err':>9} {'MAC':>12} "
             f"{'value':>9} {'slope':>9} {'curv':>9}"]
    se = report["shape_errors"]
    for i, (bf, ba) in enumerate(zip(report["wavenumbers_fe"], report["wavenumbers_analytic"])):
        lines.append(f"{i + 1:>4} {bf:>14.9f} {ba:>14.9f} {report['frequency_errors'][i]:>9.2e} "
                     f"{report['mac_diagonal'][i]:>12.10f} {se['value'][i]:>9.2e} "
                     f"{se['slope'][i]:>9.2e} {se['curvature'][i]:>9.2e}")
    mac = report["mac"]
    lines.append(f"max frequency error {report['frequency_error_max']:.2e}; MAC diagonal min "
                 f"{mac['diag_min']:.10f}, off-diagonal max {mac['offdiag_max']:.2e}")
    lines.append(COLUMNS)
    inv = report["invariant_errors"]
    lines.append("invariant differences: " + ", ".join(f"{k} {v:.2e}" for k, v in inv.items()))
    rates = report["rates"]
    fitted = ", ".join(f"mode {m}: {r:.3f}" for m, r in rates["rates"].items())
    space = rates["element"] + ("" if rates["mass"] == "consistent" else f", {rates['mass']} mass")
    lines.append(f"fitted frequency-error rates ({space}, elements "
                 f"{rates['elements']}): {fitted}; expected {rates['expected']}")
    return "\n".join(lines)
