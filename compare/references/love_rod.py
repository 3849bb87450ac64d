"""The Rayleigh–Love rod: the bar with the kinetic energy of its lateral (Poisson) motion.

Lateral contraction u_y = −ν y u' adds ½ ρA ν² r² (u̇')² to the kinetic energy (r² the
section's polar radius of gyration about the axis; h²/12 for a plane-stress strip of
depth h, which moves laterally in its plane only). A free–free rod keeps the bar's modes
cos(kₙx), kₙ = nπ/L, with modal mass m (1 + ν² r² kₙ²) and the bar's stiffness, so
ωₙ = c kₙ / √(1 + ν² r² kₙ²): Love's correction 1 − ω/ω_bar ≈ ½ ν² (kₙ r)².

`love_rod_e(scene, overrides, radius_squared, poisson_ratio)` runs a bar scene with those
modal masses: the 1D reference that carries lateral inertia and nothing else, for the
plane-stress rod (docs/plane-stress.md).
"""

from __future__ import annotations

import dataclasses

from fem_impact import load_scene
from fem_impact.model.bodies import FlexibleModel
from fem_impact.simulation import simulate_system
from fem_impact.model.system import build_system


def love_masses(model: FlexibleModel, radius_squared: float, poisson_ratio: float) -> FlexibleModel:
    """The bar model with Love's modal masses m (1 + ν² r² kₙ²) (r² in m²)."""
    (modes,) = model.modes
    if modes.family != "bar-free-free":
        raise ValueError(f"the Love rod here is free–free; got {modes.family!r}")
    k = modes.wavenumbers / modes.length
    factor = 1.0 + poisson_ratio**2 * radius_squared * k**2
    return dataclasses.replace(model, m_diag=model.m_diag * factor, c_diag=model.c_diag * factor**0.5)


def love_rod_e(scene, overrides, radius_squared: float, poisson_ratio: float, body: str = "rod"):
    """e of `scene` (a bar scene; `overrides` as for load_scene) with body's modal masses
    those of the Rayleigh–Love rod."""
    system = build_system(load_scene(scene, overrides))
    models = tuple(love_masses(m, radius_squared, poisson_ratio) if m.name == body else m
                   for m in system.models)
    return simulate_system(dataclasses.replace(system, models=models)).e
