"""A sweep's store: exact CSV cells, sweep.toml, torn rows, resume checks, batch sizes,
progress output and the regular-grid map."""

import csv
import io
import sys

import numpy as np
import pytest

from fem_impact.errors import SceneError
from fem_impact.scene.loading import read_scene_table
from fem_impact.sweeps import store
from fem_impact.sweeps.maps import axis_label, map_csv_text, regular_grid
from fem_impact.sweeps.progress import Bar, Lines, Quiet, reporter
from fem_impact.sweeps.run import BatchSizer
from fem_impact.sweeps.table import row_cells, structured, typed_columns
from fem_impact.sweeps.text import cell, toml_document
from fem_impact.sweeps.worker import COLUMNS, failed_row

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


def _row(e, impacts=1):
    return {"e": e, "e_reference_velocities": None, "impacts": impacts,
            "contact_duration_s": 1.9e-4, "peak_force_N": 6252.5, "energy_error": 4.9e-8,
            "wall_time_s": 0.05, "status": "ok", "message": ""}


def test_float_cells_read_back_to_the_same_float():
    rng = np.random.default_rng(7)
    values = list(rng.standard_normal(200) * 10.0 ** rng.integers(-300, 300, 200))
    values += [0.1 + 0.2, 5e-324, 1.7976931348623157e308, -0.0, np.float64(0.58)]
    buffer = io.StringIO()
    csv.writer(buffer).writerow([cell(v) for v in values])
    back = [float(t) for t in next(csv.reader(io.StringIO(buffer.getvalue())))]
    assert back == [float(v) for v in values]
    digits = [cell(v).lstrip("-").split("e")[0].replace(".", "").lstrip("0") for v in values]
    assert max(len(d) for d in digits) <= 17


def test_sweep_toml_reads_back_the_scene_table():
    for name in ("axial-free", "transverse-rigid", "free-beam"):
        table, _ = read_scene_table(name)
        doc = {"paths": ["bodies.striker.mass"], "x": [float("inf"), 1e-300],
               "vary": {"bodies.striker.mass": {"values": [0.2, 0.3]}}, "table": table}
        assert tomllib.loads(toml_document(doc)) == doc


def test_a_torn_last_row_is_dropped_and_cut_off(tmp_path):
    paths = ["a"]
    out = store.Appender(tmp_path, paths)
    out.write([row_cells((1.0,), _row(0.5)), row_cells((2.0,), _row(0.6))])
    out.close()
    with open(tmp_path / store.RESULTS, "a") as fh:
        fh.write("3.0,0.7,,1,0.0001")               # a crash in the middle of a row
    torn = (tmp_path / store.RESULTS).read_bytes()
    rows = store.read_rows(tmp_path, paths)
    assert [r[:2] for r in rows] == [["1.0", "0.5"], ["2.0", "0.6"]]
    assert (tmp_path / store.RESULTS).read_bytes() == torn            # reading changes nothing
    stderr = io.StringIO()
    assert store.load_rows(tmp_path, paths, stderr) == rows           # a sweep about to append:
    assert (tmp_path / store.RESULTS).read_text().endswith("ok,\n")   # the torn row cut off
    assert stderr.getvalue() == ""                                    # a crash's trace, no news
    with pytest.raises(SceneError, match="columns"):
        store.read_rows(tmp_path, ["b"])


def test_a_folder_of_another_sweep_is_refused(tmp_path):
    meta = {"paths": ["a"], "table": {"x": 1}, "versions": {"numpy": "1"}}
    store.write_manifest(tmp_path, meta)
    store.check_resumable(tmp_path, meta)                # no results yet: anything goes
    (tmp_path / store.RESULTS).write_text("a\n")
    store.check_resumable(tmp_path, dict(meta))
    for key, other in (("paths", ["b"]), ("table", {"x": 2}), ("versions", {"numpy": "2"})):
        with pytest.raises(SceneError, match="--fresh") as err:
            store.check_resumable(tmp_path, {**meta, key: other})
        assert err.value.field == "--out"


def test_structured_table_types_and_missing_values():
    points = [(0.2, 1), (0.3, 2)]
    rows = [row_cells(points[0], _row(0.5)), row_cells(points[1], failed_row("x: bad\nvalue"))]
    table = structured(("m", "n"), points, rows)
    assert table.dtype["m"] == np.float64 and table.dtype["n"] == np.int64
    assert table["e"][0] == 0.5 and np.isnan(table["e"][1]) and np.isnan(table["e_reference_velocities"][0])
    assert list(table["impacts"]) == [1, 0] and list(table["status"]) == ["ok", "error"]
    assert table["message"][1] == "x: bad value"            # one line per CSV row
    columns = typed_columns(("m", "n"), rows)
    assert columns["n"] == [1, 2] and columns["e"] == [0.5, None]
    assert list(columns) == ["m", "n", *COLUMNS]


def test_batches_grow_to_the_target_time_but_leave_no_worker_idle():
    sizer = BatchSizer(slots=2, seconds=1.0)
    assert sizer.size(1000) == 1                       # nothing measured yet
    sizer.observe(1, 2.5)                              # a worker's first point: imports
    assert sizer.size(1000) == 1
    sizer.observe(4, 0.04)                             # then 10 ms a point
    assert sizer.size(1000) == 100
    assert sizer.size(40) == 20                        # the last 40 over 2 slots
    sizer.observe(2, None)                             # a failed batch tells nothing
    sizer.observe(50, 1.0)                             # 20 ms a point, twice:
    sizer.observe(50, 1.0)
    assert sizer.size(1000) == 50                      # only the last `slots` batches count


class _Stream(io.StringIO):
    def __init__(self, tty):
        super().__init__()
        self.tty = tty

    def isatty(self):
        return self.tty


def test_progress_is_a_bar_on_a_terminal_and_lines_in_a_log():
    assert type(reporter("auto", _Stream(True))) is Bar
    assert type(reporter("auto", _Stream(False))) is Lines
    assert type(reporter("quiet", _Stream(True))) is Quiet
    log = _Stream(False)
    lines = reporter("auto", log)
    lines.start(10, 4, "2 local processes")
    lines.advance(3, 1)
    lines.advance(3, 0)
    text = log.getvalue().splitlines()
    assert text[0] == "sweep: 10 points; 4 reused from the store, 6 to compute on 2 local processes"
    assert text[-1].startswith("sweep: 6/6 points computed, 1 errors")
    with pytest.raises(ValueError):
        reporter("loud")


def _interpolator(text):
    from scipy.interpolate import RegularGridInterpolator
    m = np.loadtxt(io.StringIO(text), delimiter=",", ndmin=2)      # docs/sweeps.md's line
    return (RegularGridInterpolator((m[:, 0],), m[:, 1]) if m.shape[1] == 2 and not np.isnan(m[0, 0])
            else RegularGridInterpolator((m[1:, 0], m[0, 1:]), m[1:, 1:]))


def test_map_csv_reproduces_the_grid_values():
    rng = np.random.default_rng(1)
    a, b = [0.3, 0.1, 0.2], [5.0, 1.0]                  # given unsorted, as --vary may be
    points = [(x, y) for x in a for y in b]
    e = rng.random(len(points))
    columns = {"a": [p[0] for p in points], "b": [p[1] for p in points], "e": list(e),
               "status": ["ok"] * len(points)}
    axes, grid = regular_grid(("a", "b"), columns)
    interpolate = _interpolator(map_csv_text(("a", "b"), axes, grid))
    assert list(interpolate(points)) == list(e)
    assert interpolate([[0.15, 3.0]])[0] == pytest.approx(np.mean(e[[2, 3, 4, 5]]), rel=1e-14)
    columns["status"][4] = "error"                      # (0.2, 5.0): no value there
    m = np.loadtxt(io.StringIO(map_csv_text(("a", "b"), *regular_grid(("a", "b"), columns))),
                   delimiter=",", ndmin=2)
    assert np.isnan(m[2, 2]) and np.isnan(m[0, 0]) and np.isfinite(m[1:, 1:]).sum() == 5
    one_axes, one = regular_grid(("a",), {"a": a, "e": [0.5, 0.7, 0.6], "status": ["ok"] * 3})
    assert list(_interpolator(map_csv_text(("a",), one_axes, one))([[0.1], [0.15], [0.3]])) == \
        pytest.approx([0.7, 0.65, 0.5], abs=0, rel=1e-15)


def test_axis_labels_carry_units():
    assert axis_label("bodies.striker.velocity.0") == "bodies.striker.velocity.0 (m/s)"
    assert axis_label("contacts.impact.stiffness") == "contacts.impact.stiffness (N/m^1.5)"
    assert axis_label("bodies.rod.modes.count") == "bodies.rod.modes.count (modes)"


def test_a_missing_folder_and_a_folder_without_a_manifest_are_told_apart(tmp_path):
    with pytest.raises(SceneError, match="no such folder"):
        store.read_manifest(tmp_path / "nowhere")
    with pytest.raises(SceneError, match="no sweep.toml here"):
        store.read_manifest(tmp_path)
