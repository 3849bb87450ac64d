"""TOML scenes: built-in names or files, `--set` overrides, validation into dataclasses.

Reading the text and applying overrides: `fem_impact.scene.text`; the checks of single
values: `fem_impact.scene.fields`; here: the tables' structure and the checks across fields.
"""

from __future__ import annotations

import math
from pathlib import Path

from fem_impact.modal import MASS_MATRICES
from fem_impact.modal.modeset import ALL_FAMILIES, FAMILIES
from fem_impact.scene import fields as f
from fem_impact.scene import schema
from fem_impact.errors import SceneError
from fem_impact.contact.hertz import effective_modulus, hertz_stiffness
from fem_impact.scene.law_fields import law_fields
from fem_impact.scene.theories import BUILDERS, KNOWN_THEORIES, default_theory
from fem_impact.scene.theories import available as theory_available
from fem_impact.scene.text import (apply_overrides, builtin_scene_text, builtin_scenes,  # noqa: F401
                                   parse_override, parse_toml, read_scene_table)
from fem_impact.scene.description import (DEFAULT_RTOL, EFFECTS, MODAL_METHOD, SCIPY_METHODS, Contact,
                              FlexibleBody, ModeSpec, RigidBody, Scene, SolverSpec)

GROUND = "ground"
MAX_MODES, MAX_ELEMENTS = f.MAX_MODES, f.MAX_ELEMENTS      # kept here for older imports
# What each table may hold: fem_impact.scene.schema (also the documentation's reference)
_MODE_KEYS = schema.keys(schema.MODES)
_RIGID_KEYS = schema.keys(schema.RIGID_BODY)
_FLEX_KEYS = schema.keys(schema.FLEXIBLE_BODY)
_CONTACT_KEYS = schema.keys(schema.CONTACT)
_TOP_KEYS = schema.keys(schema.TOP)
_SECTIONS = ("rectangle", "circle")
# A plane-stress mode set is an FE set on a 2D mesh: no 1D element or mass-matrix choice.
_PLANE_MODE_KEYS = _MODE_KEYS - {"element", "mass"}
_PLANE_ONLY = ("height", "contact_width")            # body fields of plane stress only
_TIMOSHENKO_ONLY = ("shear_modulus", "shear_coefficient", "section")


def load_scene(name_or_path, overrides=None) -> Scene:
    """Read a built-in scene (by name) or a TOML file, apply overrides, validate.

    overrides: None; one "PATH=VALUE" string (VALUE in TOML, as `--set` takes it), e.g.
    "bodies.rod.modes.count=60"; a list of such strings and/or (PATH, value) pairs; or a
    mapping {PATH: value} of Python values. Anything else raises SceneError("overrides").
    Raises SceneError naming the field for any invalid scene.
    """
    table, source = read_scene_table(name_or_path)
    table = apply_overrides(table, overrides)
    default_name = Path(str(name_or_path)).stem
    return scene_from_table(table, source, default_name)


def scene_from_table(table: dict, source: str = "", default_name: str = "scene") -> Scene:
    f.check_keys(table, _TOP_KEYS, "")
    bodies_t = table.get("bodies")
    if not isinstance(bodies_t, dict) or not bodies_t:
        raise SceneError("bodies", "a scene needs at least one body table [bodies.NAME]")
    if GROUND in bodies_t:
        raise SceneError(f"bodies.{GROUND}", f"{GROUND!r} is reserved for the fixed stop")
    bodies = {f.table_name(name, "bodies"): _body(name, t) for name, t in bodies_t.items()}
    contacts_t = table.get("contacts")
    if not isinstance(contacts_t, dict) or not contacts_t:
        raise SceneError("contacts", "a scene needs at least one contact table [contacts.NAME]")
    _check_speeds(bodies)
    contacts = {f.table_name(name, "contacts"): _contact(name, t, bodies)
                for name, t in contacts_t.items()}
    effects_t = table.get("effects", {})
    f.check_keys(effects_t, schema.keys(schema.EFFECTS), "effects")
    effects = {k: f.switch(effects_t.get(k, "auto"), f"effects.{k}") for k in EFFECTS}
    return Scene(
        name=f.string(table.get("name", default_name), "name"),
        description=f.string(table.get("description", ""), "description"),
        bodies=bodies, contacts=contacts,
        gravity=f.gravity(table.get("gravity", [0.0, 0.0]), "gravity"),
        effects=effects, solver=_solver(table.get("solver", {})), source=source,
    )


def _solver(t: dict) -> SolverSpec:
    f.check_keys(t, schema.keys(schema.SOLVER), "solver")
    opt = lambda k: None if t.get(k) is None else f.number(t[k], f"solver.{k}", positive=True)
    method = f.choice(t.get("method", MODAL_METHOD), "solver.method", (MODAL_METHOD,) + SCIPY_METHODS)
    rtol = f.number(t.get("rtol", DEFAULT_RTOL.get(method, 1e-9)), "solver.rtol", positive=True)
    if not 1e-14 <= rtol <= 1e-3:
        raise SceneError("solver.rtol", f"must lie between 1e-14 and 1e-3, got {rtol}")
    if t.get("max_step") is not None and method == MODAL_METHOD:
        raise SceneError("solver.max_step", f"applies to SciPy's methods only; {MODAL_METHOD} "
                         "needs no step limit (remove it, or choose a method such as \"DOP853\")")
    return SolverSpec(method=method, rtol=rtol, time_limit=opt("time_limit"), max_step=opt("max_step"),
                      jit=f.switch(t.get("jit", "auto"), "solver.jit"),
                      max_steps=f.integer(t.get("max_steps", SolverSpec.max_steps), "solver.max_steps",
                                          maximum=10**9))


def _modes(t, path) -> ModeSpec:
    f.check_keys(t, _MODE_KEYS, path)
    if "family" not in t or "count" not in t:
        raise SceneError(path, "needs family and count, e.g. {family = \"bar-free-free\", count = 30}")
    spec = ModeSpec(
        family=f.choice(t["family"], f"{path}.family", ALL_FAMILIES),
        count=f.mode_count(t["count"], f"{path}.count"),
        source=f.choice(t.get("source", "analytic"), f"{path}.source", ("analytic", "fe")),
        damping_ratio=f.damping_ratio(t.get("damping_ratio", 0.0), f"{path}.damping_ratio"),
        element=None if "element" not in t else f.string(t["element"], f"{path}.element"),
        elements=None if "elements" not in t else f.element_count(t["elements"], f"{path}.elements"),
        mesh=None if "mesh" not in t else f.string(t["mesh"], f"{path}.mesh"),
        mass=None if "mass" not in t else f.choice(t["mass"], f"{path}.mass", MASS_MATRICES),
    )
    if "symmetric" in t:
        raise SceneError(f"{path}.symmetric", 'applies to theory = "plane-stress" only')
    if spec.source == "analytic" and (spec.element or spec.elements or spec.mesh or spec.mass):
        raise SceneError(path, 'element, elements, mesh and mass apply to source = "fe" only')
    if spec.source == "fe":
        _check_fe_cost(spec, path)
    return spec


def _check_fe_cost(spec: ModeSpec, path):
    """Refuse, before any assembly, FE modes estimated to take more than FE_SECONDS_MAX."""
    from fem_impact.modal.fe import estimated_seconds
    try:
        seconds = estimated_seconds(spec.family, spec.count, spec.element, spec.elements, spec.mesh)
    except ValueError:                     # a bad element: building the modes names it
        return
    if seconds > f.FE_SECONDS_MAX:
        raise SceneError(f"{path}.count", f"FE modes of {spec.family!r}, count = {spec.count}"
                         f"{'' if spec.elements is None else f' on {spec.elements} elements'}, "
                         f"would take about {_duration(seconds)} to compute (more than "
                         f"{f.FE_SECONDS_MAX:g} s; the cost grows as DOFs × count²): use "
                         'source = "analytic" (the same family, in milliseconds) or fewer modes')


def _duration(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 600 else f"{seconds / 60:.0f} min"


def _motion(t, path):
    return dict(
        position=f.vector2(t.get("position", [0.0, 0.0]), f"{path}.position"),
        angle=f.angle(t.get("angle", 0.0), f"{path}.angle"),
        velocity=f.vector2(t.get("velocity", [0.0, 0.0]), f"{path}.velocity"),
        angular_velocity=f.angular_speed(t.get("angular_velocity", 0.0), f"{path}.angular_velocity"),
        held=f.held_coordinates(t.get("held", []), f"{path}.held"),
        poisson_ratio=f.poisson(t.get("poisson_ratio", 0.3), f"{path}.poisson_ratio"),
    )


def _check_held_motion(motion, path):
    vx, vy = motion["velocity"]
    for coord, v, field in (("x", vx, "velocity"), ("y", vy, "velocity"),
                            ("theta", motion["angular_velocity"], "angular_velocity")):
        if coord in motion["held"] and v != 0.0:
            raise SceneError(f"{path}.{field}", f"{coord} is held, so its velocity must be 0")


def _body(name: str, t: dict):
    path = f"bodies.{name}"
    if not isinstance(t, dict):
        raise SceneError(path, "must be a table")
    kind = t.get("kind", "flexible" if "modes" in t else "rigid")
    f.choice(kind, f"{path}.kind", ("rigid", "flexible"))
    motion = _motion(t, path)
    youngs = None if "youngs_modulus" not in t else f.youngs_modulus(t["youngs_modulus"], f"{path}.youngs_modulus")
    if kind == "rigid":
        f.check_keys(t, _RIGID_KEYS, path)
        if "mass" not in t:
            raise SceneError(f"{path}.mass", "a rigid body needs its mass (kg)")
        inertia = f.moment_of_inertia(t.get("moment_of_inertia", 0.0), f"{path}.moment_of_inertia",
                                      allow_zero=True)
        if inertia == 0.0 and "theta" not in motion["held"]:
            motion["held"] = motion["held"] + ("theta",)   # a point mass has no rotation
        _check_held_motion(motion, path)
        return RigidBody(name=name, mass=f.mass(t["mass"], f"{path}.mass"),
                         moment_of_inertia=inertia, youngs_modulus=youngs, **motion)
    return _flexible(name, t, path, motion, youngs)


def _flexible(name, t, path, motion, youngs):
    f.check_keys(t, _FLEX_KEYS, path)
    for key in ("length", "area", "youngs_modulus", "modes"):
        if key not in t:
            raise SceneError(f"{path}.{key}", "a flexible body needs length, area, "
                             "youngs_modulus, modes and one of density or mass")
    length = f.length(t["length"], f"{path}.length")
    area = f.area(t["area"], f"{path}.area")
    if "density" in t:
        density = f.density(t["density"], f"{path}.density")
        if "mass" in t:
            mass = f.mass(t["mass"], f"{path}.mass")
            if not math.isclose(mass, density * area * length, rel_tol=1e-6):
                raise SceneError(f"{path}.mass", f"{mass} kg disagrees with density·area·length "
                                 f"= {density * area * length:.6g} kg; give only one of them")
    elif "mass" in t:
        density = f.mass(t["mass"], f"{path}.mass") / (area * length)
        f.density(density, f"{path}.mass")       # the density it implies must be real too
    else:
        raise SceneError(f"{path}.density", "give density (kg/m³) or mass (kg)")
    if t.get("theory") == "plane-stress":      # its modes table is a 2D mesh's, not a 1D set
        _available("plane-stress", path)
        return _plane_stress(name, t, path, motion, youngs, length, area, density)
    modes = _modes(t["modes"], f"{path}.modes")
    axial = None if "axial_modes" not in t else _modes(t["axial_modes"], f"{path}.axial_modes")
    if axial and (not axial.family.startswith("bar") or modes.family.startswith("bar")):
        raise SceneError(f"{path}.axial_modes", "must be a bar family, and only on a body whose "
                         "modes are a beam family")
    theory = _theory(t, path, modes)
    bending = not modes.family.startswith("bar")
    second = t.get("second_moment_of_area")
    if bending and second is None:
        raise SceneError(f"{path}.second_moment_of_area", "beam modes need EI: give the second moment of area (m⁴)")
    inertia = t.get("moment_of_inertia")
    _check_held_motion(motion, path)
    for key in _PLANE_ONLY:
        if key in t:
            raise SceneError(f"{path}.{key}", 'applies to theory = "plane-stress" only')
    return FlexibleBody(
        name=name, length=length, area=area, density=density, youngs_modulus=youngs,
        second_moment_of_area=None if second is None else f.second_moment(second, f"{path}.second_moment_of_area"),
        modes=modes, axial_modes=axial,
        moment_of_inertia=None if inertia is None else f.moment_of_inertia(inertia, f"{path}.moment_of_inertia"),
        theory=theory, section=f.choice(t.get("section", "rectangle"), f"{path}.section", _SECTIONS),
        shear_modulus=None if "shear_modulus" not in t else f.youngs_modulus(t["shear_modulus"], f"{path}.shear_modulus"),
        shear_coefficient=None if "shear_coefficient" not in t else f.shear_coefficient(
            t["shear_coefficient"], f"{path}.shear_coefficient"),
        **motion)


def _symmetric(mt, mpath):
    """`modes.symmetric` of a plane-stress body: a bool, on a generated rectangle."""
    value = mt.get("symmetric", False)
    if not isinstance(value, bool):
        raise SceneError(f"{mpath}.symmetric", f"must be true or false, got {f.shown(value)}")
    if value and "mesh" in mt:
        raise SceneError(f"{mpath}.symmetric", "applies to the generated rectangle (elements), not a mesh file")
    if value and "elements" in mt and isinstance(mt["elements"], list) and len(mt["elements"]) == 2 \
            and isinstance(mt["elements"][1], int) and mt["elements"][1] % 2:
        raise SceneError(f"{mpath}.elements", "symmetric modes mesh half the height: give an even ny")
    return value


def _plane_stress(name, t, path, motion, youngs, length, area, density):
    """A plane-stress body (docs/plane-stress.md): modes from a 2D mesh, thickness area/height."""
    for key in ("axial_modes", "moment_of_inertia") + _TIMOSHENKO_ONLY:
        if key in t:
            raise SceneError(f"{path}.{key}", 'does not apply to theory = "plane-stress" (its modes '
                             "carry axial, bending and shear motion, and I_O comes from the mesh); remove it")
    mpath = f"{path}.modes"
    mt = t["modes"]
    f.check_keys(mt, _PLANE_MODE_KEYS, mpath)
    if "family" not in mt or "count" not in mt:
        raise SceneError(mpath, 'needs family and count, e.g. {family = "bar-free-free", count = 80}')
    if mt.get("source", "fe") != "fe":
        raise SceneError(f"{mpath}.source", 'plane-stress modes are FE modes: give "fe" or leave it out')
    if "elements" in mt and "mesh" in mt:
        raise SceneError(f"{mpath}.elements", "give either elements (a generated rectangle) or mesh, not both")
    spec = ModeSpec(
        family=f.choice(mt["family"], f"{mpath}.family", FAMILIES),
        count=f.mode_count(mt["count"], f"{mpath}.count"), source="fe",
        damping_ratio=f.damping_ratio(mt.get("damping_ratio", 0.0), f"{mpath}.damping_ratio"),
        elements=None if "elements" not in mt else f.element_grid(mt["elements"], f"{mpath}.elements"),
        mesh=None if "mesh" not in mt else f.string(mt["mesh"], f"{mpath}.mesh"),
        symmetric=_symmetric(mt, mpath))
    second = t.get("second_moment_of_area")
    if "height" in t:
        height = f.length(t["height"], f"{path}.height")
    elif second is not None:      # the rectangle of this area and second moment: I = A h²/12
        height = math.sqrt(12.0 * f.second_moment(second, f"{path}.second_moment_of_area") / area)
    else:
        raise SceneError(f"{path}.height", 'theory = "plane-stress" needs the in-plane depth h (m); '
                         "the thickness is area / height")
    if height > length:
        raise SceneError(f"{path}.height", f"{height:g} m is above the length {length:g} m: the body's "
                         "x axis is its long side")
    width = None
    if "contact_width" in t:
        width = f.number(t["contact_width"], f"{path}.contact_width", nonnegative=True)
        if width > length:
            raise SceneError(f"{path}.contact_width", f"{width:g} m is above the length {length:g} m")
    _check_held_motion(motion, path)
    return FlexibleBody(
        name=name, length=length, area=area, density=density, youngs_modulus=youngs,
        second_moment_of_area=None if second is None else f.second_moment(second, f"{path}.second_moment_of_area"),
        modes=spec, axial_modes=None, theory="plane-stress", height=height, contact_width=width,
        **motion)


def _available(theory, path) -> str:
    """`theory`: a known name with a builder in this build (`fem_impact.scene.theories`)."""
    theory = f.choice(theory, f"{path}.theory", KNOWN_THEORIES)
    if not theory_available(theory):
        raise SceneError(f"{path}.theory", f"{theory!r} is not available in this build; use one "
                         f"of {', '.join(repr(k) for k in BUILDERS)}")
    return theory


def _theory(t, path, modes) -> str:
    """`theory`: known, available in this build, and one the mode family can take."""
    implied = default_theory(modes.family)
    theory = _available(t.get("theory", implied), path)
    beam = implied != "bar"
    if theory in ("euler-bernoulli", "timoshenko") and not beam:
        raise SceneError(f"{path}.theory", f"{theory!r} needs beam modes (modes.family "
                         f"{modes.family!r} is a bar family): use theory = \"bar\"")
    if theory == "bar" and beam:
        raise SceneError(f"{path}.theory", f"'bar' needs a bar family (modes.family is "
                         f"{modes.family!r}): use \"euler-bernoulli\" or \"timoshenko\"")
    if implied == "timoshenko" and theory != "timoshenko":
        raise SceneError(f"{path}.theory", f"modes.family {modes.family!r} is a Timoshenko family; "
                         "give the attachment as beam-* to choose the theory with this field")
    if theory == "timoshenko" and modes.source == "fe" and (modes.element or modes.mesh or modes.mass):
        raise SceneError(f"{path}.modes", "the Timoshenko FE twin is P4/P3 on a uniform mesh: give "
                         "elements only (element, mesh and mass apply to Euler–Bernoulli beams and bars)")
    return theory


def _check_speeds(bodies: dict):
    """Every material point's speed, |v| + |ω|·L at most, within the impact range and far
    below the slowest wave speed √(E/ρ) of the flexible bodies (quasi-static Hertz)."""
    waves = {n: math.sqrt(b.youngs_modulus / b.density) for n, b in bodies.items()
             if isinstance(b, FlexibleBody)}
    slowest = min(waves, key=waves.get, default=None)
    for name, body in bodies.items():
        translation = math.hypot(*body.velocity)
        rotation = abs(body.angular_velocity) * getattr(body, "length", 0.0)
        field = "velocity" if translation >= rotation else "angular_velocity"
        f.speed(translation + rotation, f"bodies.{name}.{field}", body=slowest,
                wave_speed=None if slowest is None else waves[slowest])


def _contact(name: str, t: dict, bodies: dict) -> Contact:
    path = f"contacts.{name}"
    f.check_keys(t, _CONTACT_KEYS, path)
    pair = t.get("bodies")
    if not isinstance(pair, list) or len(pair) != 2 or not all(isinstance(b, str) for b in pair) \
            or pair[0] == pair[1]:
        raise SceneError(f"{path}.bodies", 'must name two different bodies, e.g. ["striker", "rod"]'
                         f' ("{GROUND}" for a fixed stop), got {f.shown(pair)}')
    for b in pair:
        if b != GROUND and b not in bodies:
            raise SceneError(f"{path}.bodies", f"no body {f.shown(b)}; bodies: {', '.join(bodies)} or {GROUND!r}")
    flexible = [b for b in pair if isinstance(bodies.get(b), FlexibleBody)]
    if len(flexible) > 1:
        raise SceneError(f"{path}.bodies", "contact between two flexible bodies is not supported yet")
    position = None
    if flexible:
        body = bodies[flexible[0]]
        if "position" not in t:
            raise SceneError(f"{path}.position", f"give the material coordinate on {body.name!r} (m)")
        if body.theory == "plane-stress" and isinstance(t["position"], list):
            position = f.vector2(t["position"], f"{path}.position")     # a point of the mesh boundary
        else:
            position = f.number(t["position"], f"{path}.position")
        if not 0.0 <= (position[0] if isinstance(position, tuple) else position) <= body.length:
            raise SceneError(f"{path}.position", f"{position} m is off the body: it must lie in "
                             f"[0, {body.length}] along {body.name!r}")
    elif "position" in t:
        raise SceneError(f"{path}.position", "applies only when one of the bodies is flexible")
    stiffness, radius, modulus = _stiffness(t, path, pair, bodies)
    return Contact(
        name=name, bodies=tuple(pair),
        normal=f.vector2(t.get("normal", [1.0, 0.0]), f"{path}.normal", unit=True),
        stiffness=stiffness, position=position,
        surface=f.choice(t.get("surface", "point"), f"{path}.surface", ("point", "flat")),
        ground_point=None if "ground_point" not in t else f.vector2(t["ground_point"], f"{path}.ground_point"),
        radius=radius, effective_modulus=modulus, **law_fields(t, path, modulus),
    )


def _stiffness(t, path, pair, bodies) -> tuple:
    """(K_h in N/m^1.5, radius R in m or None, E* in Pa or None)."""
    if "stiffness" in t:
        if "radius" in t:
            raise SceneError(f"{path}.radius", "give either stiffness (K_h) or radius, not both")
        return f.hertz_constant(t["stiffness"], f"{path}.stiffness"), None, None
    if "radius" not in t:
        raise SceneError(f"{path}.stiffness", "give the Hertz constant K_h (N/m^1.5), or "
                         "radius (m) with youngs_modulus on both bodies")
    radius = f.radius(t["radius"], f"{path}.radius")
    sides = []
    for b in pair:
        if b == GROUND:
            e = t.get("ground_youngs_modulus", math.inf)
            sides.append((f.youngs_modulus(e, f"{path}.ground_youngs_modulus") if e != math.inf else e,
                          f.poisson(t.get("ground_poisson_ratio", 0.3), f"{path}.ground_poisson_ratio")))
        else:
            if bodies[b].youngs_modulus is None:
                raise SceneError(f"bodies.{b}.youngs_modulus", f"needed to compute {path}.stiffness from radius")
            sides.append((bodies[b].youngs_modulus, bodies[b].poisson_ratio))
    return (float(hertz_stiffness(radius, *sides[0], *sides[1])), radius,
            float(effective_modulus(*sides[0], *sides[1])))
