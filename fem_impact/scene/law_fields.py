"""The `contacts.NAME` fields of a contact law, validated: law, damping, restitution, yield_pressure.

Called by the scene reader (`fem_impact.scene.loading`); what each law computes from them
is in `fem_impact.contact`.
"""

from __future__ import annotations

from fem_impact.contact.dispatch import LAW_CODES
from fem_impact.errors import SceneError
from fem_impact.scene import fields as f
from fem_impact.scene import schema as scene_schema

LAW_KEYS = scene_schema.keys(scene_schema.LAW)
_VISCOUS = ("hunt-crossley", "lankarani-nikravesh")


def law_fields(t: dict, path: str, modulus) -> dict:
    """Validated law fields of a contact table: law, damping, restitution, yield_pressure.

    modulus is the effective modulus E* (Pa) when the scene gave `radius`, else None.
    """
    law = f.choice(t.get("law", "hertz"), f"{path}.law", tuple(LAW_CODES))
    out = {"law": law, "damping": None, "restitution": None, "yield_pressure": None}
    for key, owners in (("damping", _VISCOUS), ("restitution", _VISCOUS),
                        ("yield_pressure", ("thornton",))):
        if key in t and law not in owners:
            raise SceneError(f"{path}.{key}", f"does not apply to law = {law!r}; it is a "
                             f"field of law = {' or '.join(map(repr, owners))}")
    if law in _VISCOUS:
        out.update(_viscous_fields(t, path, law))
    elif law == "thornton":
        out["yield_pressure"] = _yield_pressure(t, path, modulus)
    return out


def _viscous_fields(t, path, law):
    if ("damping" in t) == ("restitution" in t):
        raise SceneError(f"{path}.damping", f"law = {law!r} needs exactly one of damping "
                         "(D in s/m, F = K γ^1.5 (1 + D γ̇)) or restitution (target e in (0, 1])")
    if "damping" in t:
        damping = f.number(t["damping"], f"{path}.damping")
        if damping < 0:
            raise SceneError(f"{path}.damping", f"must not be negative, got {damping}: with "
                             "D < 0 the force 1 + D γ̇ pulls on approach faster than 1/|D| "
                             "and the contact feeds energy into the impact")
        return {"damping": damping}
    e = f.number(t["restitution"], f"{path}.restitution")
    if not 0.0 < e <= 1.0:
        raise SceneError(f"{path}.restitution", f"must lie in (0, 1], got {e}")
    return {"restitution": e}


def _yield_pressure(t, path, modulus):
    if modulus is None:
        raise SceneError(f"{path}.radius", "law = 'thornton' needs radius (m) and the moduli of "
                         "both sides, not stiffness: its yield point depends on R and E*")
    if "yield_pressure" not in t:
        raise SceneError(f"{path}.yield_pressure", "law = 'thornton' needs the limiting "
                         "contact pressure p_y (Pa), about 1.6 times the yield stress of the "
                         "softer side")
    return f.yield_pressure(t["yield_pressure"], f"{path}.yield_pressure", modulus)
