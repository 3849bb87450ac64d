"""fem-impact: coefficient of restitution of impacts on slender elastic bodies.

    scene = fem_impact.load_scene("axial-free", overrides=["bodies.rod.modes.count=60"])
    result = fem_impact.simulate(scene)
    result.e, result.to_dict()
    fem_impact.history(result)        # time series: contact force, velocities, energies

Names are imported on first use, so `import fem_impact` costs almost nothing.
"""

from __future__ import annotations

import importlib
from pathlib import Path

__version__ = "0.3.0"

# In a source checkout modal/, compare/ and meshes/ sit beside this folder; installed, they
# are inside it (pyproject's package-dir). Either way they import as fem_impact.modal, ...
_HERE = Path(__file__).resolve().parent
if not (_HERE / "modal").is_dir() and (_HERE.parent / "modal" / "__init__.py").is_file():
    __path__.append(str(_HERE.parent))  # noqa: F821 (the package's own __path__)

_EXPORTS = {
    "Scene": "fem_impact.scene.description",
    "SceneError": "fem_impact.errors",
    "builtin_scenes": "fem_impact.scene.loading",
    "history": "fem_impact.results.history",
    "load_scene": "fem_impact.scene.loading",
    "simulate": "fem_impact.simulation",
    "sweep": "fem_impact.sweeps.api",
}

__all__ = sorted(_EXPORTS) + ["__version__"]


def __getattr__(name):
    if name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'fem_impact' has no attribute {name!r}")


def __dir__():
    return __all__

