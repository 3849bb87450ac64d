"""The accuracy/cost benchmark runs end to end (it prints figures; nothing is timed here)."""

import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.example
SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "accuracy_cost.py"


def test_benchmark_prints_its_tables():
    out = subprocess.run([sys.executable, str(SCRIPT), "--scenes", "axial-rigid", "--quick",
                          "--repeats", "1"], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "time ratio" in out.stdout and "cost of modes" in out.stdout
    assert "DOP853 rtol 1e-09" in out.stdout          # the scene's own defaults, named
