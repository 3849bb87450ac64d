"""Whether the contact model holds for a run: the checks behind two of its warnings.

* **The indentation must be small.** Hertz theory treats each side as a half-space with
  a contact patch small against its radius of curvature R and against the body; with
  γ = a²/R, a peak indentation γ ≤ 1 % of R is a patch a ≤ √0.01 R = R/10, the usual
  limit of Hertz's small-strain theory. The floating-frame model adds that the contact
  is a point of the body's axis: the same 1 % of the body's own section depth (and of its
  length) keeps the striker outside the section. So a peak indentation above
  INDENTATION_FRACTION of the smallest of R (when the scene gives it) and, for each
  flexible body in the contact, its length and section depth (`section_depth`) is a
  warning. The paper's rod at 2 m/s indents 95 µm, 0.53 % of its √A = 17.7 mm; a
  contact of K_h = 1 N/m^1.5 sinks 0.98 m into it.
* **A viscous law's target restitution must be near 1.** Hunt & Crossley's
  D = 3(1 − e)/(2v⁻) and Lankarani & Nikravesh's D = 3(1 − e²)/(4v⁻) are first order in
  1 − e (fem_impact.contact.viscous). The law's exact e for a rigid mass with that D
  (`laws.parameters.relation_error`, which depends on e alone) differs from the target by more
  than TARGET_TOLERANCE = 0.01 below e = 0.894 (Hunt–Crossley) and e = 0.914
  (Lankarani–Nikravesh; at e = 0.8 they give 0.833 and 0.847); the target is then a warning
  that says which e that D really gives. A target of 1e-300 gives 0.49 and 0.66.
"""

from __future__ import annotations

import math

from fem_impact.contact.laws import HUNT_CROSSLEY, LANKARANI_NIKRAVESH, LAW_CODES
from fem_impact.contact.parameters import relation_error
from fem_impact.scene.description import FlexibleBody

INDENTATION_FRACTION = 0.01
TARGET_TOLERANCE = 0.01
_RELATIONS = {HUNT_CROSSLEY: "Hunt–Crossley's D = 3(1 − e)/(2v⁻)",
              LANKARANI_NIKRAVESH: "Lankarani–Nikravesh's D = 3(1 − e²)/(4v⁻)"}


def section_depth(body: FlexibleBody) -> float:
    """The section's smallest size (m): √A, or the depth √(12 I/A) of the rectangle of the
    same A and I (the thickness a transverse impact meets) when that is smaller."""
    depth = math.sqrt(body.area)
    if body.second_moment_of_area is not None:
        depth = min(depth, math.sqrt(12.0 * body.second_moment_of_area / body.area))
    return depth


def contact_dimensions(scene, contact) -> dict:
    """The dimensions (m) a contact's indentation must be small against, by name."""
    sizes = {} if contact.radius is None else {f"contacts.{contact.name}.radius": contact.radius}
    for name in contact.bodies:
        body = scene.bodies.get(name)
        if isinstance(body, FlexibleBody):
            sizes[f"bodies.{name}.length"] = body.length
            sizes[f"the section depth of {name!r}"] = section_depth(body)
    return sizes


def indentation_warnings(scene, summaries: dict) -> list:
    """A warning per contact whose peak indentation (m) is not small (module docstring)."""
    out = []
    for name, summary in summaries.items():
        sizes = contact_dimensions(scene, scene.contacts[name])
        peak = summary.get("peak_indentation_m")
        if not sizes or peak is None:
            continue
        what, size = min(sizes.items(), key=lambda item: item[1])
        if peak > INDENTATION_FRACTION * size:
            out.append(f"contacts.{name}: the peak indentation {peak:.3g} m is {100 * peak / size:.3g} % "
                       f"of {what} ({size:.3g} m), above {100 * INDENTATION_FRACTION:g} %: Hertz contact "
                       "holds for small indentations only; check the contact's stiffness and the speeds")
    return out


def target_restitution_warnings(scene) -> list:
    """A warning per viscous contact whose target e lies outside its relation's validity."""
    out = []
    for contact in scene.contacts.values():
        law = LAW_CODES[contact.law]
        if law not in _RELATIONS or contact.restitution is None:
            continue
        target = contact.restitution
        error = relation_error(law, target)
        if abs(error) > TARGET_TOLERANCE:
            out.append(f"contacts.{contact.name}.restitution = {target:.3g} is outside the validity of "
                       f"{_RELATIONS[law]}, first order in 1 − e: for a rigid mass this D gives "
                       f"e = {target + error:.3g}; give a target near 1 (within {TARGET_TOLERANCE:g} above "
                       "e ≈ 0.9) or the damping D itself")
    return out
