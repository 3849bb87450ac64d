"""The points of a sweep: a full grid over `--vary` lists, or a Latin-hypercube sample.

    PATH=V1,V2,...           values in TOML, as for --set ([1.0, 0.0] for a vector)
    PATH=linspace(a,b,n)     numpy.linspace
    PATH=logspace(a,b,n)     numpy.logspace: 10**a ... 10**b
    PATH=geomspace(a,b,n)    numpy.geomspace: a ... b, evenly spaced in log
    PATH=a:b                 a range, for --sample N (Latin hypercube, scipy.stats.qmc)

A point is a tuple of values, one per varied path; a grid lists them in the order of
itertools.product (the first path varies slowest).
"""

from __future__ import annotations

import itertools
import math
import numbers
import re
import sys
from dataclasses import dataclass

from fem_impact.errors import SceneError
from fem_impact.sweeps.text import cell

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

SPACINGS = ("linspace", "logspace", "geomspace")
_SPACING = re.compile(r"^\s*(linspace|logspace|geomspace)\s*\((.*)\)\s*$")
MAX_POINTS = 10_000_000
MAX_SEED = 2 ** 63 - 1          # sweep.toml stores the seed, and TOML integers are 64-bit
FORMS = ("V1,V2,... (TOML values, as for --set), linspace(a,b,n), logspace(a,b,n) "
         "or geomspace(a,b,n)")


@dataclass(frozen=True)
class Plan:
    """What a sweep computes: `points[i][j]` is the value of `paths[j]` at point i.

    kind is "grid" or "sample"; `values` holds each path's grid values (grid) or its
    (low, high) range (sample); `spacing` says how each was given ("list", "linspace",
    "logspace", "geomspace", "range"), which the plot uses for its axis scale."""
    kind: str
    paths: tuple
    values: tuple
    spacing: tuple
    points: tuple
    n: int | None = None
    seed: int | None = None


def toml_value(raw: str):
    """A value as `--set` reads it: TOML, else the text itself (a bare string)."""
    try:
        return tomllib.loads(f"v = {raw.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        return raw.strip()


def _number(raw: str, field: str, what: str):
    value = toml_value(raw)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SceneError(field, f"{what} must be a finite number, got {raw.strip()!r}")
    return value


def spaced(kind: str, arguments: str, field: str, limit: int = MAX_POINTS) -> tuple[list, str]:
    """linspace/logspace/geomspace(a, b, n) -> (values, kind); whole numbers stay whole
    when a and b are (linspace(10, 60, 6) gives mode counts). n above `limit` (the points
    the grid has left) is refused from the count, before any value is built."""
    import numpy as np
    parts = arguments.split(",")
    if len(parts) != 3:
        raise SceneError(field, f"{kind} takes three arguments (a, b, n), got {kind}({arguments})")
    a, b = (_number(p, field, f"{kind}'s bound") for p in parts[:2])
    n = toml_value(parts[2])
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise SceneError(field, f"{kind}'s n must be a whole number ≥ 1, got {parts[2].strip()!r}")
    if n > limit:
        raise SceneError(field, f"{kind}'s n = {n} would make the grid more than {MAX_POINTS} "
                         "points; give a smaller n or vary fewer values")
    if kind == "geomspace" and (a == 0 or b == 0 or (a < 0) != (b < 0)):
        raise SceneError(field, f"geomspace needs bounds of one sign, not zero; got {a}, {b}")
    with np.errstate(over="ignore", invalid="ignore"):    # refused below, not warned about
        values = [float(v) for v in getattr(np, kind)(a, b, n)]
    if not all(math.isfinite(v) for v in values):
        exponents = " (logspace's a and b are powers of 10)" if kind == "logspace" else ""
        raise SceneError(field, f"{kind}({arguments}) gives values beyond the largest float, "
                         f"about 1.8e308{exponents}; give smaller bounds")
    if kind == "linspace" and all(isinstance(v, int) for v in (a, b)) \
            and all(v.is_integer() for v in values):
        values = [int(v) for v in values]
    return values, kind


def value_list(spec: str, field: str, limit: int = MAX_POINTS) -> tuple[list, str]:
    """The values of one `--vary PATH=SPEC` of a grid, and how they were given; a spacing
    of more than `limit` values is refused before it is built."""
    match = _SPACING.match(spec)
    if match:
        return spaced(match.group(1), match.group(2), field, limit)
    if _range(spec) is not None:
        raise SceneError(field, f"{spec!r} is a range: ranges a:b need --sample N "
                         "(a Latin-hypercube sample); for a grid give a list or linspace(a,b,n)")
    try:
        values = tomllib.loads(f"v = [{spec}]")["v"]
    except tomllib.TOMLDecodeError:
        values = _bare_values(spec, field)
    if not values:
        raise SceneError(field, "give at least one value, e.g. PATH=1.0,2.0 or PATH=linspace(1,2,5)")
    return values, "list"


def _bare_values(spec: str, field: str) -> list:
    """The values of a list that is not TOML, each read as --set reads it (DOP853,RK45 are
    bare strings). A bracket means a misspelt function (linspce(1,5,4) would split into
    'linspce(1', '5', '4)'), and an empty value a stray comma: both are refused, as
    every point would otherwise be stored as an error."""
    parts = spec.split(",")
    if "(" in spec or ")" in spec:
        raise SceneError(field, f"{spec!r} is neither a list of values nor a spacing: give "
                         f"{FORMS}")
    if any(not part.strip() for part in parts):
        raise SceneError(field, f"{spec!r} has an empty value between commas: give {FORMS}")
    return [toml_value(part) for part in parts]


def _range(spec: str):
    parts = spec.split(":")
    if len(parts) != 2:
        return None
    try:
        return tuple(tomllib.loads(f"v = {p.strip()}")["v"] for p in parts)
    except tomllib.TOMLDecodeError:
        return None


def value_range(given, field: str) -> tuple:
    """(low, high) of one `--vary PATH=a:b` (or a pair in Python) of a sample."""
    bounds = _range(given) if isinstance(given, str) else _plain(given)
    if not isinstance(bounds, (list, tuple)) or len(bounds) != 2 or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in bounds):
        raise SceneError(field, f"--sample needs a range PATH=a:b of two numbers, got {given!r}")
    if not bounds[0] < bounds[1]:
        raise SceneError(field, f"the range {given!r} must go from low to high (a < b)")
    return tuple(bounds)


def split_assignment(assignment: str, option: str = "--vary") -> tuple[str, str]:
    if "=" not in assignment:
        raise SceneError(option, f"expected PATH=VALUES, got {assignment!r}")
    path, spec = (s.strip() for s in assignment.split("=", 1))
    if not path:
        raise SceneError(option, f"no path before '=' in {assignment!r}")
    return path, spec


def _check_paths(paths):
    if not paths:
        raise SceneError("--vary", "give at least one --vary PATH=VALUES")
    for path in paths:
        if paths.count(path) > 1:
            raise SceneError(f"--vary {path}", "is given twice; give all its values in one --vary")


def _plain(value):
    """numpy scalars and arrays as Python numbers and lists (they go into TOML and CSV)."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def _listed(given, field) -> list:
    if isinstance(given, (str, bytes, dict)) or not hasattr(given, "__iter__"):
        raise SceneError(field, f"give a list of values (or a SPEC string), got {given!r}")
    values = [_plain(v) for v in given]
    if not values:
        raise SceneError(field, "has no values")
    return values


def grid_plan(vary: dict) -> Plan:
    """A full grid over `vary` {path: list of values, or a SPEC string}."""
    paths = tuple(vary)
    _check_paths(list(paths))
    values, spacing = [], []
    for path, given in vary.items():
        field = f"--vary {path}"
        limit = MAX_POINTS // math.prod(len(v) for v in values)      # points left for this path
        vals, how = value_list(given, field, limit) if isinstance(given, str) else (_listed(given, field), "list")
        texts = [cell(v) for v in vals]          # results.csv tells points apart by these
        if len(set(texts)) < len(texts):
            twice = next(t for t in texts if texts.count(t) > 1)
            raise SceneError(field, f"the value {twice} is given twice")
        values.append(tuple(vals))
        spacing.append(how)
    count = math.prod(len(v) for v in values)
    if count > MAX_POINTS:
        raise SceneError("--vary", f"{count} points is more than {MAX_POINTS}; vary fewer values")
    return Plan("grid", paths, tuple(values), tuple(spacing),
                tuple(itertools.product(*values)))


def sample_plan(ranges: dict, n: int, seed: int) -> Plan:
    """n points of a Latin-hypercube sample over `ranges` {path: (low, high) or "a:b"}:
    each range is cut into n equal strata and every stratum holds exactly one point.
    Whole-number bounds give whole-number values (rounded), e.g. a mode count."""
    import numpy as np
    from scipy.stats import qmc
    paths = tuple(ranges)
    _check_paths(list(paths))
    if isinstance(n, bool) or not isinstance(n, numbers.Integral) or not 1 <= n <= MAX_POINTS:
        raise SceneError("--sample", f"must be a whole number from 1 to {MAX_POINTS}, got {n!r}")
    n = int(n)
    seed = _seed(seed)
    bounds = []
    for path, given in ranges.items():
        bounds.append(value_range(given, f"--vary {path}"))
    try:
        engine = qmc.LatinHypercube(len(paths), rng=seed)
    except TypeError:                      # SciPy < 1.15 names it seed
        engine = qmc.LatinHypercube(len(paths), seed=seed)
    unit = engine.random(n)
    scaled = qmc.scale(unit, [b[0] for b in bounds], [b[1] for b in bounds])
    columns = []
    for j, (low, high) in enumerate(bounds):
        whole = isinstance(low, int) and isinstance(high, int)
        columns.append([int(v) for v in np.rint(scaled[:, j])] if whole
                       else [float(v) for v in scaled[:, j]])
    return Plan("sample", paths, tuple(bounds), ("range",) * len(paths),
                distinct(zip(*columns)), n=n, seed=seed)


def _seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or not 0 <= seed <= MAX_SEED:
        raise SceneError("--seed", f"must be a whole number from 0 to {MAX_SEED}, got {seed!r}")
    return int(seed)


def distinct(points) -> tuple:
    """The points without repeats, in their order: whole numbers rounded from a sample can
    coincide, and results.csv holds a point once (a sample may so have fewer than n)."""
    first = {}
    for point in points:
        first.setdefault(tuple(cell(v) for v in point), tuple(point))
    return tuple(first.values())


def plan_from_options(vary: list[str], sample: int | None = None, seed: int = 0) -> Plan:
    """The plan of the CLI's repeated `--vary PATH=SPEC` (and `--sample N --seed S`)."""
    specs = [split_assignment(a) for a in vary]
    _check_paths([p for p, _ in specs])
    table = dict(specs)
    return grid_plan(table) if sample is None else sample_plan(table, sample, seed)
