"""The figures a result evaluates at their first reading (energy balance, conservation,
ledger, warnings, bodies, modes) are those of its own run, whenever they are read, and
a loop that reads e only does not evaluate them (docs/performance.md, "What a call costs").

Interpreted kernel (`solver.jit=false`): nothing compiles, and the figures do not depend
on the path. Equality is exact: the same run's figures from the same arrays."""

import dataclasses

import pytest

import fem_impact
from fem_impact.results import diagnostics

pytestmark = pytest.mark.timeout(60)
LATER = ("bodies", "energy", "energy_error", "conservation", "warnings", "ledger", "modes")


def run(name, *overrides):
    return fem_impact.simulate(fem_impact.load_scene(name, ["solver.jit=false", *overrides]))


def figures(result):
    out = result.to_dict()
    out.pop("wall_time_s")
    return out


@pytest.mark.parametrize("name, others", [
    ("axial-free", ["bodies.striker.velocity=[1.0, 0.0]", "bodies.striker.velocity=[3.0, 0.0]"]),
    ("transverse-free", ["bodies.beam.angular_velocity=8.0", "bodies.beam.angular_velocity=12.0"])])
def test_figures_read_after_other_runs_are_those_of_their_own_run(name, others):
    """Other runs of the same structure in between (they share its caches) change nothing
    that a result reads later."""
    at_once = figures(run(name))
    later = run(name)
    for other in others:
        assert figures(run(name, other))["e"] != at_once["e"]
    assert figures(later) == at_once


def test_a_loop_reading_e_evaluates_no_figure_of_the_whole_run(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("a figure of the whole run was evaluated")
    for function in ("energy_totals", "conservation", "frame_drifts"):
        monkeypatch.setattr(diagnostics, function, refuse)
    result = run("axial-free")
    assert 0.5 < result.e < 0.7 and result.main_contact["peak_force_N"] > 0
    with pytest.raises(AssertionError, match="whole run"):
        result.energy_error


def test_each_figure_is_evaluated_once_and_kept():
    result = run("axial-free")
    for name in LATER:
        assert getattr(result, name) is getattr(result, name), name


def test_a_result_with_another_trajectory_keeps_its_run_figures():
    """`compare.report.history` replaces the trajectory (extended past the run's end): the
    figures are still those of the run."""
    result = run("axial-free")
    other = run("axial-free", "bodies.striker.velocity=[3.0, 0.0]")
    replaced = dataclasses.replace(result, trajectory=other.trajectory)
    assert figures(replaced) == figures(result)


def test_a_sweep_row_is_the_run_json_headline_and_evaluates_no_other_figure(monkeypatch):
    """A sweep's row (results.csv) holds what `run --json` reports for its columns and its
    warnings; it reads the energy totals (the energy error) but not the ledger, the final
    energy terms, the conservation check or the bodies' figures."""
    from fem_impact.results import result as result_module
    from fem_impact.scene.text import read_scene_table
    from fem_impact.sweeps.worker import RESULT_FIELDS, BaseScene, simulate_point
    table, source = read_scene_table("axial-free")
    base = BaseScene({**table, "solver": {**table.get("solver", {}), "jit": False}}, source, "axial-free")
    point = ["bodies.striker.velocity"], [[1.5, 0.0]]
    want = run("axial-free", "bodies.striker.velocity=[1.5, 0.0]").to_dict()
    for name in ("loss_ledger", "_final_energy", "_bodies"):
        monkeypatch.setattr(result_module, name, lambda *args: pytest.fail("a figure the row omits"))
    monkeypatch.setattr(diagnostics, "conservation", lambda *args: pytest.fail("a figure the row omits"))
    row = simulate_point(base, *point)
    assert row["status"] == "ok" and row["message"] == "; ".join(want["warnings"])
    assert {k: row[k] for k in RESULT_FIELDS if k != "wall_time_s"} == {
        k: want[k] for k in RESULT_FIELDS if k != "wall_time_s"}


def test_figures_read_from_several_threads_are_those_read_in_turn():
    """Results of one structure share its stores (the bodies' momenta by state among them),
    and their figures may be read from any thread: four threads reading eight results'
    figures at once get what reading them in turn gives."""
    from concurrent.futures import ThreadPoolExecutor
    overrides = [f"bodies.striker.velocity=[{v}, 0.0]" for v in (1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5)]
    in_turn = [figures(run("axial-free", o)) for o in overrides]
    results = [run("axial-free", o) for o in overrides]
    with ThreadPoolExecutor(4) as pool:
        at_once = list(pool.map(figures, results))
    assert at_once == in_turn
