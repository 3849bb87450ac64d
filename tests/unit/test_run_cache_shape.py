"""A runs.json that is valid JSON but not what `RunCache.save` wrote is treated like an
unreadable one (rebuilt), and a record that does not match its digest is dropped and
computed again: the report never crashes on what it reads from its cache."""

from __future__ import annotations

import json

import pytest

from fem_impact.compare.convergence.runs import RunCache, read_records
from fem_impact.compare.references import continuum
from fem_impact.compare.report.cache import Artifacts

pytestmark = pytest.mark.timeout(60)

RUN = {"count": 8, "e": 0.58, "wall_time_s": 0.1, "energy_error": 1e-9, "steps": 40,
       "source": "analytic", "element": None, "elements": None, "rtol": 1e-8,
       "method": "DOP853", "key": "ae1d8dc7ddeae85d8ab3", "e_spread": 0.0}
REF = {"route": "wave", "e_inf": 0.58, "error_estimate": 1e-9, "detail": "d", "wall_time_s": 1.0}
HISTORY = {"value": {"result": {"e": 0.58}, "history": {"t": [0.0, 1.0]}}}


def _store(tmp_path):
    path = tmp_path / "runs.json"
    cache = RunCache(path)
    for key, record in (("ae1d8dc7ddeae85d8ab3", RUN), ("ref-1", REF), ("history-1", HISTORY)):
        cache.put(key, record)
    cache.save()
    return path


def _edit(path, change):
    data = json.loads(path.read_text())
    change(data["runs"])
    path.write_text(json.dumps(data))


@pytest.mark.parametrize("text", ["[]", "null", "5", '"runs"', '{"runs": 5}', '{"runs": []}',
                                  '{"runs": {"k": {}}, "digests": []}', "[" * 100_000])
def test_a_store_of_the_wrong_shape_is_rebuilt(tmp_path, text):
    path = tmp_path / "runs.json"
    path.write_text(text)
    cache = RunCache(path)
    assert cache.runs == {}
    cache.put("k", {"e": 0.5})
    cache.save()                                    # the merge reads it again: no crash
    assert RunCache(path).runs == {"k": {"e": 0.5}}


def test_the_testers_shapes_of_a_real_store_are_rebuilt(tmp_path):
    path = _store(tmp_path)
    assert len(RunCache(path).runs) == 3
    for text in ("[]", "null", '{"runs": 5}'):
        path.write_text(text)
        assert RunCache(path).runs == {}


@pytest.mark.parametrize("change", [
    lambda runs: runs.update({"ref-1": "x"}),                            # a record replaced
    lambda runs: runs.update({"ref-1": {}}),                             # a record emptied
    lambda runs: runs.update({"ref-1": dict.fromkeys(REF, "x")}),        # its fields strings
    lambda runs: runs["ref-1"].pop("detail"),
])
def test_a_malformed_record_is_dropped_and_the_others_kept(tmp_path, change):
    path = _store(tmp_path)
    _edit(path, change)
    assert set(RunCache(path).runs) == {"ae1d8dc7ddeae85d8ab3", "history-1"}


def test_every_record_edited_like_the_tester_did_is_recomputed_not_crashed_on(tmp_path):
    path = _store(tmp_path)
    _edit(path, lambda runs: runs.update({k: dict.fromkeys(r, "x") for k, r in runs.items()}))
    cache = RunCache(path)
    assert cache.get("ae1d8dc7ddeae85d8ab3") is None
    assert continuum._cached(cache, "ref-1", lambda: REF).e_inf == 0.58
    store = Artifacts(cache)
    assert store.get("scene runs", "history-1", lambda: HISTORY["value"]) == HISTORY["value"]
    assert store.stats["scene runs"] == {"reused": 0, "computed": 1}
    _edit(path, lambda runs: runs.update({k: {} for k in runs}))
    assert RunCache(path).runs == {}


def test_a_store_without_digests_is_rebuilt_and_written_with_them(tmp_path):
    """An earlier version's runs.json (no digests): its records are computed again once."""
    path = tmp_path / "runs.json"
    path.write_text(json.dumps({"version": "0.3.0", "runs": {"ref-1": REF}}))
    cache = RunCache(path)
    assert cache.runs == {}
    cache.put("ref-1", REF)
    cache.save()
    assert RunCache(path).runs == {"ref-1": REF}


def test_the_merge_on_save_does_not_take_in_a_malformed_record(tmp_path):
    path = _store(tmp_path)
    mine = RunCache(path)
    _edit(path, lambda runs: runs.update({"ref-2": {"route": 5}}))    # written by someone else
    mine.put("ref-3", REF)
    mine.save()
    assert set(read_records(path)) == {"ae1d8dc7ddeae85d8ab3", "ref-1", "history-1", "ref-3"}
    assert "ref-2" not in json.loads(path.read_text())["runs"]


def test_a_record_that_is_not_an_object_is_dropped_even_with_its_digest(tmp_path):
    """Every reader of the cache takes a record for a dict (ModeRun(**record), record["value"])."""
    from fem_impact.compare.convergence.runs import record_digest
    path = tmp_path / "runs.json"
    path.write_text(json.dumps({"runs": {"k": [1], "ref-1": REF}, "digests": {
        "k": record_digest(json.dumps([1])), "ref-1": record_digest(json.dumps(REF))}}))
    assert RunCache(path).runs == {"ref-1": REF}


def test_a_named_pipe_in_place_of_the_store_is_not_read(tmp_path):
    """Reading a FIFO would wait for a writer for ever."""
    import os
    os.mkfifo(tmp_path / "runs.json")
    assert RunCache(tmp_path / "runs.json").runs == {}
