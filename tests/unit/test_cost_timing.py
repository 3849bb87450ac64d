"""Timing helpers of compare/convergence/cost.py: candidates timed in turn, child processes'
CPU counted (what is measured, never how fast)."""

import sys

import pytest

from fem_impact.compare.convergence import cost


def test_alternating_times_each_candidate_in_turn_and_keeps_results():
    order = []
    calls = {name: (lambda name=name: order.append(name) or name) for name in ("a", "b", "c")}
    out = cost.alternating(calls, repeats=3, min_time=0.0)
    assert order == ["a", "b", "c"] * 3                   # one call a round each, in turn
    assert {k: t.result for k, t in out.items()} == {"a": "a", "b": "b", "c": "c"}
    assert all(t.cpu >= 0 and t.wall >= 0 for t in out.values())


def test_timed_call_repeats_until_min_time():
    count = []
    cost.timed_call(lambda: count.append(1), repeats=1, min_time=0.01)
    assert len(count) >= 2                                 # a no-op lasts far less than 10 ms


@pytest.mark.timeout(60)
def test_child_cost_counts_the_child_and_raises_on_failure():
    cpu, wall = cost.child_cost([sys.executable, "-c", "sum(range(3_000_000))"])
    assert cpu > 0 and wall > 0
    with pytest.raises(Exception):
        cost.child_cost([sys.executable, "-c", "raise SystemExit(3)"])
