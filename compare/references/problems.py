"""The two impact problems of the paper (§5.1, §5.2) as plain parameter sets, SI units.

These are shared by the continuum references (`fem_impact.compare.references.wave`, `fem_impact.compare.references.direct_fe`); they
say *what* is simulated, never *how*. Defaults are the paper's values, with the Hertz
constants calibrated in docs/model.md §4.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fem_impact.contact.hertz import hertz_contact_time

_ROD_AREA = math.pi * 1e-4          # circular section, radius 1 cm (m²)
_ROD_LENGTH = 1.5                   # m
_ROD_MASS = 4.0                     # kg


@dataclass(frozen=True)
class AxialImpact:
    """A rigid point mass striking the end x = 0 of a free–free uniform rod (paper §5.1).

    striker_mass   m1 (kg)            striker_speed  v1⁻ > 0 toward the rod (m/s)
    length         L (m)              area           A (m²)
    density        ρ (kg/m³)          youngs_modulus E (Pa)
    stiffness      Hertz K_h (N/m^1.5), F = K_h γ^1.5, γ = x1 − u(0, t)
    The rod is at rest and the striker just touches the rod end at t = 0.
    """

    striker_mass: float = 0.2
    striker_speed: float = 2.0
    length: float = _ROD_LENGTH
    area: float = _ROD_AREA
    density: float = _ROD_MASS / (_ROD_AREA * _ROD_LENGTH)
    youngs_modulus: float = 98e9
    stiffness: float = 6.4875e9

    def __post_init__(self):
        for name in ("striker_mass", "striker_speed", "length", "area", "density",
                     "youngs_modulus", "stiffness"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive finite number (SI), got {value!r}")

    @property
    def rod_mass(self) -> float:
        """m2 = ρ A L (kg)."""
        return self.density * self.area * self.length

    @property
    def wave_speed(self) -> float:
        """c = √(E/ρ) (m/s)."""
        return math.sqrt(self.youngs_modulus / self.density)

    @property
    def impedance(self) -> float:
        """Z = ρ A c (kg/s): end force per unit end velocity of a semi-infinite rod."""
        return self.density * self.area * self.wave_speed

    @property
    def round_trip(self) -> float:
        """2L/c (s): time for the wave to reach the free end and come back."""
        return 2.0 * self.length / self.wave_speed

    @property
    def hertz_time(self) -> float:
        """Rigid-body Hertz contact time of the striker on the whole rod mass (s); a scale only."""
        m_eff = self.striker_mass * self.rod_mass / (self.striker_mass + self.rod_mass)
        return hertz_contact_time(m_eff, self.stiffness, self.striker_speed)


@dataclass(frozen=True)
class PendulumImpact:
    """A pinned Euler–Bernoulli beam rotating rigidly into a fixed rigid stop (paper §5.2).

    length             L (m), pinned at x = 0 (free rotation, no gravity)
    mass               beam mass (kg);  area A (m²);  second_moment I (m⁴)
    youngs_modulus     E (Pa)
    contact_position   L1, distance of the stop from the pin (m)
    angular_speed      ω⁻ > 0 toward the stop (rad/s)
    stiffness          Hertz K_h (N/m^1.5), F = K_h γ^1.5, γ = w(L1, t) toward the stop
    The beam is undeformed and just touches the stop at t = 0.
    """

    length: float = 0.25
    mass: float = 0.2
    area: float = 1.92e-4
    second_moment: float = 2.1e-8
    youngs_modulus: float = 71e9
    contact_position: float = 0.19
    angular_speed: float = 10.6
    stiffness: float = 2.1466e10

    def __post_init__(self):
        for name in ("length", "mass", "area", "second_moment", "youngs_modulus",
                     "contact_position", "angular_speed", "stiffness"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive finite number (SI), got {value!r}")
        if self.contact_position > self.length:
            raise ValueError(
                f"contact_position must lie on the beam, 0 < L1 <= L = {self.length} m, "
                f"got {self.contact_position}")

    @property
    def mass_per_length(self) -> float:
        """ρA (kg/m)."""
        return self.mass / self.length

    @property
    def pin_inertia(self) -> float:
        """I_O = ρA L³/3 (kg·m²), derived from the body (docs/model.md §5)."""
        return self.mass * self.length**2 / 3.0

    @property
    def hertz_time(self) -> float:
        """Rigid Hertz contact time with the reduced mass I_O/L1² (s); a scale only."""
        m_eff = self.pin_inertia / self.contact_position**2
        return hertz_contact_time(m_eff, self.stiffness, self.angular_speed * self.contact_position)
