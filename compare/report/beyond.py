"""The report beyond the paper: what accuracy costs, restitution maps, plastic against
vibration loss. Each is computed once and cached with the report's artefacts.

* accuracy against CPU time (`compare.convergence.cost.pareto`): |e − e_ref| of the kernel
  and of DOP853 over a range of tolerances, one curve per method — a Pareto front;
* restitution maps (`fem_impact.sweeps.paper_maps`): e against impact velocity, and
  against contact position where the struck point can move;
* plastic against vibration loss: the paper's scenes struck through Thornton's
  elastoplastic law (a steel sphere on a yielding body, `PLASTIC_SCENES`), e from 0.01 to
  10 m/s with the share of 1 − e² each loss explains, and the speed where they are equal.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np

import fem_impact
from fem_impact.compare.report import cache as artefacts
from fem_impact.compare.report.document import Section
from fem_impact.compare.report.format import Figure, Heading, Paragraph, Table

# A hardened-steel sphere (E 210 GPa) striking: the rod of a titanium-like alloy (σ_y 880 MPa,
# p_y ≈ 1.6 σ_y = 1.41 GPa, Hertz first yield, Johnson §6.2) at its end with relative
# radius 1.5 cm; the pendulum of soft aluminium (σ_y 125 MPa, p_y = 0.20 GPa) against a steel
# stop with relative radius 0.4 m (the paper's curvatures). K_h then follows from the real
# moduli, not from the calibration of docs/model.md §4.
PLASTIC_SCENES = {
    "axial-free": ("bodies.striker", [
        "bodies.striker.youngs_modulus=210e9",
        'contacts.impact={bodies=["striker", "rod"], normal=[1.0, 0.0], position=0.0, '
        'radius=0.015, law="thornton", yield_pressure=1.41e9}']),
    "transverse-free": ("bodies.beam", [
        'contacts.impact={bodies=["beam", "ground"], normal=[0.0, 1.0], position=0.19, '
        'radius=0.4, law="thornton", yield_pressure=0.20e9, ground_youngs_modulus=210e9}']),
}


def _speed_override(scene, speed):
    speed = float(speed)                    # a numpy scalar's repr is not TOML
    if scene.startswith("axial"):
        return f"bodies.striker.velocity=[{speed!r}, 0.0]"
    return f"bodies.beam.angular_velocity={speed / 0.19!r}"


def loss_split(scene, velocities):
    """Per impact velocity (m/s): e and the shares of the loss (vibration, plastic work)."""
    _, overrides = PLASTIC_SCENES[scene]
    rows = []
    for v in velocities:
        result = fem_impact.simulate(fem_impact.load_scene(scene, overrides + [_speed_override(scene, v)]))
        share = result.ledger["share_of_loss"]
        rows.append({"v": float(v), "e": result.e, "vibration": share["vibration"],
                     "plastic": share["plastic_work"]})
    return rows


def crossover(rows):
    """Impact velocity (m/s) where the vibration and plastic shares are equal (log-linear
    interpolation between the bracketing velocities), or None if they never cross."""
    for a, b in zip(rows, rows[1:]):
        da, db = a["vibration"] - a["plastic"], b["vibration"] - b["plastic"]
        if da == 0.0:
            return a["v"]
        if da * db < 0.0:
            s = da / (da - db)
            return math.exp(math.log(a["v"]) + s * (math.log(b["v"]) - math.log(a["v"])))
    return None


def _artefact(kind, inputs, function, args) -> artefacts.Artefact:
    key = artefacts.artifact_key(kind, inputs, modules=("fem_impact.compare.report.beyond",
                                                        "fem_impact.compare.convergence.cost"))
    return artefacts.Artefact(kind, key, function, args)


def _cached(data, artefact):
    if data.store is None:
        return artefact.function(*artefact.args)
    return data.store.artefact(artefact)


def artefacts_of(quick) -> list:
    """The section's cached artefacts, to compute beside the runs (`compute(side=...)`)."""
    return [pareto_artefact(quick), maps_artefact(quick), plastic_artefact(quick)]


def pareto_artefact(quick):
    return _artefact("pareto", ("pareto", quick), _pareto, (quick,))


def _pareto(quick):
    from fem_impact.compare.convergence import cost
    rtols = (1e-3, 1e-5, 1e-7) if quick else (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9)
    out = {}
    with cost.pinned_blas():
        for scene in ("axial-free", "transverse-free"):
            front = cost.pareto(scene, (30,), rtols, (cost.MODAL, "DOP853"), repeats=1)
            out[scene] = {method: rows for (method, _), rows in front.items()}
    return out


def accuracy_cost_blocks(data, quick):
    fronts = _cached(data, pareto_artefact(quick))
    from fem_impact.compare.report import figures as rf
    png = data.figure(rf.pareto_figure, fronts)
    rows = tuple((scene, method, r[0], r[1] * 1e3, r[2]) for scene, methods in fronts.items()
                 for method, rs in methods.items() for r in rs)
    return (Heading("What accuracy costs", anchor="cost"),
            Paragraph("CPU time of a whole run (scene built, integrated, summarised; BLAS on one "
                      "thread) against the integrator's error in e, |e − e_ref| with e_ref from "
                      "DOP853 at rtol 1e-12 at the same 30 modes, over a range of tolerances "
                      "(benchmarks/kernel_speed.py measures the same with compiled runs and "
                      "repeats). The modal kernel is the default method."),
            Figure("pareto", png, "Accuracy against cost, 30 modes."),
            Table(("scene", "method", "rtol", "CPU ms", "|e − e_ref|"), rows))


def maps_artefact(quick):
    velocities = (0.5, 1.0, 2.0, 4.0) if quick else (0.25, 0.5, 1.0, 2.0, 4.0, 8.0)
    positions = (0.4, 0.6, 0.76, 0.96) if quick else (0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.76, 0.8, 0.9, 0.96)
    return _artefact("maps", ("maps", velocities, positions), _maps, (velocities, positions))


def _maps(velocities, positions):
    from fem_impact.sweeps.paper_maps import paper_restitution_maps
    maps = paper_restitution_maps(velocities=velocities, positions=positions, jobs=1)
    return {s: {k: (None if c is None else {"x": list(c.x), "e": list(c.e), "note": c.note})
                for k, c in m.items()} for s, m in maps.items()}


def maps_blocks(data, quick):
    maps = _cached(data, maps_artefact(quick))
    png = data.figure(_maps_png, maps)
    rows = tuple((scene, key.replace("_", " "), x, e) for scene, m in maps.items()
                 for key, c in m.items() if c for x, e in zip(c["x"], c["e"]))
    return (Heading("Restitution maps", anchor="maps"),
            Paragraph("e of the paper's scenes against the impact velocity (the striker's speed, "
                      "or the pendulum's ω·x_c) and, for the pendulum, against the contact "
                      "position at its own ω (fem-impact sweep computes any such map)."),
            Figure("maps", png, "e against impact velocity and contact position."),
            Table(("scene", "varied", "value", "e"), rows))


def _maps_png(maps):
    from types import SimpleNamespace
    from fem_impact.sweeps.paper_maps import restitution_maps_figure
    curves = {s: {k: None if c is None else SimpleNamespace(x=np.array(c["x"]), e=np.array(c["e"]))
                  for k, c in m.items()} for s, m in maps.items()}
    with tempfile.TemporaryDirectory() as folder:
        path = restitution_maps_figure(curves, Path(folder) / "maps.png")
        return path.read_bytes()


def plastic_artefact(quick):
    velocities = (0.01, 0.1, 1.0, 10.0) if quick else tuple(float(v) for v in np.logspace(-2, 1, 13))
    return _artefact("plastic", ("plastic", velocities), _plastic, (velocities,))


def _plastic(velocities):
    return {s: loss_split(s, velocities) for s in PLASTIC_SCENES}


def plasticity_blocks(data, quick):
    split = _cached(data, plastic_artefact(quick))
    from fem_impact.compare.report import figures as rf
    png = data.figure(rf.loss_split_figure, split)
    cross = {s: crossover(rows) for s, rows in split.items()}
    text = "; ".join(f"{s}: {c:.3g} m/s" if c is not None else
                     f"{s}: not within {split[s][0]['v']:g}–{split[s][-1]['v']:g} m/s (plastic share "
                     f"{100 * split[s][-1]['plastic']:.0f} % at {split[s][-1]['v']:g} m/s)"
                     for s, c in cross.items())
    rows = tuple((s, r["v"], r["e"], r["vibration"], r["plastic"]) for s, rs in split.items() for r in rs)
    return (Heading("Plastic against vibration loss", anchor="plastic"),
            Paragraph("The paper's Hertz law is elastic, so its e counts only the energy that goes "
                      "into vibration (its §3). Struck through Thornton's elastoplastic sphere law "
                      "(a steel sphere: on the rod's end with relative radius 1.5 cm and yield "
                      "pressure 1.41 GPa; on the aluminium pendulum with 0.4 m and 0.20 GPa), the "
                      "loss of rigid-body energy, 1 − e² of it, splits between vibration and "
                      "plastic work (the energy ledger of every result). K_h here follows from the "
                      "moduli, not from the calibration. Speed where the two shares are equal: "
                      f"{text}."),
            Figure("plastic", png, "e and the split of the loss against impact velocity."),
            Table(("scene", "v (m/s)", "e", "vibration share", "plastic share"), rows))


def beyond_section(data, quick) -> Section:
    blocks = accuracy_cost_blocks(data, quick) + maps_blocks(data, quick) + plasticity_blocks(data, quick)
    return Section("beyond", "Beyond the paper: cost, maps, plasticity", blocks)
