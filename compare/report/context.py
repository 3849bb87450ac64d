"""The report's context sections: the scenes' parameters (values with units) and the
software, timings and notes of the run."""

from __future__ import annotations

import dataclasses
import platform
from importlib.metadata import PackageNotFoundError, version

from fem_impact.compare.convergence.study import COUNT_RATIO
from fem_impact.compare.report.document import Section
from fem_impact.compare.report.format import Code, Heading, Paragraph, Table
from fem_impact.modal.fe import ELEMENTS_PER_MODE, MIN_ELEMENTS

PACKAGES = ("numpy", "scipy", "scikit-fem", "meshio", "matplotlib", "jinja2", "pyvista",
            "vtk", "fem-impact")
# SI unit of each scene field, by its last name (docs/scenes.md, "Field reference").
UNITS = {"mass": "kg", "moment_of_inertia": "kg·m²", "position": "m", "angle": "rad",
         "velocity": "m/s", "angular_velocity": "rad/s", "length": "m", "area": "m²",
         "density": "kg/m³", "youngs_modulus": "Pa", "second_moment_of_area": "m⁴",
         "stiffness": "N/m^1.5", "ground_point": "m", "gravity": "m/s²", "time_limit": "s",
         "max_step": "s"}
SKIPPED = {"name", "description", "source"}


def versions() -> dict:
    out = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = "not installed"
    return out


def _flatten(prefix, value, out):
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        value = {f.name: getattr(value, f.name) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        for k, v in value.items():
            if k not in SKIPPED:
                _flatten(f"{prefix}.{k}" if prefix else str(k), v, out)
    else:
        out[prefix] = value


def _scalar(value) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):                  # inputs: ten significant digits
        if value == 0 or 1e-3 <= abs(value) < 1e5:
            return f"{value:.10g}"
        mantissa, _, exponent = f"{value:.9e}".partition("e")
        return f"{mantissa.rstrip('0').rstrip('.')}e{int(exponent)}"
    return str(value)


def value_text(value, unit: str = "") -> str:
    """A parameter as a reader writes it: `2 m/s`, `[2, 0] m/s`, `y, theta`, `—`."""
    if value is None:
        return "—"
    if isinstance(value, (tuple, list)):
        if all(isinstance(v, str) for v in value):
            return ", ".join(value) if value else "none"
        text = "[" + ", ".join(_scalar(v) for v in value) + "]"
    elif isinstance(value, dict):
        return "; ".join(f"{k} {value_text(v)}" for k, v in value.items())
    else:
        text = _scalar(value)
    return f"{text} {unit}" if unit else text


def parameters_section(data) -> Section:
    flat = []
    for sd in data.scenes:
        d = {}
        _flatten("", {"bodies": sd.scene.bodies, "contacts": sd.scene.contacts,
                      "gravity": sd.scene.gravity, "effects": sd.scene.effects,
                      "solver": sd.scene.solver}, d)
        flat.append(d)
    keys = sorted(set().union(*flat)) if flat else []
    unit = lambda key: UNITS.get(key.rsplit(".", 1)[-1], "")
    rows = tuple((k, *[value_text(d[k], unit(k)) if k in d else "—" for d in flat])
                 for k in keys)
    s = data.settings
    settings = tuple((k.replace("_", " "), value_text(v)) for k, v in s.to_dict().items())
    return Section("parameters", "Parameters", (
        Table(("field", *[sd.scene.name for sd in data.scenes]), rows,
              "scene fields as validated (SI units)"),
        Table(("setting", "value"), settings,
              "report sizes (" + ("--quick" if s.quick else "full") + ")"),
        Paragraph(f"Mode counts: n = round(n_max / r^k) ≥ n_min with r = {COUNT_RATIO:.6g}, "
                  "n_max = analytic n max (analytic modes) or fe n max (FE modes); FE modes "
                  f"on uniform meshes of max({MIN_ELEMENTS}, k·n) elements, k = "
                  f"{ELEMENTS_PER_MODE} for every element type, unless the scene fixes the mesh. "
                  f"Simulations ran on {data.jobs} process(es) in parallel; wall times are "
                  "measured under that load.")))


def software_section(data, wall) -> Section:
    timing = tuple(data.timings.items()) + (("report total", wall),)
    cache = tuple((k, v["reused"], v["computed"]) for k, v in data.cache_stats.items())
    blocks = [Table(("software", "version"), tuple(versions().items())),
              Table(("phase", "wall time (s)"), timing),
              Table(("cached item", "reused", "computed"), cache,
                    "what this run took from the cache and what it computed"),
              Code(data.command)]
    if data.notes:
        blocks += [Heading("Notes", anchor="notes")] + [Paragraph(n) for n in data.notes]
    return Section("software", "Software, timings, notes", tuple(blocks))
