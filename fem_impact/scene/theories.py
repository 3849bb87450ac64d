"""Which theory models a flexible body: `bodies.NAME.theory` → the builder of its FlexibleModel.

Every builder takes the validated `FlexibleBody` and returns a `fem_impact.model.bodies.FlexibleModel`
(the invariants the equations of motion need, docs/model.md §1); it is named here as
"module:function" and imported only when a scene uses it. A theory named in
`KNOWN_THEORIES` without a builder is refused by the scene reader ("not available in this
build"). To plug in a theory, add one line to `BUILDERS`.
"""

from __future__ import annotations

import importlib

KNOWN_THEORIES = ("bar", "euler-bernoulli", "timoshenko", "plane-stress")

BUILDERS = {
    "bar": "fem_impact.model.bodies:line_model",
    "euler-bernoulli": "fem_impact.model.bodies:line_model",
    "timoshenko": "fem_impact.model.bodies:line_model",
    "plane-stress": "fem_impact.model.plane_stress:plane_stress_model",
}


def available(theory: str) -> bool:
    """True when this build can model a body under `theory`."""
    return theory in BUILDERS


def builder(theory: str):
    """The function (FlexibleBody → FlexibleModel) of a theory with a builder."""
    module, name = BUILDERS[theory].split(":")
    return getattr(importlib.import_module(module), name)


def default_theory(family: str) -> str:
    """The theory a mode family implies when the body names none: 'bar' for bar families,
    'timoshenko' for timoshenko-* families, 'euler-bernoulli' for the other beams."""
    if family.startswith("bar"):
        return "bar"
    return "timoshenko" if family.startswith("timoshenko") else "euler-bernoulli"


def theory_family(family: str, theory: str) -> str:
    """The mode family of an attachment under a 1D theory: 'beam-cantilever' under
    'timoshenko' is 'timoshenko-cantilever', and back under 'euler-bernoulli'."""
    attachment = family.split("-", 1)[1]
    if theory == "timoshenko":
        return f"timoshenko-{attachment}"
    if theory == "euler-bernoulli":
        return f"beam-{attachment}"
    return family
