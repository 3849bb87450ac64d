"""The fields a scene file may hold, table by table: name, unit, meaning.

This table is what the validators accept (`fem_impact.scene.loading` takes each table's
allowed keys from here, so a field missing from it is refused as unknown) and what the
scene-file reference of the documentation prints (docs/_ext/femdocs.py); the checks of
each value stay in `fem_impact.scene.fields` and `fem_impact.scene.loading`. `limits` names a range
constant of fields.py, `choices` a tuple in the code ("module:NAME"), so the reference
shows the numbers and names the validators use.
"""

from __future__ import annotations

from typing import NamedTuple


class Field(NamedTuple):
    name: str
    unit: str
    meaning: str
    limits: str = ""        # a (low, high) constant of fem_impact.scene.fields, e.g. "LENGTH_RANGE"
    choices: str = ""       # "module:NAME" of a tuple of the accepted strings


TOP = (
    Field("name", "", "scene name (default: the file name without .toml)"),
    Field("description", "", "free text, shown by `fem-impact scenes`"),
    Field("gravity", "m/s²", "uniform gravity [gx, gy]; default none; |g| ≤ GRAVITY_MAX"),
    Field("bodies", "", "the bodies, a table [bodies.NAME] each (at least one)"),
    Field("contacts", "", "the contacts, a table [contacts.NAME] each (at least one)"),
    Field("effects", "", "switches of the inertia and load terms: table [effects]"),
    Field("solver", "", "integration method and tolerances: table [solver]"),
)

_COMMON = (
    Field("kind", "", '"rigid" (default without `modes`) or "flexible" (default with `modes`)'),
    Field("position", "m", "rigid: centre of mass; flexible: frame origin (material end "
          "x = 0), at t = 0; default [0, 0]"),
    Field("angle", "rad", "angle at t = 0 (flexible: of the body axis); default 0"),
    Field("velocity", "m/s", "at t = 0, of the centre of mass (rigid) or the frame origin "
          "(flexible; the body starts undeformed); default [0, 0]"),
    Field("angular_velocity", "rad/s", "at t = 0; default 0; |ω| ≤ ANGULAR_SPEED_MAX"),
    Field("held", "", 'list drawn from "x", "y", "theta": reference coordinates removed from '
          'the unknowns (flexible: ["x", "y"] is a pin at x = 0, ["y", "theta"] axial motion '
          "only; hold both x and y or neither when θ is free)"),
    Field("youngs_modulus", "Pa", "E; required on a flexible body, on a rigid one only to "
          "compute K_h from `contacts.NAME.radius`", limits="MODULUS_RANGE"),
    Field("poisson_ratio", "–", "ν, for K_h from a radius; 0 ≤ ν < 0.5, default 0.3"),
    Field("mass", "kg", "rigid: required; flexible: give it or `density`", limits="MASS_RANGE"),
    Field("moment_of_inertia", "kg·m²", "rigid: about the centre of mass, 0 (default) is a "
          "point mass whose θ is then held; flexible: override of I_O = ρAL³/3 about x = 0 "
          "(the mass matrix must stay positive definite)", limits="INERTIA_RANGE"),
    Field("description", "", "free text"),
)

RIGID_BODY = _COMMON

FLEXIBLE_BODY = _COMMON + (
    Field("length", "m", "required", limits="LENGTH_RANGE"),
    Field("area", "m²", "cross-section A, required", limits="AREA_RANGE"),
    Field("density", "kg/m³", "ρ; give it or `mass`", limits="DENSITY_RANGE"),
    Field("second_moment_of_area", "m⁴", "I of the section, required for beam modes",
          limits="SECOND_MOMENT_RANGE"),
    Field("modes", "", "the elastic mode set: table `bodies.NAME.modes`"),
    Field("axial_modes", "", "optional extra bar mode set on a beam (axial and bending "
          "together), a table like `modes`"),
    Field("theory", "", '"bar" (default for bar modes), "euler-bernoulli" (default for beam '
          'modes), "timoshenko" (shear and rotary inertia, docs/timoshenko.md), "plane-stress" '
          "(a 2D continuum of FE modes on a mesh, docs/plane-stress.md)",
          choices="fem_impact.scene.theories:KNOWN_THEORIES"),
    Field("height", "m", "plane stress only: the in-plane depth h, at most the length; the "
          "thickness is area/height; default √(12 I/A) from `second_moment_of_area`",
          limits="LENGTH_RANGE"),
    Field("contact_width", "m", "plane stress only: the face patch a contact force spreads "
          "over, 0 ≤ width ≤ length (0: one node); default the height"),
    Field("shear_modulus", "Pa", "G, Timoshenko only; default E/(2(1 + ν))", limits="MODULUS_RANGE"),
    Field("shear_coefficient", "–", "κ, Timoshenko only, 0 < κ ≤ 1; default from `section`"),
    Field("section", "", 'Timoshenko only: "rectangle" (κ = 10(1+ν)/(12+11ν), the default) or '
          '"circle" (κ = 6(1+ν)/(7+6ν))'),
)

MODES = (
    Field("family", "", "the mode family, clamp or pin at x = 0", choices="fem_impact.modal.modeset:ALL_FAMILIES"),
    Field("count", "", "number of elastic modes, 1 … MAX_MODES"),
    Field("source", "", '"analytic" (default) or "fe" (scikit-fem twins, the same interface)'),
    Field("element", "", 'FE only: "P1", "P2" (bar default), "P3" …, "hermite" (beam default)'),
    Field("elements", "", "FE only: a uniform mesh of this many elements (default 24·count, "
          "at least 64), ≤ MAX_ELEMENTS; plane stress: [nx, ny], the generated rectangle's "
          "biquadratic quads along and across (default ny = 2, nx = max(L/h, 2(count + 2)))"),
    Field("mesh", "", "FE only: a mesh file, a name under meshes/ or a path; plane stress: a "
          "2D meshio file of only triangles (P2) or only quads (Q2) on 0 ≤ x ≤ L"),
    Field("symmetric", "", "plane stress only: true keeps the modes symmetric about the "
          "mid-line (the half strip, ny even), for a contact on the mid-line along the axis; "
          "default false"),
    Field("mass", "", 'FE only: "consistent" (default; frequencies converge from above at '
          'h^(2p), Hermite h⁴) or "blended" (h^(2p+2), Hermite h⁶)',
          choices="fem_impact.modal:MASS_MATRICES"),
    Field("damping_ratio", "–", "modal damping ζ, 0 ≤ ζ < 1 (default 0, elastic)"),
)

LAW = (
    Field("law", "", 'contact law: "hertz" (default), viscous "hunt-crossley" and '
          '"lankarani-nikravesh", elastoplastic "thornton" (docs/contact-laws.md)',
          choices="fem_impact.contact.dispatch:LAW_CODES"),
    Field("damping", "s/m", "viscous laws: D in F = K_h γ^1.5 (1 + D γ̇); or `restitution`"),
    Field("restitution", "–", "viscous laws: the target e in (0, 1] that sets D from the "
          "approach speed at first touch, through the law's published relation"),
    Field("yield_pressure", "Pa", "thornton: the limiting contact pressure p_y; needs "
          "`radius` and both sides' moduli"),
)

CONTACT = (
    Field("bodies", "", '[A, B]: the body whose point strikes and the body it strikes '
          '("ground" for a fixed stop)'),
    Field("normal", "–", "unit normal from A into B, global at t = 0; default [1, 0]"),
    Field("surface", "", '"point" (default): the normal is fixed in space; "flat": it turns '
          "with B (angular momentum is then conserved exactly)"),
    Field("position", "m", "material coordinate x on the flexible body; must lie on it; "
          "plane stress also [x, y], the boundary point nearest it (default: the end face's "
          "mid-line point, or the face the normal points to)"),
    Field("stiffness", "N/m^1.5", "Hertz constant K_h; or `radius`", limits="STIFFNESS_RANGE"),
    Field("radius", "m", "instead of `stiffness`: K_h = (4/3)E*√R from both sides' E and ν",
          limits="RADIUS_RANGE"),
    Field("ground_point", "m", "where the fixed stop is; default the other body's contact "
          "point at t = 0"),
    Field("ground_youngs_modulus", "Pa", "the ground's E for K_h from a radius (default: "
          "rigid)", limits="MODULUS_RANGE"),
    Field("ground_poisson_ratio", "–", "the ground's ν (default 0.3)"),
    Field("description", "", "free text"),
) + LAW

EFFECTS = tuple(Field(name, "", meaning + '; "auto" (default: assembled only when the scene '
                      "has the term), true or false (switch an applicable term off)")
                for name, meaning in (
    ("rotation_dependent_inertia", "inertia terms that depend on the body's rotation θ"),
    ("quadratic_velocity", "the quadratic velocity (centrifugal and Coriolis) terms"),
    ("deformation_dependent_inertia", "inertia terms that depend on the deformation"),
    ("gravity", "the gravity load"),
    ("modal_damping", "the modal damping of `modes.damping_ratio`"),
))

SOLVER = (
    Field("method", "", '"modal-collocation" (default, docs/kernel.md) or one of SciPy\'s '
          "solve_ivp methods on the same equations (Hertz law only)",
          choices="fem_impact.scene.description:SCIPY_METHODS"),
    Field("rtol", "–", "local tolerance, 1e-14 … 1e-3; default 1e-6 for modal-collocation, "
          "1e-9 for SciPy's methods"),
    Field("jit", "", '"auto" (default), true or false: the kernel compiled by numba or '
          'interpreted; "auto" compiles only for large runs or a warm cache'),
    Field("max_steps", "", "refuse a run estimated (before it starts) to need more steps, "
          "stop one that reaches it; default 50000"),
    Field("time_limit", "s", "default 2000 Hertz contact times"),
    Field("max_step", "s", "largest step, SciPy's methods only"),
)

# The tables in the order of the reference, with the TOML heading each stands for.
TABLES = (
    ("", "top level", TOP),
    ("bodies.NAME", "a rigid body (no `modes`)", RIGID_BODY),
    ("bodies.NAME", "a flexible, uniform slender body (has `modes`)", FLEXIBLE_BODY),
    ("bodies.NAME.modes", "the mode set of a flexible body (also `axial_modes`)", MODES),
    ("contacts.NAME", "a contact between two bodies, or a body and the ground", CONTACT),
    ("effects", "terms of the equations of motion", EFFECTS),
    ("solver", "integration", SOLVER),
)


def keys(table) -> frozenset:
    """The field names of one of the tables above (what check_keys allows)."""
    return frozenset(field.name for field in table)
