"""Validators for scene fields: one small function per kind of value.

Each takes the raw TOML value and the dotted field path and returns a clean value or
raises SceneError naming the field and the fix. Messages echo at most `shown(value)`,
a bounded repr, never the whole value (a long array would make a megabyte line).

Physical magnitudes are checked against ranges that span real bodies with margin (SI
units); a value outside is a typo or a unit slip, and would only overflow or stall the
run. The ranges are module constants, so the CLI's other commands use the same ones.
"""

from __future__ import annotations

import difflib
import math
import numbers
import reprlib

from fem_impact.errors import SceneError

MAX_MODES = 2000          # beyond this the dense modal matrices alone take gigabytes
MAX_ELEMENTS = 200_000
MAX_SHOWN = 80            # characters of a user's value echoed in a message
# CPU seconds an FE mode set may be estimated to take (modal.fe.estimated_seconds): the
# analytic families give the same modes in milliseconds, so FE twins are a cross-check,
# which tens to hundreds of modes serve; ~700 modes on the default mesh take this long
FE_SECONDS_MAX = 120.0

LENGTH_RANGE = (1e-6, 1e4)            # m: a MEMS beam to a 10 km tether
RADIUS_RANGE = (1e-6, 1e2)            # m: contact radii, an asperity to 100 m
MODULUS_RANGE = (1e3, 1e13)           # Pa: soft gels (~1 kPa) to 8x diamond (1.2 TPa)
DENSITY_RANGE = (0.1, 1e5)            # kg/m³: aerogels to 4x osmium (22 600)
MASS_RANGE = (1e-9, 1e6)              # kg: a microgram to a thousand tonnes
AREA_RANGE = (1e-12, 1e2)             # m²: a 1 µm square to a 10 m square
SECOND_MOMENT_RANGE = (1e-26, 1e3)    # m⁴: the same sections' b⁴/12, with margin
INERTIA_RANGE = (1e-30, 1e14)         # kg·m²: MASS_RANGE times radii of gyration
SPEED_RANGE = (1e-6, 1e3)             # m/s: nonzero speeds of an elastic impact
ANGULAR_SPEED_MAX = 1e5               # rad/s: beyond ultracentrifuges (~1.5e4)
ANGLE_MAX = 4 * math.pi               # rad: one turn either way of [-π, π] or [0, 2π]
GRAVITY_MAX = 1e4                     # m/s², 1000 g
QUASI_STATIC_FRACTION = 0.1           # impact speed / wave speed √(E/ρ), at most
# K_h = (4/3)E*√R (fem_impact.contact.hertz.hertz_stiffness) over MODULUS_RANGE and RADIUS_RANGE
# is 0.67..1.8e14 N/m^1.5 (two 1 kPa bodies on 1 µm .. 10 TPa on a rigid flat at 100 m);
# tests/unit/test_bad_input.py checks that this range covers it.
STIFFNESS_RANGE = (0.5, 2e14)
# p_y / E* of a Thornton contact. p_y ≈ 1.6 σ_y, and yield strains σ_y/E of solids run from
# ~1e-4 (annealed pure metals: lead, aluminium, copper) to a few 1e-2 (polymers), so real
# ratios lie in ~1e-4..1e-1; 1e-6 leaves two decades. Below it the contact flows with
# almost no force (the striker sinks in) and the unloading radius R_p = 4E*a*³/(3F*)
# overflows. Above 1 no solid yields (the contact radius at yield would exceed R).
YIELD_RATIO_RANGE = (1e-6, 1.0)

_SHOWN = reprlib.Repr()
_SHOWN.maxstring = _SHOWN.maxother = 60
_SHOWN.maxlist = _SHOWN.maxtuple = _SHOWN.maxdict = 6
_SHOWN.maxlevel = 3


def shown(value) -> str:
    """repr(value) cut to at most MAX_SHOWN characters, for error messages."""
    try:
        text = _SHOWN.repr(value)
    except (ValueError, RecursionError):   # e.g. an int beyond str()'s digit limit
        text = f"<a {type(value).__name__} too large to show>"
    return text if len(text) <= MAX_SHOWN else text[:MAX_SHOWN - 3] + "..."


def clip(text: str) -> str:
    """A field path or file name cut to at most MAX_SHOWN characters."""
    return text if len(text) <= MAX_SHOWN else text[:MAX_SHOWN - 3] + "..."


def table_name(value, path):
    """The NAME of a [bodies.NAME] or [contacts.NAME] table: 1-64 characters, no dots (a
    dot would split the name in --set paths)."""
    if not 0 < len(value) <= 64 or "." in value:
        raise SceneError(f"{path}.{clip(value)}", "a table name must have 1 to 64 "
                         "characters and no dots, e.g. [bodies.rod]")
    return value


def did_you_mean(value, choices) -> str:
    """" (did you mean 'x'?)" for the one of `choices` closest to a misspelt `value`
    (difflib), or "" when none is close."""
    near = difflib.get_close_matches(str(value), [str(c) for c in choices], n=1)
    return f" (did you mean {near[0]!r}?)" if near else ""


def check_keys(table: dict, allowed, path: str):
    if not isinstance(table, dict):
        raise SceneError(path, f"must be a table, got {type(table).__name__}")
    for key in table:
        if key not in allowed:
            raise SceneError(f"{path}.{clip(str(key))}" if path else clip(str(key)),
                             f"unknown field{did_you_mean(key, allowed)}; allowed here: "
                             f"{', '.join(sorted(allowed))}")


_PLAIN_NUMBERS = (float, int)


def number(value, path, *, positive=False, nonnegative=False):
    # numbers.Real: numpy's scalars too (a mapping of overrides built from arrays); TOML's
    # float and int are let through first, without the ABC's slower check
    if type(value) not in _PLAIN_NUMBERS and (isinstance(value, bool) or not isinstance(value, numbers.Real)):
        raise SceneError(path, f"must be a number, got {shown(value)}")
    try:
        value = float(value)
    except OverflowError:                  # an int beyond the float range
        raise SceneError(path, f"must be finite, got {shown(value)}") from None
    if not math.isfinite(value):
        raise SceneError(path, f"must be finite, got {value}")
    if positive and not value > 0:
        raise SceneError(path, f"must be positive, got {value}")
    if nonnegative and value < 0:
        raise SceneError(path, f"must not be negative, got {value}")
    return value


def in_range(value, path, bounds, unit, why):
    """A positive number within bounds (low, high), inclusive; `why` says where the
    range comes from."""
    value = number(value, path, positive=True)
    low, high = bounds
    if not low <= value <= high:
        raise SceneError(path, f"{value:g} {unit} is outside [{low:g}, {high:g}] {unit}: {why}")
    return value


def integer(value, path, *, minimum=1, maximum=None):
    # numbers.Integral: np.int64 too; TOML's int first, without the ABC's slower check
    if type(value) is not int and (isinstance(value, bool) or not isinstance(value, numbers.Integral)):
        raise SceneError(path, f"must be a whole number, got {shown(value)}")
    value = int(value)
    if value < minimum:
        raise SceneError(path, f"must be at least {minimum}, got {shown(value)}")
    if maximum is not None and value > maximum:
        raise SceneError(path, f"must be at most {maximum}, got {shown(value)}")
    return value


def mode_count(value, path):
    return integer(value, path, maximum=MAX_MODES)


def element_count(value, path):
    return integer(value, path, maximum=MAX_ELEMENTS)


def element_grid(value, path):
    """[nx, ny] elements of a generated plane-stress rectangle (along, across)."""
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise SceneError(path, f"a plane-stress body takes [nx, ny] (elements along and across), "
                         f"got {shown(value)}")
    nx, ny = (integer(v, f"{path}[{i}]") for i, v in enumerate(value))
    if nx * ny > MAX_ELEMENTS:
        raise SceneError(path, f"{nx} × {ny} elements is above {MAX_ELEMENTS}")
    return (nx, ny)


def length(value, path):
    """Body length (m)."""
    return in_range(value, path, LENGTH_RANGE, "m", "slender bodies from a micrometre "
                    "(MEMS) to 10 km; check the unit (metres)")


def radius(value, path):
    """Relative radius of curvature R of a Hertz contact (m)."""
    return in_range(value, path, RADIUS_RANGE, "m", "contact radii from an asperity "
                    "(1 µm) to 100 m; check the unit (metres)")


def youngs_modulus(value, path):
    """Young's modulus E (Pa)."""
    return in_range(value, path, MODULUS_RANGE, "Pa", "solids span ~1 kPa (soft gels) to "
                    "1.2e12 Pa (diamond); check the unit (pascals, e.g. steel 2.1e11)")


def hertz_constant(value, path):
    """Hertz constant K_h (N/m^1.5), over the range of (4/3)E*√R for E and R in range."""
    return in_range(value, path, STIFFNESS_RANGE, "N/m^1.5", "the range of "
                    "K_h = (4/3)E*√R for moduli of 1 kPa..10 TPa and radii of 1 µm..100 m")


def density(value, path):
    """Mass density ρ (kg/m³)."""
    return in_range(value, path, DENSITY_RANGE, "kg/m³", "from aerogels to four times "
                    "osmium's 22 600 kg/m³; check the unit (kg/m³)")


def mass(value, path):
    """Body mass (kg)."""
    return in_range(value, path, MASS_RANGE, "kg", "bodies from a microgram to a thousand "
                    "tonnes; check the unit (kilograms)")


def area(value, path):
    """Cross-section area A (m²)."""
    return in_range(value, path, AREA_RANGE, "m²", "sections from a 1 µm to a 10 m "
                    "square; check the unit (m²)")


def second_moment(value, path):
    """Second moment of area I of the section (m⁴)."""
    return in_range(value, path, SECOND_MOMENT_RANGE, "m⁴", "b⁴/12 of sections from "
                    "1 µm to 10 m square, with margin; check the unit (m⁴)")


def moment_of_inertia(value, path, *, allow_zero=False):
    """Moment of inertia (kg·m²); 0 (a point mass) where allow_zero."""
    if allow_zero and number(value, path, nonnegative=True) == 0.0:
        return 0.0
    return in_range(value, path, INERTIA_RANGE, "kg·m²", "masses of 1 µg..1000 t at radii "
                    "of gyration of up to 10 km; check the unit (kg·m²)")


def yield_pressure(value, path, modulus):
    """Thornton's limiting contact pressure p_y (Pa), given the effective modulus E* (Pa):
    p_y / E* within YIELD_RATIO_RANGE (exclusive of 1)."""
    p_y = number(value, path)
    if not p_y > 0:
        raise SceneError(path, f"must be a positive pressure (Pa), got {p_y}")
    low, high = YIELD_RATIO_RANGE
    if not p_y < high * modulus:
        raise SceneError(path, f"{p_y:g} Pa is not below the effective modulus E* = {modulus:g} Pa: "
                         "no solid yields there (the Hertz contact radius at yield would exceed "
                         "the sphere's radius)")
    if p_y < low * modulus:
        raise SceneError(path, f"{p_y:g} Pa is below {low:g} E* = {low * modulus:.3g} Pa: real solids "
                         "yield at p_y ≈ 1.6 σ_y ≥ 1e-4 E* (annealed lead or aluminium); "
                         "check the unit (pascals, e.g. steel ~1.6e9)")
    return p_y


def damping_ratio(value, path):
    """Modal damping ratio ζ: 0 ≤ ζ < 1."""
    value = number(value, path, nonnegative=True)
    if value >= 1.0:
        raise SceneError(path, f"must lie in [0, 1), got {value:g}: critically or over-damped "
                         "modal damping is not supported (the modal integrator handles "
                         "underdamped modes only)")
    return value


def speed(value, path, *, wave_speed=None, body=None):
    """Check a body's largest material-point speed (m/s): zero, or within SPEED_RANGE
    and at most QUASI_STATIC_FRACTION of the body's wave speed √(E/ρ) (m/s), where Hertz
    theory (quasi-static contact) holds. Returns the speed."""
    if value == 0.0:
        return value
    low, high = SPEED_RANGE
    if value < low:
        raise SceneError(path, f"a speed of {value:g} m/s is below {low:g} m/s: far too slow "
                         "for an impact (give 0 for a body at rest; check the unit, m/s)")
    if value > high:
        raise SceneError(path, f"a speed of {value:g} m/s is above {high:g} m/s: elastic "
                         "impacts with Hertz contact are quasi-static, far below the wave "
                         "speeds of solids (1-10 km/s); check the unit (m/s)")
    if wave_speed is not None and value > QUASI_STATIC_FRACTION * wave_speed:
        raise SceneError(path, f"a speed of {value:g} m/s is above {QUASI_STATIC_FRACTION:g} "
                         f"of the wave speed √(E/ρ) = {wave_speed:.4g} m/s of {body!r}: Hertz "
                         "contact is quasi-static only far below it")
    return value


def angular_speed(value, path):
    """Angular velocity (rad/s), |ω| ≤ ANGULAR_SPEED_MAX."""
    value = number(value, path)
    if abs(value) > ANGULAR_SPEED_MAX:
        raise SceneError(path, f"|{value:g}| rad/s is above {ANGULAR_SPEED_MAX:g} rad/s, "
                         "beyond any spinning machine (ultracentrifuges: ~1.5e4 rad/s); "
                         "check the unit (rad/s)")
    return value


def angle(value, path):
    """A body's initial frame angle θ (rad), |θ| ≤ ANGLE_MAX. Every orientation lies in
    [−π, π] and in [0, 2π]; beyond another turn a value is a unit slip (degrees: most angles
    in degrees exceed 4π), and a large |θ| would also loosen the round-off checks scaled
    by the coordinates (the overlap test at t = 0) and cost cos θ its digits."""
    value = number(value, path)
    if abs(value) > ANGLE_MAX:
        degrees = f" ({value:g}° is {math.radians(value):.4g} rad)" if abs(value) <= 360 else ""
        raise SceneError(path, f"|{value:g}| rad is beyond 4π = {ANGLE_MAX:.4g} rad: an orientation "
                         "needs no more than a turn (give θ in [-π, π] or [0, 2π]); check the "
                         f"unit: radians{degrees}")
    return value


def gravity(value, path):
    """Uniform gravity [gx, gy] (m/s²), |g| ≤ GRAVITY_MAX."""
    g = vector2(value, path)
    if math.hypot(*g) > GRAVITY_MAX:
        raise SceneError(path, f"|g| = {math.hypot(*g):g} m/s² is above {GRAVITY_MAX:g} m/s² "
                         "(1000 g); check the unit (m/s², Earth 9.81)")
    return g


def poisson(value, path):
    """Poisson's ratio of an isotropic solid: 0 ≤ ν < 0.5."""
    value = number(value, path, nonnegative=True)
    if value >= 0.5:
        raise SceneError(path, f"must lie in [0, 0.5) for an elastic solid, got {value}")
    return value


def shear_coefficient(value, path):
    """Timoshenko shear coefficient κ: 0 < κ ≤ 1 (Cowper: rectangle ≈ 0.85, circle ≈ 0.89)."""
    value = number(value, path, positive=True)
    if value > 1.0:
        raise SceneError(path, f"must lie in (0, 1], got {value:g}: shear coefficients of solid "
                         "sections are 0.83-0.89 (thin-walled ones lower)")
    return value


def vector2(value, path, *, unit=False):
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise SceneError(path, f"must be a list of two numbers [x, y], got {shown(value)}")
    x, y = (number(v, f"{path}[{i}]") for i, v in enumerate(value))
    if unit:
        norm = math.hypot(x, y)
        if norm == 0:
            raise SceneError(path, "must be a non-zero direction, e.g. [1, 0]")
        return (x / norm, y / norm)
    return (x, y)


def choice(value, path, options):
    if value not in options:
        raise SceneError(path, f"must be one of {', '.join(map(repr, options))}, got "
                         f"{shown(value)}{did_you_mean(value, options)}")
    return value


def string(value, path):
    if not isinstance(value, str):
        raise SceneError(path, f"must be a string, got {shown(value)}")
    return value


def held_coordinates(value, path):
    if not isinstance(value, (list, tuple)) or any(v not in ("x", "y", "theta") for v in value):
        raise SceneError(path, f'must be a list drawn from "x", "y", "theta", got {shown(value)}')
    return tuple(sorted(set(value), key=("x", "y", "theta").index))


def switch(value, path):
    if value == "auto" or isinstance(value, bool):
        return value
    raise SceneError(path, f'must be true, false or "auto", got {shown(value)}')
