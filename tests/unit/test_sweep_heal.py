"""A sweep's store that cannot crash a sweep (docs/outputs.md): unreadable rows are dropped
and recomputed with one line on stderr, nothing is cut before all was checked, the files
keep their modes, a FIFO in the folder is refused, and one sweep at a time holds --out.

Each sweep here is 4 points of a 2-mode scene run in this process (about 0.1 s)."""

import os
import signal
import stat
import subprocess
import sys

import pytest

import fem_impact
from fem_impact import cli
from fem_impact.errors import SceneError
from fem_impact.sweeps import store
from fem_impact.sweeps.lock import LOCK, locked

pytestmark = pytest.mark.timeout(60)
PATH = "bodies.striker.velocity.0"
VALUES = [1.0, 2.0, 3.0, 4.0]
FEW_MODES = "bodies.rod.modes.count=2"
SWEEP = ["sweep", "axial-free", "--set", FEW_MODES, "--vary", f"{PATH}=1,2,3,4", "--jobs", "1"]


def _sweep(folder, **kw):
    return fem_impact.sweep("axial-free", {PATH: VALUES}, overrides=[FEW_MODES], out=folder,
                            jobs=1, **kw)


@pytest.fixture
def stored(tmp_path):
    """A finished 4-point store: (folder, its results.csv lines, the first table)."""
    folder = tmp_path / "store"
    table = _sweep(folder)
    return folder, (folder / store.RESULTS).read_text().splitlines(keepends=True), table


def _cells(line):
    return line.rstrip("\n").split(",")


def _damage_rows(lines):
    """Row 1: a result that is not a number; row 2: a cell too few; row 3: bytes that
    are not UTF-8 in the message; row 4 kept."""
    bad_number = _cells(lines[1])
    bad_number[1] = "abc"
    rows = [",".join(bad_number) + "\n", lines[2].rsplit(",", 2)[0] + "\n"]
    text = (lines[0] + "".join(rows)).encode() + lines[3].encode()[:-1] + b"\xff\xfe\n"
    return text + lines[4].encode()


def test_unreadable_rows_are_dropped_and_recomputed(stored, capsys):
    folder, lines, first = stored
    (folder / store.RESULTS).write_bytes(_damage_rows(lines))
    os.chmod(folder / store.RESULTS, 0o640)
    os.chmod(folder / store.MANIFEST, 0o604)
    capsys.readouterr()
    table = _sweep(folder)
    err = capsys.readouterr().err.splitlines()
    assert err == [f"fem-impact sweep: {folder / store.RESULTS}: dropped 3 unreadable row(s) "
                   "(1 with a result that is not a number, 1 with the wrong number of cells, "
                   "1 not UTF-8); their points are computed again"]
    assert list(table["e"]) == pytest.approx(list(first["e"]), rel=1e-12)   # same runs again
    assert list(table["wall_time_s"][3:]) == list(first["wall_time_s"][3:])  # row 4 reused
    assert all(table["wall_time_s"][:3] != first["wall_time_s"][:3])         # rows 1-3 not
    assert len(store.scan(folder, [PATH]).rows) == 4 and not store.scan(folder, [PATH]).dropped
    assert stat.S_IMODE((folder / store.RESULTS).stat().st_mode) == 0o640
    assert stat.S_IMODE((folder / store.MANIFEST).stat().st_mode) == 0o604
    pq = pytest.importorskip("pyarrow.parquet")
    assert pq.read_table(folder / store.PARQUET).to_pydict()["e"] == list(table["e"])


@pytest.mark.parametrize("status", ["okay", ""])
def test_a_row_with_an_unknown_status_is_dropped(stored, status, capsys):
    folder, lines, _ = stored
    row = _cells(lines[2])
    row[-2] = status
    (folder / store.RESULTS).write_text("".join(lines[:2]) + ",".join(row) + "\n" + "".join(lines[3:]))
    capsys.readouterr()
    _sweep(folder)
    assert "dropped 1 unreadable row(s) (1 with an unknown status)" in capsys.readouterr().err


def test_a_store_that_fails_its_check_is_not_changed(stored):
    """A header that is not this sweep's (here: not even UTF-8) refuses the sweep, and the
    file is left byte for byte as it was: nothing is cut before all was read."""
    folder, lines, _ = stored
    damaged = b"\xff" + "".join(lines).encode() + b"5.0,0.7,,1"      # a torn last row too
    (folder / store.RESULTS).write_bytes(damaged)
    with pytest.raises(SceneError, match="not UTF-8") as info:
        _sweep(folder)
    assert info.value.field == "--out"
    assert (folder / store.RESULTS).read_bytes() == damaged
    assert sorted(os.listdir(folder)) == sorted([store.RESULTS, store.MANIFEST, store.PARQUET])


def test_a_special_file_in_the_store_is_refused_before_computing(tmp_path, capsys, monkeypatch):
    folder = tmp_path / "store"
    folder.mkdir()
    os.mkfifo(folder / store.RESULTS)            # reading it would block the sweep forever
    monkeypatch.setattr("fem_impact.simulate", lambda scene: pytest.fail("simulated"))
    assert cli.main(SWEEP + ["--out", str(folder)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("fem-impact: error: --out: ") and "FIFO" in err
    (folder / store.RESULTS).unlink()
    (tmp_path / "file").write_text("x")
    assert cli.main(SWEEP + ["--out", str(tmp_path / "file")]) == 2
    assert "--out" in capsys.readouterr().err and (tmp_path / "file").read_text() == "x"


def test_a_second_sweep_on_the_same_out_is_refused(tmp_path, capsys):
    folder = tmp_path / "store"
    with locked(folder):
        with pytest.raises(SceneError, match=f"in use by another sweep \\(process {os.getpid()}\\)") as info:
            _sweep(folder)
        assert info.value.field == "--out" and os.listdir(folder) == [LOCK]
    assert not folder.exists()                   # made for the lock only: removed again
    table = _sweep(folder)
    assert list(table["status"]) == ["ok"] * 4 and LOCK not in os.listdir(folder)


HOLD = ("import sys; from fem_impact.sweeps.lock import locked\n"
        "with locked(sys.argv[1]):\n    print('held', flush=True); sys.stdin.read()")


def _holder(folder):
    child = subprocess.Popen([sys.executable, "-c", HOLD, str(folder)], stdin=subprocess.PIPE,
                             stdout=subprocess.PIPE, text=True)
    assert child.stdout.readline() == "held\n"
    return child


def test_a_sweep_in_another_process_holds_the_folder_until_it_ends(stored, capsys):
    folder, lines, first = stored
    child = _holder(folder)
    try:
        assert cli.main(SWEEP + ["--out", str(folder)]) == 2
        err = capsys.readouterr().err
        assert f"--out: {folder} is in use by another sweep (process {child.pid})" in err
        assert (folder / store.RESULTS).read_text() == "".join(lines)      # untouched
    finally:
        child.stdin.close()
        child.wait(timeout=30)
        child.stdout.close()
    assert cli.main(SWEEP + ["--out", str(folder), "--quiet"]) == 0
    assert sorted(os.listdir(folder)) == sorted([store.RESULTS, store.MANIFEST, store.PARQUET])


def test_a_killed_sweep_does_not_keep_the_folder(stored):
    """The kernel releases a flock when its holder dies; the stale file is taken over."""
    folder, _, first = stored
    child = _holder(folder)
    child.send_signal(signal.SIGKILL)
    child.wait(timeout=30)
    child.stdin.close()
    child.stdout.close()
    assert (folder / LOCK).exists()
    table = _sweep(folder)
    assert list(table["wall_time_s"]) == list(first["wall_time_s"])       # all reused
    assert not (folder / LOCK).exists()


# A sweep whose points take 0.3 s each and that says on stdout when it starts one: the
# second sweep below then surely starts while the first is computing.
SLOW_SWEEP = ("import sys, time\nimport fem_impact\nfrom fem_impact import cli\n"
              "real = fem_impact.simulate\n"
              "def slow(scene):\n    print('computing', flush=True)\n    time.sleep(0.3)\n"
              "    return real(scene)\n"
              "fem_impact.simulate = slow\nsys.exit(cli.main(sys.argv[1:]))")


def test_two_sweeps_on_one_out_compute_each_point_once(tmp_path, capsys):
    folder = tmp_path / "store"
    first = subprocess.Popen([sys.executable, "-c", SLOW_SWEEP, *SWEEP, "--out", str(folder)],
                             stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        assert first.stdout.readline() == "computing\n"
        assert cli.main(SWEEP + ["--out", str(folder)]) == 2
        assert f"in use by another sweep (process {first.pid})" in capsys.readouterr().err
        out, _ = first.communicate(timeout=50)
    finally:
        first.kill()
        first.wait(timeout=30)
        first.stdout.close()
    assert first.returncode == 0
    assert out.count("computing") == 3 and "4 points: 4 computed, 0 reused" in out
    assert cli.main(SWEEP + ["--out", str(folder)]) == 0
    assert "4 points: 0 computed, 4 reused" in capsys.readouterr().out
