"""`fem-impact modes`: FE mode sets against the analytic families, as a table or JSON.

    fem-impact modes FAMILY [--count N] [--length L] [--elements N] [--element P2]
                            [--mesh FILE] [--mass consistent|blended] [--json]
    fem-impact modes SCENE  [...]     # every flexible body of a built-in scene or .toml file
    fem-impact modes timoshenko-cantilever [--slenderness 30] [--poisson 0.3]
                            [--section rectangle|circle] [--shear-coefficient K] [...]

Registered through the entry-point group "fem_impact.commands" (`register`).
Bad input: a message on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import sys

from fem_impact import builtin_scenes
from fem_impact.scene.fields import did_you_mean
from fem_impact.modal import MASS_MATRICES
from fem_impact.modal.modeset import ALL_FAMILIES as FAMILIES

DEFAULT_SLENDERNESS = 30.0


def register(subparsers) -> argparse.ArgumentParser:
    """Add the `modes` subcommand to the fem-impact CLI's subparsers."""
    parser = subparsers.add_parser(
        "modes", help="cross-validate FE mode sets against the analytic families",
        description="Frequencies, MAC and shape errors of FE modes against the analytic "
                    "family, and fitted convergence rates of the frequencies. A line under "
                    "the table says what each column is (value, slope, curv: the largest "
                    "error of the shape φ, of φ' and of φ'', relative to the analytic one's).")
    parser.add_argument("target", metavar="FAMILY|SCENE",
                        help=f"a mode family ({', '.join(FAMILIES)}), a built-in scene "
                             "(see `fem-impact scenes`) or a .toml scene file")
    parser.add_argument("--count", type=int, default=None,
                        help="number of elastic modes (default 30, or the scene's)")
    parser.add_argument("--length", type=float, default=None,
                        help="body length in m (default 1, or the scene's)")
    parser.add_argument("--elements", type=int, default=None,
                        help="uniform mesh with this many elements (default: enough for "
                             "the mode count)")
    parser.add_argument("--element", default=None,
                        help="P1, P2, ... for bars (default P2); hermite for beams")
    parser.add_argument("--mesh", default=None,
                        help="a 1D line mesh file, or a name under meshes/")
    parser.add_argument("--mass", default=None, choices=MASS_MATRICES,
                        help="FE mass matrix (default consistent, or the scene's); blended "
                             "is the higher-order one")
    parser.add_argument("--slenderness", type=float, default=None,
                        help="Timoshenko families: L/r, r = √(I/A) the radius of gyration "
                             f"(default {DEFAULT_SLENDERNESS:g}, or the scene's)")
    parser.add_argument("--poisson", type=float, default=None,
                        help="Timoshenko families: Poisson's ratio, G = E/(2(1+ν)) (default 0.3)")
    parser.add_argument("--section", default=None, choices=("rectangle", "circle"),
                        help="Timoshenko families: the section of the default shear "
                             "coefficient (default rectangle)")
    parser.add_argument("--shear-coefficient", type=float, default=None,
                        help="Timoshenko families: κ (default Cowper's for the section)")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.set_defaults(handler=run_modes)
    return parser


def scene_mode_specs(scene_name: str) -> list[dict]:
    """Mode requests of every flexible body of a scene: family, count, length (+ FE options).

    Raises ValueError (naming the scene) when the scene cannot be loaded.
    """
    from fem_impact import SceneError, load_scene
    try:
        scene = load_scene(scene_name)
    except SceneError as exc:
        raise ValueError(f"scene {scene_name!r}: {exc}") from exc
    bodies = getattr(scene, "bodies", None)
    if bodies is None:
        raise ValueError(f"scene {scene_name!r} has no bodies attribute")
    items = bodies.items() if hasattr(bodies, "items") else ((getattr(b, "name", str(i)), b)
                                                              for i, b in enumerate(bodies))
    specs = []
    for name, body in items:
        if getattr(body, "modes", None) is None:
            continue                                   # a rigid body
        for key in ("modes", "axial_modes"):
            spec = getattr(body, key, None)
            if spec is None:
                continue
            try:
                specs.append({"body": name, "path": f"bodies.{name}.{key}",
                              **_theory_fields(body, spec),
                              "count": int(spec.count),
                              "length": float(body.length),
                              "element": getattr(spec, "element", None),
                              "elements": getattr(spec, "elements", None),
                              "mesh": getattr(spec, "mesh", None),
                              "mass": getattr(spec, "mass", None)})
            except AttributeError as exc:
                raise ValueError(f"scene {scene_name!r}, body {name!r}: expected "
                                 f"body.{key}.family, .count and body.length ({exc})") from exc
    if not specs:
        raise ValueError(f"scene {scene_name!r} has no flexible body with modes")
    return specs


def _theory_fields(body, spec) -> dict:
    """family (the Timoshenko one under theory = "timoshenko"), and r, E/(κG) for it."""
    from fem_impact.scene.theories import theory_family
    theory = getattr(body, "theory", "euler-bernoulli")
    family = spec.family if spec.family.startswith("bar") else theory_family(spec.family, theory)
    if not family.startswith("timoshenko"):
        return {"family": family}
    return {"family": family, "radius_of_gyration": body.radius_of_gyration,
            "shear_ratio": body.shear_ratio}


def _timoshenko_options(args, spec):
    """r and E/(κG) of a Timoshenko request from the options (or the scene body's)."""
    from fem_impact.scene import fields
    from fem_impact.modal.timoshenko import shear_coefficient
    for name in ("element", "mesh", "mass"):
        if getattr(args, name) is not None:
            raise ValueError(f"--{name} does not apply to Timoshenko families (P4/P3 on a "
                             "uniform mesh; give --elements)")
    given = (args.slenderness, args.poisson, args.section, args.shear_coefficient)
    if "shear_ratio" in spec and all(v is None for v in given):
        return spec
    nu = fields.poisson(0.3 if args.poisson is None else args.poisson, "--poisson")
    kappa = (shear_coefficient(args.section or "rectangle", nu) if args.shear_coefficient is None
             else fields.shear_coefficient(args.shear_coefficient, "--shear-coefficient"))
    slender = DEFAULT_SLENDERNESS if args.slenderness is None else args.slenderness
    if not 1.0 <= slender <= 1e4:
        raise ValueError(f"--slenderness must lie in [1, 1e4], got {slender:g}")
    return {**spec, "radius_of_gyration": spec["length"] / slender,
            "shear_ratio": 2.0 * (1.0 + nu) / kappa}


def _no_timoshenko_options(args, family):
    for option in ("slenderness", "poisson", "section", "shear_coefficient"):
        if getattr(args, option) is not None:
            raise ValueError(f"--{option.replace('_', '-')} applies to Timoshenko families only "
                             f"({family!r} is not one)")


def _check_limits(args):
    """--count, --length and --elements within the limits a scene has (fem_impact.scene.fields),
    with the same messages; SceneError (a ValueError) naming the option otherwise."""
    from fem_impact.scene import fields
    if args.count is not None:
        fields.mode_count(args.count, "--count")
    if args.length is not None:
        fields.length(args.length, "--length")
    if args.elements is not None:
        fields.element_count(args.elements, "--elements")


def _requests(args) -> list[dict]:
    _check_limits(args)
    options = {"element": args.element, "elements": args.elements, "mesh": args.mesh,
               "mass": args.mass}
    if args.target in FAMILIES:
        return [{"path": args.target, "family": args.target,
                 "count": 30 if args.count is None else args.count,
                 "length": 1.0 if args.length is None else args.length, **options}]
    if args.target in builtin_scenes() or args.target.endswith(".toml"):
        specs = scene_mode_specs(args.target)
        for spec in specs:
            spec.update({k: v for k, v in options.items() if v is not None})
            if args.count is not None:
                spec["count"] = args.count
            if args.length is not None:
                spec["length"] = args.length
        return specs
    hint = did_you_mean(args.target, list(FAMILIES) + list(builtin_scenes()))
    raise ValueError(f"unknown family or scene {args.target!r}{hint}: use a family "
                     f"({', '.join(FAMILIES)}), a built-in scene ({', '.join(builtin_scenes())}) "
                     "or a .toml scene file")


def run_modes(args) -> int:
    """Handler of `fem-impact modes`: prints the report(s); 0 on success, 2 on bad input."""
    from fem_impact.compare.crossval import family_report, format_report
    from fem_impact.compare.crossval_timoshenko import timoshenko_report

    try:
        reports = []
        for spec in _requests(args):
            try:
                if spec["family"].startswith("timoshenko"):
                    spec = _timoshenko_options(args, spec)
                    report = timoshenko_report(spec["family"], spec["count"], spec["length"],
                                               spec["radius_of_gyration"], spec["shear_ratio"],
                                               spec["elements"])
                else:
                    _no_timoshenko_options(args, spec["family"])
                    report = family_report(spec["family"], spec["count"], spec["length"],
                                           spec["element"], spec["elements"], spec["mesh"],
                                           mass=spec["mass"])
            except ValueError as exc:
                raise ValueError(f"{spec['path']}: {exc}") from exc
            reports.append({"path": spec["path"], **report})
    except ValueError as exc:
        print(f"fem-impact modes: error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(reports[0] if len(reports) == 1 else reports, indent=2))
    else:
        print("\n\n".join(f"[{r['path']}]\n{format_report(r)}" for r in reports))
    return 0
