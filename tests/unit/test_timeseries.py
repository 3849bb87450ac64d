"""Time series of a run (`run --csv/--plot`) and the atomic writes behind them."""

import os
import sys

import numpy as np
import pytest

import fem_impact
from fem_impact.outputs.atomic import atomic_path, check_output_file
from fem_impact.errors import SceneError
from fem_impact.outputs.history_files import check_plot_path, history_table, plot_history, write_csv

AXIAL = ("axial-rigid", ("bodies.rod.modes.count=4",))


@pytest.fixture(scope="module")
def axial(run_scene):
    result = run_scene(*AXIAL)
    return result, fem_impact.history(result)


def test_history_is_exported_whatever_was_imported_first():
    import fem_impact.results.history  # noqa: F401  (a submodule of another name cannot shadow it)
    assert "history" in fem_impact.__all__
    assert callable(fem_impact.history) and fem_impact.history.__name__ == "history"


def test_a_history_shows_what_it_holds_not_its_arrays(axial):
    result, hist = axial
    text = repr(hist)
    assert len(text) < 300 and f"History({hist.t.size} times" in text
    assert all(name in text for name in (*hist.reference, *hist.force, "total"))


def test_table_columns(axial):
    result, hist = axial
    names, data = history_table(hist)
    assert names[:3] == ["t_s", "impact.force_N", "impact.indentation_m"]
    assert {"striker.vx_m_s", "rod.ref_vx_m_s", "rod.omega_rad_s", "energy.total_J"} <= set(names)
    assert data.shape == (len(hist.t), len(names)) and all(n.isascii() for n in names)
    col = dict(zip(names, data.T))
    np.testing.assert_array_equal(col["rod.ref_vx_m_s"], hist.reference_velocity["rod"][:, 0])
    # physics, not bookkeeping: the sampled force never exceeds the refined peak, and the
    # rigid-equivalent velocities at the end are the post-impact ones of the result
    assert col["impact.force_N"].max() <= result.to_dict()["peak_force_N"] * (1 + 1e-9)
    assert col["impact.force_N"].max() > 0.9 * result.to_dict()["peak_force_N"]
    assert col["striker.vx_m_s"][-1] == pytest.approx(result.bodies["striker"]["velocity_after"][0], abs=1e-9)
    assert col["rod.vx_m_s"][-1] == pytest.approx(result.bodies["rod"]["velocity_after"][0], abs=1e-9)
    # samples between step ends come from the integrator's cubic Hermite interpolant, so the
    # total energy is constant only to its error (4e-4 here, not the step ends' 2e-8)
    total = col["energy.total_J"]
    assert np.ptp(total) < 1e-3 * total[0]
    assert np.ptp(col["energy.strain_J"]) > 0.1 * total[0]          # while the parts move


def test_csv_round_trip(axial, tmp_path):
    _, hist = axial
    path = tmp_path / "run.csv"
    write_csv(hist, path)
    header = path.read_text().splitlines()[0].split(",")
    names, data = history_table(hist)
    assert header == names
    np.testing.assert_allclose(np.loadtxt(path, delimiter=",", skiprows=1), data, rtol=1e-9, atol=1e-300)


def test_interrupted_write_leaves_the_old_file_and_no_temporary(axial, tmp_path, monkeypatch):
    _, hist = axial
    path = tmp_path / "run.csv"
    path.write_text("old")

    def half_then_ctrl_c(fname, *args, **kwargs):
        with open(fname, "w") as fh:
            fh.write("t_s,partial")
        raise KeyboardInterrupt
    monkeypatch.setattr(np, "savetxt", half_then_ctrl_c)
    with pytest.raises(KeyboardInterrupt):
        write_csv(hist, path)
    assert path.read_text() == "old" and os.listdir(tmp_path) == ["run.csv"]


def test_written_files_get_the_usual_permissions(tmp_path):
    old = os.umask(0o022)
    try:
        with atomic_path(tmp_path / "a.txt") as tmp:
            tmp.write_text("x")
    finally:
        os.umask(old)
    assert (tmp_path / "a.txt").stat().st_mode & 0o777 == 0o644


def test_output_paths_are_checked_before_running(tmp_path):
    with pytest.raises(SceneError) as info:
        check_output_file(tmp_path / "missing" / "run.csv", "--csv")
    assert info.value.field == "--csv" and "does not exist" in str(info.value)
    with pytest.raises(SceneError, match="is a directory"):
        check_output_file(tmp_path, "--csv")
    with pytest.raises(SceneError, match=r"\.png"):
        check_plot_path(tmp_path / "run.xyz")


def test_plot_png(axial, tmp_path):
    pytest.importorskip("matplotlib")
    _, hist = axial
    path = tmp_path / "run.png"
    plot_history(hist, path, title="axial-rigid")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and os.listdir(tmp_path) == ["run.png"]


def test_plot_without_matplotlib_names_the_extra(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "matplotlib.backend_bases", None)   # import fails
    with pytest.raises(SceneError) as info:
        check_plot_path(tmp_path / "run.png")
    assert info.value.field == "--plot" and 'fem-impact[plot]' in str(info.value)
