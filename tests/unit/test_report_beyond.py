"""The report's beyond-the-paper pieces take the speeds numpy makes (np.logspace)."""

import numpy as np
import pytest

import fem_impact
from fem_impact.compare.report import beyond


@pytest.mark.parametrize("scene", sorted(beyond.PLASTIC_SCENES))
def test_speed_override_accepts_numpy_scalars(scene):
    _, overrides = beyond.PLASTIC_SCENES[scene]
    speed = np.logspace(-2, 1, 13)[6]
    loaded = fem_impact.load_scene(scene, overrides + [beyond._speed_override(scene, speed)])
    body = loaded.bodies["striker" if scene.startswith("axial") else "beam"]
    moving = body.velocity[0] if scene.startswith("axial") else body.angular_velocity * 0.19
    assert moving == pytest.approx(float(speed), rel=1e-15)


def test_crossover_is_where_the_shares_cross():
    rows = [{"v": 1.0, "vibration": 0.8, "plastic": 0.2}, {"v": 10.0, "vibration": 0.2, "plastic": 0.8}]
    assert beyond.crossover(rows) == pytest.approx(np.sqrt(10.0), rel=1e-12)
