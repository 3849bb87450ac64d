"""Contact laws beyond Hertz (issue 12): viscous Hertz and Thornton's elastoplastic sphere.

A law is an integer code and a float64 parameter array; its history a float64 memory
array (layouts in `fem_impact.contact.dispatch`). The kernel and the SciPy path call:

    contact_force(law, params, γ, γ̇, memory)  -> (F, ∂F/∂γ, ∂F/∂γ̇)
    update_memory(law, params, γ, γ̇, memory, switched=False) -> memory′   (at step ends)
    branch_switch(law, params, γ, γ̇, memory)  -> float, a sign change = branch change
    contact_zero(law, params, memory)           -> γ where the force vanishes (m)
    elastic_energy / plastic_work / power_split -> the energy ledger

and the scene side `law_parameters(contact, impact_velocity)` -> (code, params),
`initial_memory(law, params)`, `rigid_restitution`, `yield_velocity`.
Hertz itself stays defined once, in fem_impact.contact.hertz.
"""

from fem_impact.contact.dispatch import (HERTZ, HUNT_CROSSLEY, LANKARANI_NIKRAVESH, LAW_CODES,
                                      LAW_NAMES, MEMORY_SIZE, PARAMS_SIZE, THORNTON,
                                      branch_switch, contact_force, contact_zero,
                                      elastic_energy, has_memory, is_rate_dependent,
                                      plastic_work, power_split, update_memory)
from fem_impact.contact.parameters import (initial_memory, law_parameters,
                                        rigid_restitution, thornton_parameters, yield_velocity)

__all__ = ["HERTZ", "HUNT_CROSSLEY", "LANKARANI_NIKRAVESH", "THORNTON", "LAW_CODES",
           "LAW_NAMES", "MEMORY_SIZE", "PARAMS_SIZE", "branch_switch",
           "contact_force", "contact_zero", "elastic_energy", "has_memory", "initial_memory",
           "is_rate_dependent", "law_parameters", "plastic_work", "power_split",
           "rigid_restitution", "thornton_parameters", "update_memory", "yield_velocity"]
