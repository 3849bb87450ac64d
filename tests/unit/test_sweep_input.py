"""Bad sweep input refused up front with a message naming the option (exit code 2), never
a traceback: repeated sample points, bad seeds, a damaged sweep.toml, a --vary that is no
list or spacing, and --plot of values that are not numbers (fem_impact/sweeps).

Each sweep here is at most 4 points of a 2-mode scene run in this process (about 0.1 s)."""

import warnings

import pytest

import fem_impact
from fem_impact import cli
from fem_impact.errors import SceneError
from fem_impact.sweeps import maps, store
from fem_impact.sweeps.grid import grid_plan, plan_from_options, sample_plan

pytestmark = pytest.mark.timeout(60)
PATH = "bodies.striker.velocity.0"
FEW_MODES = "bodies.rod.modes.count=2"
SWEEP = ["sweep", "axial-free", "--set", FEW_MODES, "--jobs", "1", "-q"]


def _error(capsys) -> str:
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return err


# 1. whole numbers rounded from a sample can repeat a point

def test_sample_points_rounded_onto_each_other_are_kept_once():
    plan = sample_plan({"x": (1, 2)}, 5, seed=0)
    assert sorted(plan.points) == [(1,), (2,)] and plan.n == 5
    many = sample_plan({"a": (1, 2), "b": (0.0, 1.0)}, 5, seed=0)     # a real axis: no repeats
    assert len(set(many.points)) == len(many.points) == 5


def test_a_sample_with_repeats_is_stored_and_returned_once(tmp_path, capsys):
    """--sample 6 of a mode count 2:4 has at most 3 distinct points: the sweep stored them
    and then failed with KeyError: 0, and without `out` returned repeated rows."""
    ranges = {"bodies.rod.modes.count": (2, 4)}
    table = fem_impact.sweep("axial-free", ranges, sample=6, jobs=1)
    counts = list(table["bodies.rod.modes.count"])
    assert sorted(counts) == sorted(set(counts)) and set(counts) <= {2, 3, 4}
    stored = fem_impact.sweep("axial-free", ranges, sample=6, jobs=1, out=tmp_path / "api")
    assert list(stored["bodies.rod.modes.count"]) == counts
    assert cli.main(["sweep", "axial-free", "--jobs", "1", "--sample", "6", "--vary",
                     "bodies.rod.modes.count=2:4", "--out", str(tmp_path / "cli")]) == 0
    err = _error(capsys)
    assert f"--sample 6 gives {len(counts)} distinct points" in err
    assert len((tmp_path / "cli" / store.RESULTS).read_text().splitlines()) == 1 + len(counts)


# 2. seeds

@pytest.mark.parametrize("seed", [-1, "a", 1.5, True, None, 2 ** 63])
def test_a_seed_that_is_no_whole_number_from_0_is_refused(seed):
    with pytest.raises(SceneError, match="whole number from 0") as info:
        sample_plan({"x": (1.0, 2.0)}, 3, seed)
    assert info.value.field == "--seed"
    with pytest.raises(SceneError) as info:
        fem_impact.sweep("axial-free", {PATH: (1.0, 2.0)}, sample=3, seed=seed, jobs=1)
    assert info.value.field == "--seed"


def test_a_negative_seed_on_the_command_line_exits_2(tmp_path, capsys):
    out = tmp_path / "s"
    assert cli.main(SWEEP + ["--sample", "3", "--seed", "-1", "--vary", f"{PATH}=1.0:2.0",
                             "--out", str(out)]) == 2
    assert _error(capsys).startswith("fem-impact: error: --seed: must be a whole number")
    assert not out.exists()


# 3. a damaged sweep.toml

@pytest.fixture
def stored(tmp_path):
    """A finished 2-point store, and the text of its sweep.toml."""
    folder = tmp_path / "store"
    fem_impact.sweep("axial-free", {PATH: [1.0, 2.0]}, overrides=[FEW_MODES], out=folder, jobs=1)
    return folder, (folder / store.MANIFEST).read_text()


def _cut_before(text, line_start):
    return text[:text.index("\n" + line_start)]


DAMAGE = {
    "random bytes": lambda text: b"\xad\x9f\x00\xff garbage \xfe",
    "empty": lambda text: b"",
    "no paths line": lambda text: "".join(
        line for line in text.splitlines(keepends=True) if not line.startswith("paths")).encode(),
    "paths a number": lambda text: "".join(
        "paths = 5\n" if line.startswith("paths") else line
        for line in text.splitlines(keepends=True)).encode(),
    "cut short": lambda text: _cut_before(text, "[versions]").encode(),
    "vary a number": lambda text: text.replace("[vary", "[x").replace(
        "kind = ", "vary = 5\nkind = ", 1).encode(),
    "a path's vary a number": lambda text: text.replace('[vary."', '[x."').replace(
        "[vary]", f'[vary]\n"{PATH}" = 5', 1).encode(),
}


@pytest.mark.parametrize("damage", list(DAMAGE))
def test_a_damaged_sweep_toml_refuses_the_sweep_and_plot(stored, capsys, damage):
    folder, text = stored
    (folder / store.MANIFEST).write_bytes(DAMAGE[damage](text))
    results = (folder / store.RESULTS).read_bytes()
    resume = SWEEP + ["--vary", f"{PATH}=1.0,2.0", "--out", str(folder)]
    assert cli.main(resume) == 2
    err = _error(capsys)
    assert err.startswith(f"fem-impact: error: --out: {folder / store.MANIFEST} cannot be read (")
    assert "--fresh" in err and (folder / store.RESULTS).read_bytes() == results
    if damage != "cut short":                # plot needs only the paths and how they vary
        assert cli.main(["plot", str(folder)]) == 2
        err = _error(capsys)
        assert err.startswith(f"fem-impact: error: DIR: {folder / store.MANIFEST} cannot be "
                              "read (")
        assert "run the `fem-impact sweep" in err and "give another --out" not in err
    assert cli.main(resume + ["--fresh"]) == 0                    # the fix the message gives
    assert cli.main(["plot", str(folder)]) == 0


def test_results_without_sweep_toml_are_not_resumed(stored, capsys):
    folder, _ = stored
    (folder / store.MANIFEST).unlink()
    assert cli.main(SWEEP + ["--vary", f"{PATH}=1.0,2.0", "--out", str(folder)]) == 2
    assert f"{folder} holds results.csv but no sweep.toml" in _error(capsys)


def test_plot_of_other_columns_names_dir_not_out(stored, capsys):
    folder, text = stored
    (folder / store.MANIFEST).write_text(text.replace(f'paths = ["{PATH}"]', 'paths = ["x"]'))
    assert cli.main(["plot", str(folder)]) == 2
    err = _error(capsys)
    assert err.startswith("fem-impact: error: DIR: ") and "has the columns" in err
    assert "--out," not in err and "run the `fem-impact sweep" in err


def test_another_scene_is_named_by_the_field_that_differs(tmp_path):
    meta = {"paths": ["a"], "table": {"bodies": {"m": 1, "k": 2}}, "versions": {"numpy": "1"}}
    store.write_manifest(tmp_path, meta)
    (tmp_path / store.RESULTS).write_text("a\n")
    other = {**meta, "table": {"bodies": {"m": 1, "k": 3}}}
    with pytest.raises(SceneError, match=r"holds another scene \(or other --set values\): "
                                         r"table\.bodies\.k 2 here, 3 now; give another --out"):
        store.check_resumable(tmp_path, other)


# 4. a --vary that is neither a list nor a spacing

@pytest.mark.parametrize("spec, why", [
    ("linspce(1,5,4)", "neither a list of values nor a spacing"),
    ("linspace(1,5,4", "neither a list of values nor a spacing"),
    ("1,,2", "empty value"),
    (",1", "empty value"),
    ("logspace(1,400,3)", "beyond the largest float"),
    ("linspace(-1e308,1e308,3)", "beyond the largest float"),
])
def test_a_vary_that_is_no_list_or_spacing_is_refused(spec, why):
    with warnings.catch_warnings():
        warnings.simplefilter("error")              # numpy's overflow warning neither
        with pytest.raises(SceneError, match=why) as info:
            plan_from_options([f"x={spec}"])
    assert info.value.field == "--vary x"
    assert repr(spec) in str(info.value) or spec in str(info.value)
    if "float" not in why:
        assert "linspace(a,b,n)" in str(info.value)     # the forms it takes


def test_a_misspelt_spacing_exits_2_before_anything_runs(tmp_path, capsys):
    out = tmp_path / "s"
    assert cli.main(SWEEP + ["--vary", f"{PATH}=linspce(1,5,4)", "--out", str(out)]) == 2
    assert _error(capsys).startswith(f"fem-impact: error: --vary {PATH}: 'linspce(1,5,4)'")
    assert not out.exists()


def test_values_stored_in_the_same_cell_are_given_twice():
    """results.csv keys points by their cells: "1" and 1 would be one point."""
    with pytest.raises(SceneError, match="given twice"):
        grid_plan({"x": ["1", 1]})


# 5. --plot of values that are not numbers

def test_plot_of_values_that_are_not_numbers_is_refused_before_running(tmp_path, capsys,
                                                                       monkeypatch):
    monkeypatch.setattr("fem_impact.sweeps.run.run_sweep",
                        lambda *a, **k: pytest.fail("the sweep ran"))
    out = tmp_path / "s"
    assert cli.main(SWEEP + ["--plot", "--vary", "bodies.striker.velocity=[1.0,0.0],[2.0,0.0]",
                             "--out", str(out)]) == 2
    assert _error(capsys).startswith("fem-impact: error: --plot: bodies.striker.velocity has "
                                     "values that are not numbers")
    assert not out.exists()


def test_check_plan_reads_values_as_results_csv_will():
    maps.check_plan(plan_from_options([f"{PATH}=1,2.5"]))
    maps.check_plan(plan_from_options(["a=1.0:2.0"], sample=3, seed=0))
    for spec in ("true,false", "DOP853,RK45"):
        with pytest.raises(SceneError, match="not numbers") as info:
            maps.check_plan(plan_from_options([f"x={spec}"]))
        assert info.value.field == "--plot"


def test_plot_names_itself_not_the_sweeps_plot_option(tmp_path, capsys):
    folder = tmp_path / "three"
    fem_impact.sweep("axial-free", {PATH: [1.0, 2.0], "bodies.striker.mass": [0.1],
                                    "contacts.impact.stiffness": [3e9]},
                     overrides=[FEW_MODES], out=folder, jobs=1)
    assert cli.main(["plot", str(folder)]) == 2
    assert _error(capsys).startswith("fem-impact: error: plot: draws one or two varied paths")


def test_numpy_whole_numbers_are_a_sample_size_and_a_seed():
    import numpy as np
    from fem_impact.sweeps.grid import sample_plan
    plan = sample_plan({"bodies.striker.velocity.0": "1.0:2.0"}, np.int64(3), np.int64(1))
    assert plan.n == 3 and type(plan.n) is int and len(plan.points) == 3


def test_ctrl_c_outside_the_batches_claims_nothing_false(tmp_path, monkeypatch, capsys):
    """A KeyboardInterrupt from a pool's start or end said "before any point was computed"
    though results.csv held 1703 rows: it now says the stored points are kept."""
    from fem_impact import cli
    from fem_impact.sweeps import run

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt
    monkeypatch.setattr(run, "run_sweep", interrupted)
    out = tmp_path / "s"
    assert cli.main(["sweep", "axial-free", "--out", str(out), "--vary", "bodies.striker.velocity.0=1.0,2.0"]) == 130
    err = capsys.readouterr().err
    assert "before any point" not in err and f"stored in {out} so far are kept" in err
