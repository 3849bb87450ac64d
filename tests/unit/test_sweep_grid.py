"""The points of a sweep: --vary lists and spacings, full grids, Latin-hypercube samples."""

import numpy as np
import pytest

import fem_impact
from fem_impact.errors import SceneError
from fem_impact.sweeps.grid import grid_plan, plan_from_options, sample_plan, value_list


@pytest.mark.parametrize("spec, values", [
    ("0.2,0.3", [0.2, 0.3]),
    ("2, 3", [2, 3]),
    ("[1.0, 0.0],[2.0, 0.0]", [[1.0, 0.0], [2.0, 0.0]]),
    ('"bar-free-free","bar-clamped-free"', ["bar-free-free", "bar-clamped-free"]),
    ("DOP853,RK45", ["DOP853", "RK45"]),                  # bare strings, as --set takes them
    ("true,false", [True, False]),
])
def test_value_lists_are_toml_as_for_set(spec, values):
    assert value_list(spec, "--vary x") == (values, "list")


def test_spacings_are_numpys():
    assert value_list("linspace(1, 2, 5)", "f")[0] == list(np.linspace(1, 2, 5))
    assert value_list("logspace(-1, 1, 3)", "f")[0] == list(np.logspace(-1, 1, 3))
    assert value_list("geomspace(1e-3, 1e-1, 3)", "f")[0] == list(np.geomspace(1e-3, 1e-1, 3))
    counts, _ = value_list("linspace(10, 60, 6)", "f")            # mode counts stay whole
    assert counts == [10, 20, 30, 40, 50, 60] and all(type(c) is int for c in counts)
    assert [type(v) for v in value_list("linspace(10, 61, 3)", "f")[0]] == [float] * 3


@pytest.mark.parametrize("vary, field", [
    (["x=linspace(1,2)"], "--vary x"),
    (["x=linspace(1,2,0)"], "--vary x"),
    (["x=geomspace(0,1,3)"], "--vary x"),
    (["x=1:2"], "--vary x"),                    # a range needs --sample
    (["x=1,2,1"], "--vary x"),                  # a value twice
    (["x=1", "x=2"], "--vary x"),               # a path twice
    (["x"], "--vary"),
    ([], "--vary"),
])
def test_bad_vary_names_the_option(vary, field):
    with pytest.raises(SceneError) as err:
        plan_from_options(vary)
    assert err.value.field == field


def test_grid_is_the_full_product_first_path_slowest():
    plan = plan_from_options(["a=1,2", "b=10,20,30"])
    assert plan.paths == ("a", "b") and plan.kind == "grid"
    assert plan.points == ((1, 10), (1, 20), (1, 30), (2, 10), (2, 20), (2, 30))


def test_grid_takes_python_lists_and_numpy_arrays():
    plan = grid_plan({"a": np.array([0.5, 1.5]), "b": "3,4"})
    assert plan.points == ((0.5, 3), (0.5, 4), (1.5, 3), (1.5, 4))
    assert all(type(p[0]) is float for p in plan.points)
    with pytest.raises(SceneError, match="list of values"):
        grid_plan({"a": 1.0})


def test_latin_hypercube_puts_one_point_in_every_stratum():
    n = 40
    plan = plan_from_options(["a=0.5:5", "b=1e9:1e10"], sample=n, seed=3)
    x = np.array(plan.points)
    assert x.shape == (n, 2)
    for j, (low, high) in enumerate(((0.5, 5), (1e9, 1e10))):
        strata = np.floor((x[:, j] - low) / (high - low) * n).astype(int)
        assert sorted(strata) == list(range(n))        # plain random sampling fails this
    assert plan_from_options(["a=0.5:5", "b=1e9:1e10"], sample=n, seed=3).points == plan.points
    assert plan_from_options(["a=0.5:5", "b=1e9:1e10"], sample=n, seed=4).points != plan.points


def test_latin_hypercube_whole_bounds_give_whole_numbers():
    plan = sample_plan({"bodies.rod.modes.count": (5, 60)}, 8, seed=0)
    assert all(type(p[0]) is int and 5 <= p[0] <= 60 for p in plan.points)
    with pytest.raises(SceneError, match="low to high"):
        sample_plan({"x": (2.0, 1.0)}, 4, seed=0)
    with pytest.raises(SceneError, match="range"):
        plan_from_options(["x=1,2"], sample=4)


def test_set_takes_a_vector_element_by_index():
    scene = fem_impact.load_scene("axial-free", ["bodies.striker.velocity.0=1.25"])
    assert scene.bodies["striker"].velocity == (1.25, 0.0)
    with pytest.raises(SceneError, match="index from 0 to 1"):
        fem_impact.load_scene("axial-free", ["bodies.striker.velocity.2=1.0"])


def test_a_spacing_beyond_the_point_cap_is_refused_from_its_count(monkeypatch):
    """linspace(1,2,1000000000) built 8 GB of values before the 10⁷-point cap was checked;
    a second path gets only the points the first leaves (10⁴ × 10⁴ > 10⁷)."""
    made = []
    real = np.linspace

    def counted(a, b, n):
        made.append(n)
        assert n <= 10_000_000, "built before the cap was checked"
        return real(a, b, n)
    monkeypatch.setattr(np, "linspace", counted)
    with pytest.raises(SceneError, match=r"n = 1000000000 would make the grid more than 10000000 "
                                         r"points") as info:
        value_list("linspace(1,2,1000000000)", "--vary x")
    assert info.value.field == "--vary x"
    with pytest.raises(SceneError) as info:
        grid_plan({"x": "linspace(1,2,10000)", "y": "linspace(1,2,10000)"})
    assert info.value.field == "--vary y" and made == [10_000]
