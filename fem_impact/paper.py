"""The paper's reported figures (docs/model.md §6) beside ours, from running the scenes."""

from __future__ import annotations

from dataclasses import dataclass

from fem_impact.scene.loading import load_scene
from fem_impact.simulation import simulate


@dataclass(frozen=True)
class Figure:
    scene: str
    quantity: str          # human label
    key: tuple             # path into SimulationResult.to_dict()
    paper: float
    note: str = ""


CALIBRATED = "input: K_h was calibrated on this figure (docs/model.md §4)"
MOMENTUM = "the paper's V⁺ pair violates momentum by 1.5 % (docs/model.md §6)"
REFERENCE = ("reference velocity of a frame clamped to the body: it oscillates after "
             "separation, so its value depends on the instant it is read (no physical meaning)")

FIGURES = (
    Figure("axial-free", "e", ("e",), 0.580, CALIBRATED),
    Figure("axial-free", "V₁⁺ striker (m/s)", ("bodies", "striker", "velocity_after", 0), -1.009),
    Figure("axial-free", "V₂⁺ rod (m/s)", ("bodies", "rod", "velocity_after", 0), 0.1519, MOMENTUM),
    Figure("axial-rigid", "e", ("e",), 0.585),
    Figure("axial-rigid", "V₁⁺ striker (m/s)", ("bodies", "striker", "velocity_after", 0), -1.018),
    Figure("axial-rigid", "V₂⁺ rod (m/s)", ("bodies", "rod", "velocity_after", 0), 0.1524, MOMENTUM),
    Figure("axial-rigid", "Ẋ₂⁺ reference (m/s)", ("bodies", "rod", "reference_velocity_after", 0), -0.037, REFERENCE),
    Figure("axial-rigid", "e from reference velocities", ("e_reference_velocities",), 0.491, REFERENCE),
    Figure("transverse-free", "e", ("e",), 0.592, CALIBRATED),
    Figure("transverse-free", "ω⁺ (rad/s)", ("bodies", "beam", "velocity_after", 2), -6.286),
    Figure("transverse-rigid", "e", ("e",), 0.594,
           "ours agrees with our free-attachment e (the check of docs/model.md §5); the paper's two differ"),
    Figure("transverse-rigid", "ω⁺ (rad/s)", ("bodies", "beam", "velocity_after", 2), -6.302),
    Figure("transverse-rigid", "θ̇⁺ reference (rad/s)", ("bodies", "beam", "reference_velocity_after", 2), -75.973, REFERENCE),
    Figure("transverse-rigid", "e from reference velocities", ("e_reference_velocities",), 7.167, REFERENCE),
)


def _lookup(data, key):
    for k in key:
        data = data[k]
    return data


def paper_comparison(overrides=None, progress=None) -> list[dict]:
    """Rows: scene, quantity, paper, ours, relative difference, note."""
    scenes = {fig.scene: load_scene(fig.scene, overrides) for fig in FIGURES}  # all valid first
    results = {}
    rows = []
    for fig in FIGURES:
        if fig.scene not in results:
            if progress:
                progress(fig.scene)
            results[fig.scene] = simulate(scenes[fig.scene]).to_dict()
        ours = float(_lookup(results[fig.scene], fig.key))
        rows.append({"scene": fig.scene, "quantity": fig.quantity, "paper": fig.paper,
                     "ours": ours, "relative_difference": (ours - fig.paper) / abs(fig.paper),
                     "note": fig.note})
    return rows


def format_table(rows) -> str:
    head = f"{'scene':<17} {'quantity':<30} {'paper':>9} {'ours':>10} {'rel. diff':>10}  note"
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(f"{r['scene']:<17} {r['quantity']:<30} {r['paper']:>9.4g} {r['ours']:>10.5g} "
                     f"{r['relative_difference']:>+10.2%}  {r['note']}")
    return "\n".join(lines)
