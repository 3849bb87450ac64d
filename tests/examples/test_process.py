"""The `fem-impact` process under stress: signals during an export, unwritable stdout,
meshio's own exit on an unreadable mesh. Each case runs the CLI in a fresh interpreter
(a signal or an exit must be seen from outside)."""

import os
import shutil
import signal
import subprocess
import sys
import textwrap

import pytest

from child_signals import default_sigint

from fem_impact.modal.fe_mesh import MESH_DIR

pytestmark = pytest.mark.example
SCENE = ["run", "axial-rigid", "--set", "bodies.rod.modes.count=4"]

# Runs the CLI with the VTK writer patched to send `signal` to its own process after the
# third frame: the signal then arrives mid-export, at a known point.
SIGNAL_MID_EXPORT = textwrap.dedent("""
    import os, signal, sys
    from fem_impact import cli
    from fem_impact.compare.export import vtk
    real, calls = vtk._write_vtu, []
    def write(path, mesh, field_data=None):
        real(path, mesh, field_data)
        calls.append(path)
        if len(calls) == 3:
            os.kill(os.getpid(), getattr(signal, sys.argv[1]))
    vtk._write_vtu = write
    sys.exit(cli.main(sys.argv[2:]))
""")


def _run(argv, **kw):
    return subprocess.run([sys.executable, *argv], capture_output=True, text=True,
                          timeout=120, preexec_fn=default_sigint, **kw)


@pytest.mark.parametrize("name, code, words", [("SIGTERM", 128 + signal.SIGTERM, ""),
                                               ("SIGINT", 130, "fem-impact: interrupted")])
def test_a_signal_during_vtk_export_leaves_nothing_behind(tmp_path, name, code, words):
    """SIGTERM used to kill the process outright and leave the hidden `.vtk.XXXX.tmp/`
    folder; now it exits with 128 + 15 after removing it, and Ctrl-C exits with 130 and
    one line."""
    target = tmp_path / "vtk"
    out = _run(["-c", SIGNAL_MID_EXPORT, name, *SCENE, "--vtk", str(target)])
    assert out.returncode == code, out.stderr
    assert out.stderr.strip() == words and out.stdout == ""
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
@pytest.mark.parametrize("args", [["scenes"], SCENE + ["--json"]])
def test_stdout_on_a_full_device_is_one_line_and_exit_1(args):
    with open("/dev/full", "w") as full:
        out = subprocess.run([sys.executable, "-m", "fem_impact.cli", *args], stdout=full,
                             stderr=subprocess.PIPE, text=True, timeout=120)
    assert out.returncode == 1
    assert out.stderr == "fem-impact: error: cannot write the output: No space left on device\n"


@pytest.mark.parametrize("size", [0, 300], ids=["empty", "truncated"])
def test_an_unreadable_mesh_is_bad_input_and_keeps_stdout_clean(tmp_path, size):
    """meshio prints its readers' errors to stdout and calls exit(1) on an empty file or
    on the shipped rod mesh cut after 300 bytes: neither may reach the user, whose stdout
    may be a --json document."""
    mesh = tmp_path / "rod.vtk"
    mesh.write_bytes((MESH_DIR / "rod-1.5m.vtk").read_bytes()[:size])
    out = _run(["-m", "fem_impact.cli", *SCENE, "--json", "--set", 'bodies.rod.modes.source="fe"',
                "--set", f'bodies.rod.modes.mesh="{mesh}"'])
    assert out.returncode == 2 and out.stdout == ""
    assert out.stderr.startswith("fem-impact: error: bodies.rod.modes: mesh ")
    assert "could not be read by meshio" in out.stderr and len(out.stderr.splitlines()) == 1


SIGTERM_MID_REPORT = textwrap.dedent("""
    import os, signal, sys, time
    from fem_impact import cli
    from fem_impact.compare.report import build
    def compute(*args, **kwargs):
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(60)
    build.compute = compute
    sys.exit(cli.main(sys.argv[1:]))
""")


def test_sigterm_during_a_report_leaves_nothing_behind(tmp_path):
    """The report is built in a hidden temporary folder beside --out, like the VTK frames."""
    out = _run(["-c", SIGTERM_MID_REPORT, "report", "axial-rigid", "--quick",
                "--out", str(tmp_path / "report")])
    assert out.returncode == 128 + signal.SIGTERM, out.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0 or not shutil.which("mount"),
                    reason="a 64 kB tmpfs needs root")
def test_vtk_export_on_a_full_disk(tmp_path):
    """A real ENOSPC (the writer is also tested with a patched failure in test_export.py):
    exit 2 with one line naming --vtk, and nothing half-written on the disk."""
    disk = tmp_path / "disk"
    disk.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(disk)],
                      capture_output=True).returncode != 0:
        pytest.skip("mount refused (no CAP_SYS_ADMIN)")
    try:
        out = _run(["-m", "fem_impact.cli", *SCENE, "--vtk", str(disk / "vtk")])
        assert out.returncode == 2 and out.stdout == ""
        assert out.stderr.startswith("fem-impact: error: --vtk: could not write the VTK files")
        assert "No space left on device" in out.stderr and len(out.stderr.splitlines()) == 1
        assert list(disk.iterdir()) == []
    finally:
        subprocess.run(["umount", str(disk)], capture_output=True)
