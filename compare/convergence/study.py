"""Convergence of e in the mode count n (analytic or FE modes) and in the FE mesh size.

    study = convergence_study("axial-free", mode_counts(200))     # e(n), n = 1 … 200
    study.extrapolation.e_inf, .error_estimate, .rate              # e∞ ± err, |e − e∞| ∝ n^−p
    mesh = mesh_study("axial-rigid", 30, (30, 60, 120, 240))       # FE modes, e against h

Every run is a `fem_impact.simulate` of the scene with `bodies.B.modes.count = n` (and
`source = "fe"` for FE modes), B the scene's flexible body. Runs are keyed by a hash of
the whole validated scene, so a `RunCache` (JSON) returns a run only for the identical
scene; any change of the scene or of an override reruns it.

Error estimate of e∞ (`fem_impact.compare.convergence.fit.extrapolate`): the larger change of e∞
between the three-point fit on the last three counts and (a) the same fit without the
last count, (b) a least-squares fit on the last four; plus `noise`: the integration error
of one run, measured as |e(rtol) − e(rtol/100)| at the third-from-last count, and half
the spread of e read at the step states after the last separation (largest of the last
three runs; ω_RB = H/I(q) follows I(q) with the vibration).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from fem_impact.compare.convergence.fit import Extrapolation, extrapolate, fitted_slope
from fem_impact.compare.convergence.runs import ModeRun, RunCache, flexible_body, prefetch, run_scene
from fem_impact import load_scene
from fem_impact.errors import SceneError

__all__ = ["ConvergenceStudy", "MeshStudy", "ModeRun", "RunCache", "attachment_agreement",
           "convergence_study", "flexible_body", "mesh_study", "mesh_tasks", "mode_counts",
           "prefetch", "study_tasks"]

NOISE_RTOL_FACTOR = 100.0
COUNT_RATIO = math.sqrt(2.0)     # ratio of successive mode counts


def mode_counts(n_max: int, n_min: int = 1, ratio: float = COUNT_RATIO) -> tuple:
    """Roughly geometric counts ending exactly at n_max: round(n_max / ratio^k) ≥ n_min."""
    if int(n_max) < max(int(n_min), 1) or ratio <= 1.0:
        raise ValueError(f"need n_max >= n_min >= 1 and ratio > 1, got n_max={n_max}, "
                         f"n_min={n_min}, ratio={ratio}")
    counts, k = set(), 0
    while True:
        n = int(round(n_max / ratio ** k))
        if n < n_min:
            break
        counts.add(n)
        k += 1
    return tuple(sorted(counts))


@dataclass(frozen=True)
class ConvergenceStudy:
    """e(n) of one scene for a sequence of mode counts, extrapolated to n → ∞.

    noise = rtol_noise + reading_spread / 2 + kinematic, included in
    extrapolation.error_estimate: rtol_noise = |e(rtol) − e(rtol/100)| at noise_count
    (integration error of one run); reading_spread = the largest `ModeRun.e_spread` of the
    last three runs (how much e depends on the instant after separation it is read);
    kinematic = δ², δ the largest frame drift of the last three runs (the rigid rotation the
    modal coordinates store: the linear modal field misses its O(δ²) foreshortening, an
    error of the model that no mode count removes). truncated: why the sequence stopped
    early, if it did.
    """
    scene: str
    body: str
    family: str
    source: str
    element: str | None
    overrides: tuple
    runs: tuple
    extrapolation: Extrapolation
    noise: float
    noise_count: int | None
    rtol_noise: float = 0.0
    reading_spread: float = 0.0
    kinematic: float = 0.0
    truncated: str = ""
    parameters: dict = field(default_factory=dict)

    @property
    def counts(self) -> np.ndarray:
        return np.array([r.count for r in self.runs])

    @property
    def e(self) -> np.ndarray:
        return np.array([r.e for r in self.runs])

    @property
    def wall_time_s(self) -> float:
        return float(sum(r.wall_time_s for r in self.runs))

    @property
    def label(self) -> str:
        return f"{self.scene} ({self.source} {self.family})"

    def to_dict(self) -> dict:
        d = asdict(self)
        d["runs"] = [r.to_dict() for r in self.runs]
        d["extrapolation"] = self.extrapolation.to_dict()
        d["overrides"] = list(self.overrides)
        d["wall_time_s"] = self.wall_time_s
        return d


def _mode_overrides(body, source, element=None, elements=None):
    out = [f'bodies.{body}.modes.source="{source}"']
    if element:
        out.append(f'bodies.{body}.modes.element="{element}"')
    if elements:
        out.append(f"bodies.{body}.modes.elements={int(elements)}")
    return out


def _progress(progress, total, label):
    if progress is True:
        from fem_impact.compare.convergence.runs import ProgressBar
        return ProgressBar(total, label)
    return progress(total, label) if callable(progress) else None


def _study_plan(scene, counts, n_max, source, element, overrides):
    if source not in ("analytic", "fe"):
        raise ValueError(f"source must be 'analytic' or 'fe', got {source!r}")
    base = load_scene(scene, list(overrides))
    body = flexible_body(base)
    counts = mode_counts(n_max) if counts is None else tuple(int(n) for n in counts)
    if len(counts) < 3 or any(b <= a for a, b in zip(counts, counts[1:])):
        raise ValueError(f"counts must be at least three increasing mode counts, got {counts}")
    fixed = list(overrides) + _mode_overrides(body, source, element)
    return base, body, counts, fixed


def _noise_overrides(fixed, body, run):
    rtol = max(run.rtol / NOISE_RTOL_FACTOR, 1e-14)
    return fixed + [f"bodies.{body}.modes.count={run.count}", f"solver.rtol={rtol!r}"]


def study_tasks(scene: str, counts=None, *, n_max: int = 200, source: str = "analytic",
                element: str | None = None, overrides=(), noise_check: bool = True) -> list:
    """The runs [(scene, overrides), ...] `convergence_study` with these arguments needs
    (for `fem_impact.compare.convergence.runs.prefetch`, which runs them in parallel into a cache)."""
    base, body, counts, fixed = _study_plan(scene, counts, n_max, source, element, overrides)
    tasks = [(scene, fixed + [f"bodies.{body}.modes.count={n}"]) for n in counts]
    if noise_check:
        rtol = max(base.solver.rtol / NOISE_RTOL_FACTOR, 1e-14)
        tasks.append((scene, fixed + [f"bodies.{body}.modes.count={counts[-3]}",
                                      f"solver.rtol={rtol!r}"]))
    return tasks


def convergence_study(scene: str, counts=None, *, n_max: int = 200, source: str = "analytic",
                      element: str | None = None, overrides=(), cache: RunCache | None = None,
                      noise_check: bool = True, progress=True) -> ConvergenceStudy:
    """e for each mode count (default `mode_counts(n_max)`), extrapolated to n → ∞.

    scene: built-in name or TOML file; overrides: extra `--set` strings applied first;
    source: 'analytic' or 'fe' (FE modes: the scene's element/mesh, else the defaults of
    `modal.fe_modes`; on a fixed mesh the sequence stops where the mesh runs out of modes);
    cache: a RunCache; progress: True for a text bar on stderr, False, or a factory
    `f(total, label)` returning an object with update(text) and close().
    """
    base, body, counts, fixed = _study_plan(scene, counts, n_max, source, element, overrides)
    cache = cache if cache is not None else RunCache()
    bar = _progress(progress, len(counts) + int(noise_check), f"{base.name} {source}")
    runs, truncated = [], ""
    for n in counts:
        try:
            run = run_scene(scene, fixed + [f"bodies.{body}.modes.count={n}"], cache)
        except SceneError as exc:
            if source == "fe" and "supports at most" in str(exc):
                truncated = f"stopped before n = {n}: {exc}"
                break
            raise
        runs.append(run)
        if bar:
            bar.update(f"n={n} e={run.e:.9f} ({run.wall_time_s:.1f} s)")
    if len(runs) < 3:
        raise ValueError(f"{scene}: only {len(runs)} runs possible ({truncated}); need three")
    rtol_noise, noise_count = 0.0, None
    if noise_check:
        check = runs[-3]
        tight = run_scene(scene, _noise_overrides(fixed, body, check), cache)
        rtol_noise, noise_count = abs(tight.e - check.e), check.count
        if bar:
            bar.update(f"rtol check at n={check.count}: |Δe| = {rtol_noise:.2e}")
    if bar:
        bar.close()
    spread = max((r.e_spread or 0.0) for r in runs[-3:])
    kinematic = max((r.frame_drift_rad or 0.0) for r in runs[-3:]) ** 2
    noise = rtol_noise + 0.5 * spread + kinematic
    spec = base.bodies[body].modes
    fit = extrapolate([r.count for r in runs], [r.e for r in runs], noise=noise)
    return ConvergenceStudy(
        scene=base.name, body=body, family=spec.family, source=source,
        element=runs[-1].element, overrides=tuple(overrides), runs=tuple(runs),
        extrapolation=fit, noise=noise, noise_count=noise_count, rtol_noise=rtol_noise,
        reading_spread=spread, kinematic=kinematic, truncated=truncated,
        parameters={"rtol": runs[-1].rtol, "method": runs[-1].method})


@dataclass(frozen=True)
class MeshStudy:
    """e with `count` FE modes on refined uniform meshes against e with `count` analytic
    modes: difference |e_fe − e_analytic| ∝ h^rate (h = L / elements, m), the slope fitted
    on the three finest meshes (coarse meshes are pre-asymptotic; the sign may change)."""
    scene: str
    body: str
    family: str
    count: int
    element: str | None
    elements: tuple
    h: tuple
    e: tuple
    e_analytic: float
    differences: tuple
    rate: float
    runs: tuple

    def to_dict(self) -> dict:
        d = asdict(self)
        d["runs"] = [r.to_dict() for r in self.runs]
        return d


def _mesh_overrides(scene, count, element_counts, element, overrides):
    base = load_scene(scene, list(overrides))
    body = flexible_body(base)
    tail = [f"bodies.{body}.modes.count={int(count)}"]
    reference = list(overrides) + _mode_overrides(body, "analytic") + tail
    fe = [list(overrides) + _mode_overrides(body, "fe", element, k) + tail for k in element_counts]
    return base, body, reference, fe


def mesh_tasks(scene: str, count: int, element_counts, *, element: str | None = None,
               overrides=()) -> list:
    """The runs `mesh_study` needs, for `prefetch`."""
    _, _, reference, fe = _mesh_overrides(scene, count, element_counts, element, overrides)
    return [(scene, o) for o in fe + [reference]]


def mesh_study(scene: str, count: int, element_counts, *, element: str | None = None,
               overrides=(), cache: RunCache | None = None, progress=True) -> MeshStudy:
    """e with `count` FE modes on uniform meshes of `element_counts` elements."""
    element_counts = tuple(int(k) for k in element_counts)
    base, body, reference, fe = _mesh_overrides(scene, count, element_counts, element, overrides)
    cache = cache if cache is not None else RunCache()
    bar = _progress(progress, len(element_counts) + 1, f"{base.name} mesh")
    runs = []
    for k, o in zip(element_counts, fe):
        runs.append(run_scene(scene, o, cache))
        if bar:
            bar.update(f"{k} elements e={runs[-1].e:.9f}")
    ref = run_scene(scene, reference, cache)
    if bar:
        bar.update(f"analytic e={ref.e:.9f}")
        bar.close()
    length = base.bodies[body].length
    h = tuple(length / k for k in element_counts)
    diff = tuple(abs(r.e - ref.e) for r in runs)
    return MeshStudy(base.name, body, base.bodies[body].modes.family, int(count),
                     runs[-1].element, element_counts, h, tuple(r.e for r in runs), ref.e,
                     diff, fitted_slope(h[-3:], diff[-3:]), tuple(runs) + (ref,))


def attachment_agreement(a: ConvergenceStudy, b: ConvergenceStudy) -> dict:
    """Do two studies (e.g. free and rigid attachment) extrapolate to the same e∞?

    agree: |Δe∞| ≤ the sum of the two error estimates. frame_drift_*: the largest rotation
    (rad) the modal coordinates of the last run carry relative to the frame; the linear
    modal kinematics err by O(δ²) there (`fem_impact.results.rigid_equivalent.frame_drift`).
    """
    ea, eb = a.extrapolation, b.extrapolation
    diff = abs(ea.e_inf - eb.e_inf)
    bound = ea.error_estimate + eb.error_estimate
    drift = lambda s: s.runs[-1].frame_drift_rad if s.runs else None
    return {"a": a.label, "b": b.label, "e_inf_a": ea.e_inf, "e_inf_b": eb.e_inf,
            "difference": diff, "combined_error": bound, "agree": bool(diff <= bound),
            "frame_drift_a": drift(a), "frame_drift_b": drift(b)}
