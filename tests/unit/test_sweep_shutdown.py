"""A sweep on a Dask LocalCluster ends without the nannies' shutdown warnings, and
only the shutdown is quietened (fem_impact/sweeps/backends.py)."""

import logging

from fem_impact.sweeps.backends import Backend, InlineExecutor

NANNY = logging.getLogger("distributed.nanny")


def test_closing_the_cluster_holds_back_the_nanny_warning(caplog):
    def close_cluster():                 # what LocalCluster.close logs on a loaded machine
        NANNY.warning("Worker process still alive after 3.2 seconds, killing")
    caplog.set_level(logging.WARNING)
    Backend(InlineExecutor(), 1, "test", [close_cluster]).close()
    assert not [r for r in caplog.records if r.name == "distributed.nanny"]
    NANNY.warning("a warning while the sweep runs")       # outside the shutdown: shown
    assert [r.getMessage() for r in caplog.records] == ["a warning while the sweep runs"]


def test_an_error_at_shutdown_still_shows(caplog):
    caplog.set_level(logging.WARNING)
    Backend(InlineExecutor(), 1, "test", [lambda: NANNY.error("worker lost")]).close()
    assert [r.getMessage() for r in caplog.records] == ["worker lost"]
