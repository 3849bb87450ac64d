"""fem-impact: coefficient of restitution of impacts on slender elastic bodies.

    scene = fem_impact.load_scene("axial-free", overrides=["bodies.rod.modes.count=60"])
    result = fem_impact.simulate(scene)
    result.e, result.to_dict()
"""

from fem_impact.errors import SceneError
from fem_impact.scene import Scene
from fem_impact.scene_io import builtin_scenes, load_scene
from fem_impact.simulate import simulate

__all__ = ["Scene", "SceneError", "builtin_scenes", "load_scene", "simulate"]
