"""Validators for scene fields: one small function per kind of value.

Each takes the raw TOML value and the dotted field path and returns a clean value or
raises SceneError naming the field and the fix.
"""

from __future__ import annotations

import difflib
import math

from fem_impact.errors import SceneError


def check_keys(table: dict, allowed, path: str):
    if not isinstance(table, dict):
        raise SceneError(path, f"must be a table, got {type(table).__name__}")
    for key in table:
        if key not in allowed:
            near = difflib.get_close_matches(key, list(allowed), n=1)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            raise SceneError(f"{path}.{key}" if path else key,
                             f"unknown field{hint} Allowed here: {', '.join(sorted(allowed))}")


def number(value, path, *, positive=False, nonnegative=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SceneError(path, f"must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise SceneError(path, f"must be finite, got {value}")
    if positive and not value > 0:
        raise SceneError(path, f"must be positive, got {value}")
    if nonnegative and value < 0:
        raise SceneError(path, f"must not be negative, got {value}")
    return value


def integer(value, path, *, minimum=1, maximum=None):
    if isinstance(value, bool) or not isinstance(value, int):
        raise SceneError(path, f"must be a whole number, got {value!r}")
    if value < minimum:
        raise SceneError(path, f"must be at least {minimum}, got {value}")
    if maximum is not None and value > maximum:
        raise SceneError(path, f"must be at most {maximum}, got {value}")
    return value


def poisson(value, path):
    """Poisson's ratio of an isotropic solid: 0 ≤ ν < 0.5."""
    value = number(value, path, nonnegative=True)
    if value >= 0.5:
        raise SceneError(path, f"must lie in [0, 0.5) for an elastic solid, got {value}")
    return value


def vector2(value, path, *, unit=False):
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise SceneError(path, f"must be a list of two numbers [x, y], got {value!r}")
    x, y = (number(v, f"{path}[{i}]") for i, v in enumerate(value))
    if unit:
        norm = math.hypot(x, y)
        if norm == 0:
            raise SceneError(path, "must be a non-zero direction, e.g. [1, 0]")
        return (x / norm, y / norm)
    return (x, y)


def choice(value, path, options):
    if value not in options:
        raise SceneError(path, f"must be one of {', '.join(map(repr, options))}, got {value!r}")
    return value


def string(value, path):
    if not isinstance(value, str):
        raise SceneError(path, f"must be a string, got {value!r}")
    return value


def held_coordinates(value, path):
    if not isinstance(value, (list, tuple)) or any(v not in ("x", "y", "theta") for v in value):
        raise SceneError(path, f'must be a list drawn from "x", "y", "theta", got {value!r}')
    return tuple(sorted(set(value), key=("x", "y", "theta").index))


def switch(value, path):
    if value == "auto" or isinstance(value, bool):
        return value
    raise SceneError(path, f'must be true, false or "auto", got {value!r}')
