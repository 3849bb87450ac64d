"""`contacts.NAME.law` and its fields: parsing into Contact, parameters, and bad input."""

import copy
import math

import pytest

from fem_impact import SceneError, load_scene

from fem_impact.contact import laws
from fem_impact.contact.hertz import effective_modulus
from fem_impact.contact import thornton, viscous
from fem_impact.scene.loading import scene_from_table

BALL_ON_BAR = {
    "bodies": {
        "ball": {"mass": 0.1, "youngs_modulus": 2.1e11, "velocity": [1.0, 0.0]},
        "bar": {"length": 1.0, "area": 1e-4, "density": 7800.0, "youngs_modulus": 2.1e11,
                "held": ["y", "theta"], "position": [0.001, 0.0],
                "modes": {"family": "bar-free-free", "count": 5}},
    },
    "contacts": {"impact": {"bodies": ["ball", "bar"], "position": 0.0, "radius": 0.01}},
}


def scene_with(**contact):
    table = copy.deepcopy(BALL_ON_BAR)
    table["contacts"]["impact"].update(contact)
    return scene_from_table(table)


def test_default_law_is_hertz_and_costs_no_parameters():
    c = load_scene("axial-free").contacts["impact"]
    assert c.law == "hertz" and c.damping is None and c.yield_pressure is None
    code, params = laws.law_parameters(c)
    assert code == laws.HERTZ and params[0] == c.stiffness and not params[1:].any()
    assert not laws.has_memory(code)


def test_viscous_law_from_damping_or_restitution():
    scene = load_scene("axial-free", ['contacts.impact.law="hunt-crossley"',
                                      "contacts.impact.damping=0.25"])
    code, params = laws.law_parameters(scene.contacts["impact"])
    assert code == laws.HUNT_CROSSLEY and params[1] == 0.25 and math.isnan(params[2])
    scene = load_scene("axial-free", ['contacts.impact.law="lankarani-nikravesh"',
                                      "contacts.impact.restitution=0.8"])
    c = scene.contacts["impact"]
    code, params = laws.law_parameters(c, impact_velocity=2.0)
    assert code == laws.LANKARANI_NIKRAVESH
    assert params[1] == viscous.lankarani_nikravesh_damping(0.8, 2.0)
    assert (params[2], params[3]) == (0.8, 2.0)
    with pytest.raises(SceneError, match="contacts.impact.restitution: .*impact velocity"):
        laws.law_parameters(c)


def test_thornton_from_radius_and_moduli():
    c = scene_with(law="thornton", yield_pressure=1.6e9).contacts["impact"]
    e_star = float(effective_modulus(2.1e11, 0.3, 2.1e11, 0.3))
    assert c.radius == 0.01 and c.effective_modulus == pytest.approx(e_star, rel=1e-14)
    code, params = laws.law_parameters(c)
    assert code == laws.THORNTON
    assert params[thornton.K] == pytest.approx(c.stiffness, rel=1e-14)    # same Hertz K
    alpha_y, force_y = thornton.yield_point(0.01, e_star, 1.6e9)
    assert params[thornton.YIELD_INDENTATION] == alpha_y and params[thornton.YIELD_FORCE] == force_y
    memory = laws.initial_memory(code, params)
    assert memory[thornton.UNLOADING_STIFFNESS] == params[thornton.K]


@pytest.mark.parametrize("fields, field, words", [
    ({"law": "plastic"}, "contacts.impact.law", "one of"),
    ({"law": "thornton", "yield_pressure": -1e9}, "contacts.impact.yield_pressure", "positive"),
    ({"law": "thornton"}, "contacts.impact.yield_pressure", "needs the limiting"),
    ({"law": "thornton", "yield_pressure": 5e11}, "contacts.impact.yield_pressure",
     "not below the effective modulus"),
    ({"yield_pressure": 1e9}, "contacts.impact.yield_pressure", "does not apply to law = 'hertz'"),
    ({"law": "thornton", "yield_pressure": 1e9, "damping": 0.1}, "contacts.impact.damping",
     "does not apply"),
    ({"restitution": 0.9}, "contacts.impact.restitution", "does not apply"),
    ({"law": "hunt-crossley"}, "contacts.impact.damping", "exactly one of"),
    ({"law": "hunt-crossley", "damping": 0.1, "restitution": 0.9}, "contacts.impact.damping",
     "exactly one of"),
    ({"law": "hunt-crossley", "damping": -0.1}, "contacts.impact.damping", "pulls"),
    ({"law": "lankarani-nikravesh", "restitution": 1.2}, "contacts.impact.restitution", r"\(0, 1\]"),
    ({"law": "lankarani-nikravesh", "restitution": 0.0}, "contacts.impact.restitution", r"\(0, 1\]"),
    ({"law": "hunt-crossley", "damping": "big"}, "contacts.impact.damping", "number"),
])
def test_bad_law_fields_name_the_field(fields, field, words):
    with pytest.raises(SceneError, match=words) as err:
        scene_with(**fields)
    assert err.value.field == field


def test_thornton_needs_radius_not_stiffness():
    with pytest.raises(SceneError, match="needs radius") as err:
        load_scene("axial-free", ['contacts.impact.law="thornton"',
                                  "contacts.impact.yield_pressure=1e9"])
    assert err.value.field == "contacts.impact.radius"
