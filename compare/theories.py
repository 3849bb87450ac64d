"""Where Euler–Bernoulli stops: e of a beam scene under EB and Timoshenko, against mode
count and slenderness (docs/timoshenko.md §5).

Slenderness is varied at a fixed Euler–Bernoulli model: the body keeps its mass, length,
E and I, and its area is scaled by 1/s² (density by s²), so r = √(I/A) becomes s·r₀ while
ρA and EI, and with them every EB quantity, stay the same. The EB e is then one number per
mode count, and the Timoshenko e must approach it as s → 0, the difference falling like
(r/L)² (the frequencies' own shear and rotary-inertia corrections).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from fem_impact import load_scene, simulate
from fem_impact.compare.convergence.runs import flexible_body

THEORIES = ("euler-bernoulli", "timoshenko")


@dataclass(frozen=True)
class TheoryRun:
    theory: str
    count: int
    scale: float              # s: r = s·r₀
    slenderness: float        # L/r
    e: float
    highest_frequency: float  # rad/s, of the last mode
    wall_time_s: float


def theory_overrides(scene, theory: str, count: int, scale: float = 1.0, rtol=None) -> dict:
    """--set overrides running `scene`'s flexible body under `theory` with `count` modes and
    its radius of gyration scaled by `scale` at fixed ρA and EI (module docstring)."""
    name = flexible_body(scene)
    body = scene.bodies[name]
    out = {f"bodies.{name}.theory": theory, f"bodies.{name}.modes.count": int(count),
           f"bodies.{name}.area": body.area / scale ** 2, f"bodies.{name}.mass": body.mass}
    if rtol is not None:
        out["solver.rtol"] = rtol
    return out


def theory_run(scene_name: str, theory: str, count: int, scale: float = 1.0, rtol=None,
               extra=None) -> TheoryRun:
    """One simulation of the study (the kernel as "auto" runs it: compiled where the process
    enabled it, as the report does)."""
    base = load_scene(scene_name)
    overrides = {**theory_overrides(base, theory, count, scale, rtol), **(extra or {})}
    scene = load_scene(scene_name, overrides)
    body = scene.bodies[flexible_body(scene)]
    start = time.perf_counter()
    result = simulate(scene)
    wall = time.perf_counter() - start
    omega = result.to_dict()["modes"][body.name][0]["frequencies_rad_s"][-1]
    return TheoryRun(theory, int(count), float(scale), body.length / body.radius_of_gyration,
                     float(result.e), float(omega), wall)


def theory_study(scene_name: str = "transverse-free", counts=(10, 20, 30), scales=(1.0,),
                 theories=THEORIES, rtol=None) -> list:
    """TheoryRun for every theory × count × scale (EB once per count: it does not depend
    on the scale)."""
    runs = []
    for count in counts:
        for theory in theories:
            for scale in (scales if theory != "euler-bernoulli" else scales[:1]):
                runs.append(theory_run(scene_name, theory, count, scale, rtol))
    return runs


def richardson_inverse_n(n1: int, e1: float, n2: int, e2: float) -> float:
    """e∞ from e(n) ≈ e∞ − C/n at two mode counts: the Timoshenko pendulum's e converges
    like 1/n (its shear-dominated modes add point compliance φ(L1)²/ω² ∝ 1/n²)."""
    return (n2 * e2 - n1 * e1) / (n2 - n1)


def converged_e(scene_name: str, theory: str, scale: float = 1.0, counts=(160, 320),
                rtol=1e-8) -> dict:
    """e extrapolated in the mode count: EB (converges like n⁻³ or faster) takes the larger
    count as is; Timoshenko is Richardson-extrapolated in 1/n over the two `counts`. Returns
    {'e', 'e_by_count', 'wall_time_s' (the sum), 'slenderness'}."""
    runs = [theory_run(scene_name, theory, n, scale, rtol) for n in counts]
    e = runs[-1].e if theory == "euler-bernoulli" else richardson_inverse_n(
        runs[-2].count, runs[-2].e, runs[-1].count, runs[-1].e)
    return {"e": e, "e_by_count": {r.count: r.e for r in runs},
            "wall_time_s": sum(r.wall_time_s for r in runs), "slenderness": runs[0].slenderness}


def eb_limit_exponent(runs) -> float:
    """Slope of log|e_T − e_EB| against log(r/L) over the scales of the largest count."""
    count = max(r.count for r in runs)
    eb = next(r.e for r in runs if r.theory == "euler-bernoulli" and r.count == count)
    timo = sorted((r for r in runs if r.theory == "timoshenko" and r.count == count),
                  key=lambda r: r.scale)
    x = np.log([1.0 / r.slenderness for r in timo])
    y = np.log([abs(r.e - eb) for r in timo])
    return float(np.polyfit(x, y, 1)[0])


def format_study(runs) -> str:
    """A text table: theory, modes, L/r, e, e − e_EB (same count), top frequency, wall time."""
    eb = {r.count: r.e for r in runs if r.theory == "euler-bernoulli"}
    lines = [f"{'theory':<16} {'modes':>5} {'L/r':>8} {'e':>12} {'e - e_EB':>11} "
             f"{'omega_n (rad/s)':>15} {'wall (s)':>8}"]
    for r in runs:
        diff = r.e - eb[r.count] if r.count in eb else float("nan")
        lines.append(f"{r.theory:<16} {r.count:>5} {r.slenderness:>8.1f} {r.e:>12.8f} "
                     f"{diff:>11.2e} {r.highest_frequency:>15.4g} {r.wall_time_s:>8.2f}")
    return "\n".join(lines)
