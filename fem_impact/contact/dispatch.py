"""One dispatcher over the contact laws: an integer code, a float64 parameter array, a memory.

Every function is plain scalar float code (branches on the integer law code, `math`,
array indexing, fem_impact.contact.hertz's Hertz functions), so the kernel can compile them with
numba unchanged once those Hertz functions are jitted too (tools/check_laws_numba.py).

Codes and arrays (indices are the constants below):

    law                      code  params[0..5]                       memory used
    hertz                    0     [K, 0, 0, 0, 0, 0]                 none
    hunt-crossley            1     [K, D, e or nan, v⁻ or nan, 0, 0]  [clipped, 0, 0, 0, 0]
    lankarani-nikravesh      2     [K, D, e or nan, v⁻ or nan, 0, 0]  [clipped, 0, 0, 0, 0]
    thornton                 3     [K, E*, R, p_y, α_y, F_y]          [state, α*, F*, K_u, α_p]
    (viscous laws' memory: [clipped 0/1, 0, 0, 0, 0]; Thornton's state: 0 loading on the
    virgin curve, 1 unloading, 2 reloading below α*)

K in N/m^1.5, D in s/m, e the target restitution D was built from (nan when D was given)
and v⁻ (m/s) the impact velocity used; E*, p_y in Pa; R, α_y, α*, α_p in m; F_y, F* in N.
"""

from __future__ import annotations

from fem_impact.contact import thornton, viscous

HERTZ, HUNT_CROSSLEY, LANKARANI_NIKRAVESH, THORNTON = 0, 1, 2, 3
LAW_CODES = {"hertz": HERTZ, "hunt-crossley": HUNT_CROSSLEY,
             "lankarani-nikravesh": LANKARANI_NIKRAVESH, "thornton": THORNTON}
LAW_NAMES = {code: name for name, code in LAW_CODES.items()}
PARAMS_SIZE = 6
MEMORY_SIZE = 5
P_STIFFNESS, P_DAMPING, P_RESTITUTION, P_IMPACT_VELOCITY = 0, 1, 2, 3


def contact_force(law, params, gamma, gamma_rate, memory):
    """(F, ∂F/∂γ, ∂F/∂γ̇) in N, N/m, N·s/m; F ≥ 0, and 0 for γ ≤ contact_zero.

    gamma γ: indentation (m, > 0 in overlap); gamma_rate γ̇ (m/s, > 0 closing); memory as
    left by `update_memory` at the last step end (its content is ignored by laws without
    history).
    """
    if law == HERTZ:
        return viscous.force(params[P_STIFFNESS], 0.0, gamma, gamma_rate)
    if law == HUNT_CROSSLEY or law == LANKARANI_NIKRAVESH:
        return viscous.force(params[P_STIFFNESS], params[P_DAMPING], gamma, gamma_rate)
    return thornton.force(params, gamma, gamma_rate, memory)


def update_memory(law, params, gamma, gamma_rate, memory, switched=False):
    """Memory after a step that ended at (γ, γ̇): a new array (the input is not modified).

    switched=True when the step was ended on a root of `branch_switch` (the branch flips
    there). Laws without history return a copy unchanged.
    """
    if law == THORNTON:
        return thornton.update_memory(params, gamma, gamma_rate, memory, switched)
    if law == HUNT_CROSSLEY or law == LANKARANI_NIKRAVESH:
        return viscous.update_memory(params[P_DAMPING], gamma, gamma_rate, memory, switched)
    return memory.copy()


def branch_switch(law, params, gamma, gamma_rate, memory):
    """Positive while the current branch holds; a sign change marks a branch change.

    It crosses zero downward where the next branch starts; end the step there and call
    update_memory(..., switched=True). Hertz: always 1 (no branch). Viscous laws: ±(1 + D γ̇)
    in contact (the clip engages or releases). Thornton: `thornton.branch_switch` (yield,
    maximum, turning back, previous maximum regained). Units vary: use only the sign.
    """
    if law == HERTZ:
        return 1.0
    if law == HUNT_CROSSLEY or law == LANKARANI_NIKRAVESH:
        return viscous.branch_switch(params[P_DAMPING], gamma, gamma_rate, memory)
    return thornton.branch_switch(params, gamma, gamma_rate, memory)


def contact_zero(law, params, memory):
    """Indentation (m) at which the force vanishes: 0, or α_p after a Thornton yield."""
    if law == THORNTON:
        return memory[thornton.PERMANENT_INDENTATION]
    return 0.0


def elastic_energy(law, params, gamma, memory):
    """Recoverable energy stored in the contact at indentation γ with this memory (J)."""
    if law == THORNTON:
        return thornton.elastic_energy(params, gamma, memory)
    return viscous.elastic_energy(params[P_STIFFNESS], gamma)


def plastic_work(law, params, memory):
    """Plastic work dissipated up to the state this memory records (J); 0 for other laws.

    A state function of the memory, so the ledger needs no quadrature for it.
    """
    if law == THORNTON:
        return thornton.plastic_work(params, memory)
    return 0.0


def power_split(law, params, gamma, gamma_rate, memory):
    """(elastic storage rate, plastic work rate, viscous dissipation rate) in W.

    They sum to the contact power F γ̇ (F the value `contact_force` gives).
    """
    if law == THORNTON:
        return thornton.power_split(params, gamma, gamma_rate, memory)
    damping = 0.0 if law == HERTZ else params[P_DAMPING]
    return viscous.power_split(params[P_STIFFNESS], damping, gamma, gamma_rate)


def has_memory(law):
    """True when the law keeps state: only then must the kernel call update_memory.

    Thornton keeps its maximum and branch, the viscous laws only whether the clip is
    engaged (for `branch_switch`; their force does not read it); Hertz keeps nothing.
    """
    return law != HERTZ


def is_rate_dependent(law):
    """True when ∂F/∂γ̇ can be non-zero (the viscous laws)."""
    return law == HUNT_CROSSLEY or law == LANKARANI_NIKRAVESH
