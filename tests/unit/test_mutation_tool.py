"""tools/mutation_test.py: what counts as a catch (a timed-out test is not one)."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))
from mutation_test import outcome  # noqa: E402

SUMMARY = "=========================== short test summary info ============================\n"
TIMED_OUT = "FAILED tests/a.py::test_slow - Failed: Timeout (>120.0s) from pytest-timeout.\n"
FAILED = "FAILED tests/b.py::test_e - assert 0.58 == 0.6 ± 1.0e-07\n"
THREAD = "\n+++++++++++++++++++++++++++++++++++ Timeout ++++++++++++++++++++++++++++++++++++\n"


@pytest.mark.parametrize("code, output, status, test", [
    (1, SUMMARY + FAILED + "1 failed in 3.0s\n", "caught", "tests/b.py::test_e"),
    (1, SUMMARY + TIMED_OUT + "1 failed in 120.3s\n", "timed out", "tests/a.py::test_slow"),
    (1, SUMMARY + TIMED_OUT + FAILED + "2 failed\n", "caught", "tests/b.py::test_e"),
    (1, "tests/a.py ." + THREAD + "~~ Stack of MainThread ~~\n", "timed out",
     "a test (pytest-timeout killed the run)"),
    (None, "", "timed out", "> 600 s (--timeout)"),
    (0, "5 passed\n", "missed", ""),
    (2, "ERROR collecting tests/c.py\n", "caught", "ERROR collecting tests/c.py"),
    (4, "ERROR: usage\n", "error", "ERROR: usage"),
])
def test_outcome_of_a_mutant(code, output, status, test):
    assert outcome(code, output, True, 600.0) == (status, test)


def test_a_baseline_that_times_out_does_not_pass():
    assert outcome(1, SUMMARY + TIMED_OUT, False, 600.0)[0] == "timed out"
    assert outcome(1, SUMMARY + FAILED, False, 600.0)[0] == "FAILED"
