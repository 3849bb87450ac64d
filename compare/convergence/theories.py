"""e under each body theory against mode count and slenderness (docs/plane-stress.md).

The same scene runs under the 1D theory of its family and under plane stress
(`bodies.B.theory`); slenderness is changed by scaling the body's depth h by `scale`
(length, area and mass kept): plane stress gets `height = scale·h₀`, a beam
`second_moment_of_area = scale²·I₀` (the rectangle's I = A h²/12), a bar nothing (its
theory has no depth). h₀ is the body's `height`, else √(12 I/A) of a beam, else the
diameter 2√(A/π) of a bar's round section (the paper's rod: 2 cm).
"""

from __future__ import annotations

import math

from fem_impact import load_scene
from fem_impact.compare.convergence.runs import flexible_body, run_scene

THEORIES_HERE = ("1d", "plane-stress")    # "1d": the family's own (bar or Euler–Bernoulli)


def reference_depth(body) -> float:
    """h₀ (m) of a flexible body (module docstring)."""
    if body.height is not None:
        return body.height
    if body.second_moment_of_area is not None:
        return math.sqrt(12.0 * body.second_moment_of_area / body.area)
    return 2.0 * math.sqrt(body.area / math.pi)


def theory_overrides(scene, theory: str, scale: float = 1.0, count: int | None = None) -> list:
    """`--set` overrides running `scene` (a name or path) under `theory` at depth scale·h₀."""
    resolved = load_scene(scene)
    name = flexible_body(resolved)
    body = resolved.bodies[name]
    out = []
    if theory == "plane-stress":
        out += [f'bodies.{name}.theory="plane-stress"',
                f"bodies.{name}.height={scale * reference_depth(body)!r}"]
    elif theory != "1d":
        raise ValueError(f"theory must be one of {', '.join(THEORIES_HERE)}, got {theory!r}")
    if body.second_moment_of_area is not None and scale != 1.0:
        out.append(f"bodies.{name}.second_moment_of_area={scale**2 * body.second_moment_of_area!r}")
    if count is not None:
        out.append(f"bodies.{name}.modes.count={int(count)}")
    return out


def theory_study(scene, counts, scales=(1.0,), theories=THEORIES_HERE, rtol=1e-8, cache=None,
                 plane_extra=()) -> list:
    """Rows {theory, scale, slenderness L/h, count, e, wall_time_s} of every combination;
    `plane_extra`: more overrides for the plane-stress runs (e.g. symmetric modes)."""
    resolved = load_scene(scene)
    body = resolved.bodies[flexible_body(resolved)]
    rows = []
    for theory in theories:
        for scale in scales:
            for count in counts:
                extra = list(plane_extra) if theory == "plane-stress" else []
                run = run_scene(scene, theory_overrides(scene, theory, scale, count)
                                + [f"solver.rtol={rtol!r}"] + extra, cache)
                rows.append({"theory": theory, "scale": scale,
                             "slenderness": body.length / (scale * reference_depth(body)),
                             "count": count, "e": run.e, "wall_time_s": run.wall_time_s})
    return rows
