"""load_scene overrides: one string is one override (not its characters), mappings and
pairs work, anything else is refused with a message naming `overrides`."""

import pytest

from fem_impact import SceneError, load_scene
from fem_impact.scene.text import override_items


def _count(overrides):
    return load_scene("axial-free", overrides).bodies["rod"].modes.count


@pytest.mark.parametrize("overrides", [
    "bodies.rod.modes.count=7",
    ["bodies.rod.modes.count=7"],
    ("bodies.rod.modes.count=7",),
    [("bodies.rod.modes.count", 7)],
    {"bodies.rod.modes.count": 7},
])
def test_override_forms(overrides):
    assert _count(overrides) == 7


def test_no_overrides():
    assert _count(None) == _count([]) == 30


def test_mapping_values_are_python_values_not_toml():
    assert override_items({"bodies.rod.modes.source": "fe"}) == [("bodies.rod.modes.source", "fe")]
    assert override_items("bodies.rod.modes.source=\"fe\"") == [("bodies.rod.modes.source", "fe")]


@pytest.mark.parametrize("overrides", [7, b"bodies.rod.modes.count=7", [7], [("a", 1, 2)]])
def test_refused(overrides):
    with pytest.raises(SceneError) as info:
        load_scene("axial-free", overrides)
    assert info.value.field == "overrides"


def test_a_string_without_equals_names_set():
    with pytest.raises(SceneError) as info:
        load_scene("axial-free", "bodies.rod.modes.count")
    assert info.value.field == "--set" and "PATH=VALUE" in str(info.value)


def test_numpy_scalars_are_numbers_and_whole_numbers():
    """A mapping built from arrays: np.int64 was refused as "not a whole number" while
    np.float64 passed; numpy's booleans and fractional floats stay refused."""
    import numpy as np
    scene = load_scene("axial-free", {"bodies.rod.modes.count": np.int64(7),
                                      "bodies.striker.velocity": [np.float32(1.5), np.int32(0)]})
    assert scene.bodies["rod"].modes.count == 7 and type(scene.bodies["rod"].modes.count) is int
    assert scene.bodies["striker"].velocity == (1.5, 0.0)
    for bad in (np.bool_(True), np.float64(7.0), 7.5):
        with pytest.raises(SceneError) as info:
            load_scene("axial-free", {"bodies.rod.modes.count": bad})
        assert info.value.field == "bodies.rod.modes.count"


def test_history_of_something_else_is_refused():
    from fem_impact.results.history import history
    with pytest.raises(SceneError) as info:
        history(None)
    assert info.value.field == "result"
