"""Output files are regular files only (docs/outputs.md): a device, FIFO, socket or folder
at the target is refused before the run, a symbolic link is written through, the mode of
a replaced file is kept, and SIGTERM or SIGHUP mid-write leaves no temporary file.

Device nodes are made in tmp_path (never a real /dev path) and are never opened."""

import os
import signal
import socket
import stat
import subprocess
import sys
import textwrap

import pytest

from fem_impact import cli
from fem_impact.outputs.atomic import atomic_path, check_output_dir, check_output_file, write_text
from fem_impact.errors import SceneError

pytestmark = pytest.mark.timeout(60)
RUN = ["run", "axial-free", "--set", "bodies.rod.modes.count=2", "-q"]


def _fifo(tmp_path):
    path = tmp_path / "pipe"
    os.mkfifo(path)
    return path, "a named pipe (FIFO)"


def _device(tmp_path):
    """A character device like /dev/null (major 1, minor 3), made here: needs root."""
    path = tmp_path / "null"
    try:
        os.mknod(path, stat.S_IFCHR | 0o666, os.makedev(1, 3))
    except (PermissionError, AttributeError):
        pytest.skip("making a device node needs root")
    return path, "a character device"


def _socket(tmp_path):
    path = tmp_path / "sock"
    server = socket.socket(socket.AF_UNIX)
    server.bind(str(path))
    server.close()                      # the socket file stays
    return path, "a socket"


def _kind(path):
    return stat.S_IFMT(os.lstat(path).st_mode)


@pytest.mark.parametrize("make", [_fifo, _device, _socket])
@pytest.mark.parametrize("option, name", [("--csv", ""), ("--plot", ".png")])
def test_a_special_file_is_refused_before_the_run(tmp_path, capsys, monkeypatch, make, option, name):
    special, words = make(tmp_path)
    if name:                            # --plot needs a figure suffix: a link named .png
        os.symlink(special, tmp_path / "out.png")
    target = tmp_path / "out.png" if name else special
    kind = _kind(special)
    monkeypatch.setattr("fem_impact.simulate", lambda scene: pytest.fail("simulated"))
    assert cli.main(RUN + [option, str(target)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"fem-impact: error: {option}: ") and words in err
    assert len(err.splitlines()) == 1
    assert _kind(special) == kind                       # left as it was
    assert sorted(os.listdir(tmp_path)) == sorted([special.name] + (["out.png"] if name else []))


def test_the_helper_refuses_at_write_time_too(tmp_path):
    """A target that became a FIFO after the early check is still not replaced."""
    path, _ = _fifo(tmp_path)
    with pytest.raises(SceneError, match="FIFO") as info:
        with atomic_path(path, "--csv") as tmp:
            tmp.write_text("x")
    assert info.value.field == "--csv" and stat.S_ISFIFO(os.lstat(path).st_mode)
    assert os.listdir(tmp_path) == ["pipe"]


def test_a_symlink_is_written_through_and_stays(tmp_path, capsys):
    real = tmp_path / "data" / "real.csv"
    real.parent.mkdir()
    real.write_text("old\n")
    os.chmod(real, 0o640)
    link = tmp_path / "link.csv"
    os.symlink(os.path.relpath(real, tmp_path), link)
    assert check_output_file(link, "--csv") == real
    assert cli.main([a for a in RUN if a != "-q"] + ["--csv", str(link)]) == 0
    assert f"wrote {link} (a link to {real}): " in capsys.readouterr().err
    assert link.is_symlink() and os.readlink(link) == "data/real.csv"
    assert real.read_text().startswith("t_s,") and stat.S_IMODE(real.stat().st_mode) == 0o640
    assert sorted(os.listdir(tmp_path)) == ["data", "link.csv"] and os.listdir(real.parent) == ["real.csv"]


def test_a_dangling_symlink_creates_its_target(tmp_path):
    link = tmp_path / "link.txt"
    os.symlink("made.txt", link)
    write_text(link, "x\n")
    assert link.is_symlink() and (tmp_path / "made.txt").read_text() == "x\n"
    os.symlink("loop", tmp_path / "loop")
    with pytest.raises(SceneError) as info:
        check_output_file(tmp_path / "loop", "--csv")
    assert info.value.field == "--csv"


@pytest.mark.parametrize("mode", [0o600, 0o640, 0o664, 0o755])
def test_a_replaced_file_keeps_its_mode(tmp_path, mode):
    path = tmp_path / "kept.txt"
    path.write_text("old")
    os.chmod(path, mode)
    old = os.umask(0o077)                   # a new file would get 0600
    try:
        write_text(path, "new")
    finally:
        os.umask(old)
    assert path.read_text() == "new" and stat.S_IMODE(path.stat().st_mode) == mode


def test_output_folders_follow_links_and_refuse_files(tmp_path):
    real = tmp_path / "frames"
    real.mkdir()
    os.symlink(real, tmp_path / "link")
    assert check_output_dir(tmp_path / "link", "--vtk") == real
    path, _ = _fifo(tmp_path)
    with pytest.raises(SceneError, match="not a directory") as info:
        check_output_dir(path, "--vtk")
    assert info.value.field == "--vtk"
    with pytest.raises(SceneError, match="does not exist"):
        check_output_dir(tmp_path / "no" / "frames", "--vtk")


def test_a_report_folder_given_as_a_link_is_the_folder_it_points_at(tmp_path):
    from fem_impact.compare.report.build import check_out_dir
    real = tmp_path / "report"
    real.mkdir()
    os.symlink(real, tmp_path / "link")
    assert check_out_dir(tmp_path / "link") == real


# A run whose figure (or table) writer is made to send `signal` to its own process after
# writing half of the temporary file: the signal arrives mid-write, at a known point.
SIGNAL_MID_WRITE = textwrap.dedent("""
    import os, signal, sys
    import numpy
    from matplotlib.figure import Figure
    from fem_impact import cli
    def half_then_signal(fname):
        with open(fname, "w") as fh:
            fh.write("partial")
        os.kill(os.getpid(), getattr(signal, sys.argv[1]))
        raise AssertionError("the signal did not stop the writer")
    Figure.savefig = lambda self, fname, *args, **kwargs: half_then_signal(fname)
    numpy.savetxt = lambda fname, *args, **kwargs: half_then_signal(fname)
    sys.exit(cli.main(sys.argv[2:]))
""")



@pytest.mark.parametrize("name", ["SIGTERM", "SIGHUP"])
@pytest.mark.parametrize("option, file", [("--plot", "p.png"), ("--csv", "t.csv")])
def test_a_signal_during_a_write_leaves_the_old_file_and_no_temporary(tmp_path, name, option, file):
    pytest.importorskip("matplotlib")
    target = tmp_path / file
    target.write_text("old")
    out = subprocess.run([sys.executable, "-c", SIGNAL_MID_WRITE, name, *RUN, option, str(target)],
                         capture_output=True, text=True, timeout=50,
                         preexec_fn=lambda: signal.signal(signal.SIGHUP, signal.SIG_DFL))
    assert out.returncode == 128 + getattr(signal, name), out.stderr
    assert os.listdir(tmp_path) == [file] and target.read_text() == "old"


def test_a_folder_built_beside_its_target_gets_the_target_mode(tmp_path):
    """Report and VTK folders are built in a hidden folder and renamed into place:
    mkdtemp's 0700 would make a replaced or new folder private."""
    from fem_impact.outputs.atomic import temp_dir_beside
    old = os.umask(0o022)
    try:
        new = temp_dir_beside(tmp_path / "absent", ".absent.")
        (tmp_path / "kept").mkdir()
        os.chmod(tmp_path / "kept", 0o750)
        kept = temp_dir_beside(tmp_path / "kept", ".kept.")
    finally:
        os.umask(old)
    assert stat.S_IMODE(new.stat().st_mode) == 0o755
    assert stat.S_IMODE(kept.stat().st_mode) == 0o750


@pytest.mark.parametrize("option, value, words", [
    ("--csv", "", "is not a file name"), ("--plot", "", "is not a file name"),
    ("--csv", "series.csv/", "is not a file name"), ("--vtk", "", "is empty"),
])
def test_an_empty_name_or_a_folders_name_is_refused_before_the_run(tmp_path, capsys, monkeypatch,
                                                                    option, value, words):
    """They were ignored ("" wrote nothing, exit 0) or taken as another ("x.csv/" wrote x.csv)."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr("fem_impact.simulate", lambda scene: pytest.fail("simulated"))
    assert cli.main(RUN + [option, value]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"fem-impact: error: {option}: ") and words in err
    assert os.listdir(tmp_path) == []


def test_an_output_onto_the_scene_file_or_onto_another_output_is_refused(tmp_path, capsys, monkeypatch):
    """`run mine.toml --csv mine.toml` overwrote the scene with the series; `--csv a.png
    --plot a.png` wrote both to one file. A link to the scene is the scene."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr("fem_impact.simulate", lambda scene: pytest.fail("simulated"))
    from fem_impact.scene.loading import builtin_scene_text
    scene = tmp_path / "mine.toml"
    scene.write_text(builtin_scene_text("axial-free"))
    (tmp_path / "link.csv").symlink_to(scene)
    cases = [(["--csv", "mine.toml"], "--csv", "the scene file"), (["--csv", "link.csv"], "--csv", "the scene file"),
             (["--csv", "same.png", "--plot", "same.png"], "--plot", "the file of --csv")]
    for extra, option, words in cases:
        assert cli.main(["run", "mine.toml", "-q"] + extra) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"fem-impact: error: {option}: ") and words in err, err
    assert scene.read_text() == builtin_scene_text("axial-free")
    assert sorted(os.listdir(tmp_path)) == ["link.csv", "mine.toml"]
