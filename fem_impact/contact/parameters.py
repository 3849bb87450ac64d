"""From a scene's Contact to a law code and parameter array, and the laws' closed forms.

`law_parameters` turns a Contact into (code, params) once the impact velocity is known (the
TOML table itself is validated by `fem_impact.scene.law_fields`).
"""

from __future__ import annotations

import math

import numpy as np

from fem_impact.errors import SceneError
from fem_impact.contact import thornton, viscous
from fem_impact.contact.dispatch import (HERTZ, HUNT_CROSSLEY, LANKARANI_NIKRAVESH, LAW_CODES,
                                      MEMORY_SIZE, PARAMS_SIZE, P_DAMPING, P_IMPACT_VELOCITY,
                                      P_RESTITUTION, P_STIFFNESS, THORNTON)

_DAMPING_FROM_E = {HUNT_CROSSLEY: viscous.hunt_crossley_damping,
                   LANKARANI_NIKRAVESH: viscous.lankarani_nikravesh_damping}


def law_parameters(contact, impact_velocity=None):
    """(law code, float64 params of length PARAMS_SIZE) for a scene Contact.

    impact_velocity v⁻ (m/s, > 0): the normal approach speed at the first touch; needed
    only when a viscous law's damping comes from a target restitution.
    """
    code = LAW_CODES[contact.law]
    params = np.zeros(PARAMS_SIZE)
    params[P_STIFFNESS] = contact.stiffness
    if code in _DAMPING_FROM_E:
        params[P_RESTITUTION] = params[P_IMPACT_VELOCITY] = math.nan
        if contact.restitution is None:
            params[P_DAMPING] = contact.damping
        else:
            if impact_velocity is None or not impact_velocity > 0:
                raise SceneError(f"contacts.{contact.name}.restitution", "a damping from a "
                                 "target restitution needs the impact velocity, and the "
                                 f"contact points do not approach (v⁻ = {impact_velocity})")
            params[P_DAMPING] = _DAMPING_FROM_E[code](contact.restitution, impact_velocity)
            params[P_RESTITUTION] = contact.restitution
            params[P_IMPACT_VELOCITY] = impact_velocity
    elif code == THORNTON:
        params[:] = thornton_parameters(contact.radius, contact.effective_modulus,
                                        contact.yield_pressure)
    return code, params


def thornton_parameters(radius, modulus, yield_pressure):
    """[K, E*, R, p_y, α_y, F_y] for a sphere of relative radius R (m), E* and p_y (Pa)."""
    alpha_y, force_y = thornton.yield_point(radius, modulus, yield_pressure)
    params = np.zeros(PARAMS_SIZE)
    params[:] = (4.0 / 3.0 * modulus * math.sqrt(radius), modulus, radius, yield_pressure,
                 alpha_y, force_y)
    return params


def initial_memory(law, params):
    """The memory of a contact never touched (float64, length MEMORY_SIZE)."""
    memory = np.zeros(MEMORY_SIZE)
    if law == THORNTON:
        thornton.initial_memory(params, memory)
    return memory


def rigid_restitution(law, params, mass, velocity):
    """Closed-form e of this law for a rigid (effective) mass m (kg) striking at v (m/s).

    Hertz: 1. Viscous laws: `viscous.exact_restitution(D v)` (independent of K and m).
    Thornton: the closed form of Thornton (1997) at v / v_y, v_y = `yield_velocity`.
    Valid for the first impact on a virgin contact.
    """
    if law == HERTZ:
        return 1.0
    if law == THORNTON:
        return thornton.closed_form_restitution(velocity / thornton.yield_velocity(params, mass))
    return viscous.exact_restitution(params[P_DAMPING] * velocity)


def relation_error(law, restitution) -> float:
    """e a viscous law really gives minus the target e its published relation built D for.

    D v⁻ from the relation (Hunt–Crossley or Lankarani–Nikravesh), then the law's exact
    e(D v⁻) for a rigid mass (`viscous.exact_restitution`); independent of K, m and v⁻.
    """
    return viscous.exact_restitution(_DAMPING_FROM_E[law](restitution, 1.0)) - restitution


def yield_velocity(law, params, mass):
    """Thornton's v_y (m/s) for a rigid (effective) mass m (kg); inf for laws without yield."""
    return thornton.yield_velocity(params, mass) if law == THORNTON else math.inf
