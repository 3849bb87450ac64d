"""Contact laws: Hertz force–indentation (paper Eq. 26) and its constant."""

from __future__ import annotations

import numpy as np


def hertz_force(indentation, stiffness):
    """Normal contact force F = K_h γ^(3/2) for γ > 0, else 0 (paper Eqs. 20, 26).

    indentation γ in m, stiffness K_h in N/m^1.5; returns N.
    """
    gamma = np.maximum(indentation, 0.0)
    return stiffness * gamma * np.sqrt(gamma)


def hertz_energy(indentation, stiffness):
    """Elastic energy stored in the Hertz contact, (2/5) K_h γ^(5/2), in J."""
    gamma = np.maximum(indentation, 0.0)
    return 0.4 * stiffness * gamma * gamma * np.sqrt(gamma)


def hertz_force_slope(indentation, stiffness):
    """dF/dγ = (3/2) K_h γ^(1/2) (N/m), for Jacobians and contact-time estimates."""
    return 1.5 * stiffness * np.sqrt(np.maximum(indentation, 0.0))


def effective_modulus(youngs_1, poisson_1, youngs_2, poisson_2):
    """E* with 1/E* = (1-ν₁²)/E₁ + (1-ν₂²)/E₂ (Pa); a rigid side has E = inf."""
    return 1.0 / ((1 - poisson_1**2) / youngs_1 + (1 - poisson_2**2) / youngs_2)


def hertz_stiffness(radius, youngs_1, poisson_1, youngs_2, poisson_2):
    """Sphere-on-flat constant K_h = (4/3) E* √R (Johnson), R the relative radius in m."""
    return 4.0 / 3.0 * effective_modulus(youngs_1, poisson_1, youngs_2, poisson_2) * np.sqrt(radius)


HERTZ_TIME_CONSTANT = 3.2180654597185   # 2 (5/4)^(2/5) ∫₀¹ (1 − x^(5/2))^(−1/2) dx = (4/5) B(2/5, 1/2) (5/4)^(2/5)


def hertz_peak_indentation(effective_mass, stiffness, approach_speed):
    """Largest indentation of a Hertz impact of two rigid masses, (5 m* v²/(4 K_h))^(2/5), m:
    the approach energy ½m*v² all stored as (2/5)K_h γ^(5/2)."""
    return (1.25 * effective_mass * approach_speed**2 / stiffness) ** 0.4


def hertz_contact_time(effective_mass, stiffness, approach_speed):
    """Duration of a Hertz impact of two rigid masses, 3.2181 (m*²/(K_h² v))^(1/5), in s
    (twice the time to reach `hertz_peak_indentation`).

    Used only to set time and length scales for the integrator, never as a result.
    """
    return HERTZ_TIME_CONSTANT * (effective_mass**2 / (stiffness**2 * approach_speed)) ** 0.2
