"""Regenerate tests/validation/golden.json: e and the post-impact rigid-body-equivalent
velocities of every built-in scene at its default settings, computed by DOP853 at rtol 1e-12.

    python tools/make_golden.py                 # writes tests/validation/golden.json
    python tools/make_golden.py --out FILE      # elsewhere (e.g. to compare with the stored one)

Each scene is run as `fem-impact run SCENE --set solver.method="DOP853" --set solver.rtol=1e-12`
would run it (the same overrides through `load_scene`); nothing in the file is typed by hand.
Run it again only when the physics changes on purpose, and say why in the commit.
DOP853 at rtol 1e-12 takes ~1-8 s per scene here (about 15 s in all).
"""

from __future__ import annotations

import argparse
import datetime
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import fem_impact  # noqa: E402
from fem_impact.scene.text import builtin_scenes  # noqa: E402

OVERRIDES = ('solver.method="DOP853"', "solver.rtol=1e-12")
OUT = ROOT / "tests" / "validation" / "golden.json"


def _commit() -> str:
    out = subprocess.run(["git", "-C", str(ROOT), "describe", "--always", "--dirty"],
                         capture_output=True, text=True)
    return out.stdout.strip() or "unknown"


def golden(name: str) -> dict:
    """e, the number of contact intervals and every body's [V_x, V_y, ω] after the impact."""
    result = fem_impact.simulate(fem_impact.load_scene(name, list(OVERRIDES)))
    return {"e": result.e,
            "intervals_count": result.main_contact["intervals_count"],
            "velocity_after": {body: v["velocity_after"] for body, v in result.bodies.items()},
            "solver": {k: result.solver[k] for k in ("method", "rtol", "steps", "end_reason")}}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=OUT, help=f"output file (default {OUT.relative_to(ROOT)})")
    args = parser.parse_args(argv)
    names = builtin_scenes()
    data = {
        "generated_by": "python tools/make_golden.py",
        "command": "fem-impact run SCENE " + " ".join(f"--set {o}" for o in OVERRIDES) + " --json",
        "overrides": list(OVERRIDES),
        "commit": _commit(),
        "date": datetime.date.today().isoformat(),
        "units": {"e": "1", "velocity_after": "[m/s, m/s, rad/s]: rigid-body-equivalent V_x, V_y, ω"},
        "scenes": {},
    }
    for name in names:
        data["scenes"][name] = golden(name)
        print(f"{name}: e = {data['scenes'][name]['e']:.12f}", flush=True)
    args.out.write_text(json.dumps(data, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
