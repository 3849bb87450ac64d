"""Elastic–perfectly plastic sphere on a flat: Thornton (1997), J. Appl. Mech. 64, 383–386.

The law, in indentation α (m) of a sphere of relative radius R, effective modulus E* and
limiting contact pressure p_y (the Hertz pressure is truncated at p_y):

* elastic loading (Hertz) F = K α^1.5, K = (4/3) E* √R, up to the yield point, where the
  peak Hertz pressure 2 E* a / (π R) reaches p_y:
      a_y = π p_y R / (2 E*),  α_y = a_y² / R,  F_y = K α_y^1.5 = π³ p_y³ R² / (6 E*²);
* plastic loading, linear in α with the contact radius kept at a² = R α:
      F = F_y + π p_y R (α − α_y)        (dF/dα = π p_y R = 2 E* a_y, slope-continuous);
* unloading from the maximum (α*, F*, a* = √(R α*)) on a Hertz curve of enlarged radius
      R_p = 4 E* a*³ / (3 F*),  F = (4/3) E* √R_p (α − α_p)^1.5,  α_p = α* − a*²/R_p,
  the same curve carrying any reload until α* is exceeded, the permanent indentation α_p
  kept between contacts (F = 0 for α ≤ α_p).

With a rigid mass m (or effective mass m*) striking at v, yield starts at
v_y = √(4 F_y α_y / (5 m)) (energy (2/5) F_y α_y stored at yield), which for a sphere of
density ρ is Thornton's v_y = 1.56 √(p_y⁵ / (E*⁴ ρ)) (1.56 = π²/√40). His closed form

    e = (6√3/5)^½ [1 − (1/6)(v_y/v)²]^½ [ (v_y/v) / ((v_y/v) + 2 √(6/5 − (1/5)(v_y/v)²)) ]^¼

is exact for this law: it follows from the energy balance at maximum compression and the
unloading energy (2/5) F* (α* − α_p) = 3 F*² / (10 E* a*) without further approximation
(checked to round-off against that derivation in tests/unit/test_contact_laws.py).
The equation numbers of the paper could not be checked here (its text is not in the
reference corpora); the equations above are its model as restated in its citing literature.

Parameter array (float64, see fem_impact.contact.laws): [K, E*, R, p_y, α_y, F_y].
Memory array: [state, α*, F*, K_u = (4/3) E* √R_p, α_p]; state 0 = loading on the virgin
curve (also before the first touch), 1 = unloading (γ̇ < 0), 2 = reloading on the unloading
curve (γ̇ > 0, γ < α*). Before yield the unloading curve is the Hertz curve itself.
Plain scalar code (`math`, array indexing, fem_impact.contact.hertz's Hertz functions on scalars),
so numba compiles it unchanged (tools/check_laws_numba.py).
"""

from __future__ import annotations

import math

from fem_impact.contact.hertz import hertz_energy, hertz_force, hertz_force_slope

K, MODULUS, RADIUS, YIELD_PRESSURE, YIELD_INDENTATION, YIELD_FORCE = range(6)
STATE, MAX_INDENTATION, MAX_FORCE, UNLOADING_STIFFNESS, PERMANENT_INDENTATION = range(5)
LOADING, UNLOADING, RELOADING = 0.0, 1.0, 2.0
_AT_ROOT = 1e-6


def yield_point(radius, modulus, yield_pressure):
    """(α_y in m, F_y in N) where the peak Hertz pressure reaches p_y (module docstring)."""
    a_y = math.pi * yield_pressure * radius / (2.0 * modulus)
    alpha_y = a_y * a_y / radius
    return alpha_y, float(hertz_force(alpha_y, 4.0 / 3.0 * modulus * math.sqrt(radius)))


def virgin_force(p, alpha):
    """(F, dF/dα) on the loading curve never passed before: Hertz, then linear plastic."""
    if alpha <= p[YIELD_INDENTATION]:
        return float(hertz_force(alpha, p[K])), float(hertz_force_slope(alpha, p[K]))
    slope = math.pi * p[YIELD_PRESSURE] * p[RADIUS]
    return p[YIELD_FORCE] + slope * (alpha - p[YIELD_INDENTATION]), slope


def virgin_work(p, alpha):
    """Work ∫₀^α F dα along the loading curve (J)."""
    alpha_y = p[YIELD_INDENTATION]
    if alpha <= alpha_y:
        return float(hertz_energy(alpha, p[K]))
    d = alpha - alpha_y
    return (float(hertz_energy(alpha_y, p[K])) + p[YIELD_FORCE] * d
            + 0.5 * math.pi * p[YIELD_PRESSURE] * p[RADIUS] * d * d)


def unloading_curve(p, alpha_max):
    """(F*, K_u, α_p) of the unloading curve from the maximum α* (N, N/m^1.5, m)."""
    force_max = virgin_force(p, alpha_max)[0]
    if alpha_max <= p[YIELD_INDENTATION]:
        return force_max, p[K], 0.0
    a2 = p[RADIUS] * alpha_max                       # a*² = R α*
    radius_p = 4.0 * p[MODULUS] * a2 * math.sqrt(a2) / (3.0 * force_max)
    return (force_max, 4.0 / 3.0 * p[MODULUS] * math.sqrt(radius_p),
            alpha_max - a2 / radius_p)


def _on_virgin_curve(gamma, gamma_rate, memory):
    alpha_max = memory[MAX_INDENTATION]
    return gamma > alpha_max or (gamma == alpha_max and gamma_rate > 0.0)


def force(p, gamma, gamma_rate, memory):
    """(F, ∂F/∂γ, ∂F/∂γ̇ = 0) in N, N/m, N·s/m at indentation γ (m) with this history."""
    if _on_virgin_curve(gamma, gamma_rate, memory):
        if gamma <= 0.0:
            return 0.0, 0.0, 0.0
        f, slope = virgin_force(p, gamma)
        return f, slope, 0.0
    stiffness = memory[UNLOADING_STIFFNESS]
    elastic = gamma - memory[PERMANENT_INDENTATION]
    if elastic <= 0.0:
        return 0.0, 0.0, 0.0
    return (float(hertz_force(elastic, stiffness)),
            float(hertz_force_slope(elastic, stiffness)), 0.0)


def elastic_energy(p, gamma, memory):
    """Energy the contact would return on unloading from the current state (J)."""
    if gamma > memory[MAX_INDENTATION]:
        _, stiffness, alpha_p = unloading_curve(p, gamma)
    else:
        stiffness, alpha_p = memory[UNLOADING_STIFFNESS], memory[PERMANENT_INDENTATION]
    return float(hertz_energy(gamma - alpha_p, stiffness)) if gamma > alpha_p else 0.0


def plastic_work(p, memory):
    """Work dissipated in plasticity so far: virgin work to α* minus what unloading returns (J)."""
    alpha_max = memory[MAX_INDENTATION]
    if alpha_max <= p[YIELD_INDENTATION]:
        return 0.0
    return virgin_work(p, alpha_max) - float(
        hertz_energy(alpha_max - memory[PERMANENT_INDENTATION], memory[UNLOADING_STIFFNESS]))


def power_split(p, gamma, gamma_rate, memory):
    """(elastic storage rate, plastic work rate, viscous rate = 0) in W; their sum is F γ̇.

    Plastic work accrues only on the plastic loading branch: there the stored energy is
    E(α) = 3 F² / (10 E* a) with a = √(R α), so dE/dα = (3 / 10E*)(2 F F′/a − F² R / (2a³)).
    """
    f = force(p, gamma, gamma_rate, memory)[0]
    if not (gamma_rate > 0.0 and gamma > p[YIELD_INDENTATION]
            and _on_virgin_curve(gamma, gamma_rate, memory)):
        return f * gamma_rate, 0.0, 0.0
    a = math.sqrt(p[RADIUS] * gamma)
    slope = math.pi * p[YIELD_PRESSURE] * p[RADIUS]
    storage = 0.3 / p[MODULUS] * (2.0 * f * slope / a - f * f * p[RADIUS] / (2.0 * a ** 3))
    return storage * gamma_rate, (f - storage) * gamma_rate, 0.0


def initial_memory(p, out):
    """Fill `out` (length ≥ 5) with the virgin state: no contact yet, Hertz unloading."""
    out[:] = 0.0
    out[STATE] = LOADING
    out[UNLOADING_STIFFNESS] = p[K]
    return out


def update_memory(p, gamma, gamma_rate, memory, switched):
    """Memory at a step end (copy): the new maximum if passed, and the branch now followed.

    switched=True says the step ended on a root of `branch_switch`: the branch then changes
    (loading → unloading at γ̇ = 0, unloading → reloading at γ̇ = 0, reloading → loading at
    α*, loading stays loading at the yield point) whatever the round-off of γ, γ̇ at the
    located root. Otherwise the branch is read from γ̇, which is right when a step ended
    inside a branch or past a switch it did not locate (the maximum is then the step end's,
    below the true one: end steps on the roots).
    """
    out = memory.copy()
    if gamma > out[MAX_INDENTATION]:
        _set_maximum(p, gamma, out)
    state = memory[STATE]
    if switched:
        # Which of the branch's roots was hit: the one of γ is located to round-off, so γ
        # within _AT_ROOT of α_y (or α*) means that one. Mistaking a turning point that
        # close for it is harmless: both branches then carry the same Hertz/unloading curve.
        if state == LOADING:
            if memory[MAX_INDENTATION] < p[YIELD_INDENTATION] \
                    and gamma >= p[YIELD_INDENTATION] * (1.0 - _AT_ROOT):
                if out[MAX_INDENTATION] < p[YIELD_INDENTATION]:
                    _set_maximum(p, p[YIELD_INDENTATION], out)
                out[STATE] = LOADING
            else:
                out[STATE] = UNLOADING
        elif state == UNLOADING:
            out[STATE] = RELOADING
        elif gamma >= out[MAX_INDENTATION] * (1.0 - _AT_ROOT):
            out[STATE] = LOADING
        else:
            out[STATE] = UNLOADING
    elif gamma_rate > 0.0:
        out[STATE] = LOADING if gamma >= out[MAX_INDENTATION] else RELOADING
    elif gamma_rate < 0.0:
        out[STATE] = UNLOADING
    return out


def _set_maximum(p, alpha_max, out):
    out[MAX_FORCE], out[UNLOADING_STIFFNESS], out[PERMANENT_INDENTATION] = \
        unloading_curve(p, alpha_max)
    out[MAX_INDENTATION] = alpha_max


def branch_switch(p, gamma, gamma_rate, memory):
    """Positive on the current branch; it crosses zero downward where the next one starts.

    Loading on the virgin curve: γ̇ (the maximum), and before yield also α_y − γ (the
    yield point); unloading: −γ̇ (turning back to reload); reloading: γ̇ and α* − γ (the
    previous maximum). Each branch is monotone in γ between its roots, so a root near a
    turning point is never stepped over. Mixed units (m, m/s): use only the sign.
    """
    state = memory[STATE]
    if state == UNLOADING:
        return -gamma_rate
    if state == RELOADING:
        return min(gamma_rate, memory[MAX_INDENTATION] - gamma)
    if memory[MAX_INDENTATION] < p[YIELD_INDENTATION]:
        return min(gamma_rate, p[YIELD_INDENTATION] - gamma)
    return gamma_rate


def yield_velocity(p, mass):
    """v_y = √(4 F_y α_y / (5 m)) in m/s for a rigid (effective) mass m (kg) on the contact."""
    return math.sqrt(0.8 * p[YIELD_FORCE] * p[YIELD_INDENTATION] / mass)


def closed_form_restitution(velocity_ratio):
    """Thornton's e(v/v_y) for a rigid mass (module docstring); 1 for v ≤ v_y."""
    if velocity_ratio <= 1.0:
        return 1.0
    x = 1.0 / velocity_ratio
    return (math.sqrt(6.0 * math.sqrt(3.0) / 5.0) * math.sqrt(1.0 - x * x / 6.0)
            * (x / (x + 2.0 * math.sqrt(1.2 - 0.2 * x * x))) ** 0.25)
