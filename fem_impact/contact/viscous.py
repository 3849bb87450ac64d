"""Viscous Hertz laws: F = K γ^1.5 (1 + D γ̇), Hunt & Crossley (1975), Lankarani & Nikravesh (1990).

Both laws have the same force; they differ only in how the damping D (s/m) is built from
a target restitution e and the impact velocity v⁻ (the normal approach speed at first touch):

* Hunt & Crossley (1975), "Coefficient of restitution interpreted as damping in
  vibroimpact", J. Appl. Mech. 42, 440–445: F = λ γ^n γ̇ + K γ^n with λ = (3/2) α K and
  e ≈ 1 − α v⁻, i.e. D = λ/K = 3 (1 − e) / (2 v⁻) (as restated by Marhefka & Orin 1999,
  IEEE Trans. SMC-A 29, their Eqs. 2 and 12).
* Lankarani & Nikravesh (1990), "A contact force model with hysteresis damping for impact
  analysis of multibody systems", J. Mech. Des. 112, 369–376: hysteresis damping factor
  χ = 3 (1 − e²) K / (4 v⁻), i.e. D = χ/K = 3 (1 − e²) / (4 v⁻), built from the energy lost
  per cycle under the assumption that e is close to 1 (restated with the other
  relations in Flores, Machado, Silva & Martins 2011, "On the continuous contact force
  models for soft materials in multibody dynamics", Multibody Syst. Dyn. 25, 357–375).

Both relations are first-order approximations in (1 − e). `exact_restitution` gives the
law's true e for a rigid mass, from the integral of m v dv / (1 + D v) = −K γ^1.5 dγ over
the contact (derived here; K and m drop out, e depends on D v⁻ only):

    x − ln(1 + x) = −y − ln(1 − y),   x = D v⁻,  y = D v⁺ = e x.

Clipping: the force is set to 0 when 1 + D γ̇ < 0 (it would pull). For a rigid mass this
never happens before separation (y < 1 above); in a flexible body the contact point can
recede faster than 1/D while γ > 0. Clipping is the common practice in implementations
(e.g. LIGGGHTS `limitForce on`, RigidBodyDynamics.jl's Hunt–Crossley model, Modelica's
ElastoGap); Hunt & Crossley's and Lankarani & Nikravesh's papers do not need it, since
they treat a single rigid impact.

Plain scalar code (`math`, and fem_impact.contact.hertz's Hertz functions on scalars), so numba
compiles it unchanged (tools/check_laws_numba.py); parameters arrive as plain floats.
"""

from __future__ import annotations

import math

from fem_impact.contact.hertz import hertz_energy, hertz_force, hertz_force_slope


def force(stiffness, damping, gamma, gamma_rate):
    """(F, ∂F/∂γ, ∂F/∂γ̇) of F = K γ^1.5 (1 + D γ̇), clipped at 0; N, N/m, N·s/m.

    stiffness K (N/m^1.5), damping D (s/m), gamma γ (m), gamma_rate γ̇ (m/s, > 0 closing).
    """
    if gamma <= 0.0:
        return 0.0, 0.0, 0.0
    factor = 1.0 + damping * gamma_rate
    if factor <= 0.0:
        return 0.0, 0.0, 0.0
    elastic = float(hertz_force(gamma, stiffness))
    return (elastic * factor, float(hertz_force_slope(gamma, stiffness)) * factor,
            elastic * damping)


def elastic_energy(stiffness, gamma):
    """Recoverable energy (2/5) K γ^2.5 of the Hertz spring (J)."""
    return float(hertz_energy(gamma, stiffness)) if gamma > 0.0 else 0.0


def power_split(stiffness, damping, gamma, gamma_rate):
    """(elastic storage rate, plastic rate = 0, viscous dissipation rate) in W.

    Their sum is F γ̇. Dissipation is K D γ^1.5 γ̇² while the force pushes, and −K γ^1.5 γ̇
    (> 0, the spring's release the clip throws away) while it is clipped.
    """
    if gamma <= 0.0:
        return 0.0, 0.0, 0.0
    spring = float(hertz_force(gamma, stiffness))
    total = force(stiffness, damping, gamma, gamma_rate)[0] * gamma_rate
    return spring * gamma_rate, 0.0, total - spring * gamma_rate


PUSHING, CLIPPED = 0.0, 1.0        # memory[0]: is the clip engaged


def branch_switch(damping, gamma, gamma_rate, memory):
    """Positive on the current branch: 1 + D γ̇ while pushing, −(1 + D γ̇) while clipped.

    Its root is where the clip engages or releases (a kink of F inside the contact);
    outside the contact it is 1.
    """
    if gamma <= 0.0:
        return 1.0
    factor = 1.0 + damping * gamma_rate
    return -factor if memory[0] == CLIPPED else factor


def update_memory(damping, gamma, gamma_rate, memory, switched):
    """Memory (copy) at a step end: the clip flag flips on a located root, else from the sign."""
    out = memory.copy()
    if switched and gamma > 0.0:
        out[0] = PUSHING if memory[0] == CLIPPED else CLIPPED
    else:
        out[0] = CLIPPED if gamma > 0.0 and 1.0 + damping * gamma_rate < 0.0 else PUSHING
    return out


def hunt_crossley_damping(restitution, impact_velocity):
    """D = 3 (1 − e) / (2 v⁻) in s/m (Hunt & Crossley 1975; Marhefka & Orin 1999 Eq. 12)."""
    return 1.5 * (1.0 - restitution) / impact_velocity


def lankarani_nikravesh_damping(restitution, impact_velocity):
    """D = 3 (1 − e²) / (4 v⁻) in s/m (Lankarani & Nikravesh 1990, hysteresis factor χ/K)."""
    return 0.75 * (1.0 - restitution * restitution) / impact_velocity


def exact_restitution(damping_velocity):
    """The law's exact e for a rigid mass, given x = D v⁻ ≥ 0 (dimensionless).

    Solves x − ln(1+x) = −y − ln(1−y) for y = e x (module docstring), written as
    R(x) = e² R(−e x) with R(z) = (z − ln(1+z))/z² so that small x loses no digits.
    """
    x = float(damping_velocity)
    if not x >= 0.0:
        raise ValueError(f"D v⁻ must not be negative, got {x}")
    if x == 0.0:
        return 1.0
    from scipy.optimize import brentq

    right = _log_remainder(x)
    upper = min(1.0, 1.0 / x)          # y = e x < 1
    return brentq(lambda e: e * e * _log_remainder(-e * x) - right, 0.0, upper,
                  xtol=1e-300, rtol=8.9e-16)


def _log_remainder(z):
    """R(z) = (z − ln(1+z)) / z², z > −1, by its series 1/2 − z/3 + z²/4 − … near 0."""
    if z <= -1.0:
        return math.inf
    if abs(z) < 0.05:
        return sum((-z) ** k / (k + 2) for k in range(24))
    return (z - math.log1p(z)) / (z * z)
