"""A damaged compiled-kernel cache is removed and rebuilt with one line on stderr.

No kernel is compiled here: a two-line function in a module of its own (cached by numba
beside it, in tmp_path) goes through the same guard, `cache_heal.heal_on_load`, that
`jit.compiled_entry` puts on the kernel's entry."""

import importlib.util
import io
import pickle
import random

import pytest

from fem_impact.solvers.kernel import cache_heal, jit

pytestmark = [pytest.mark.skipif(not jit.numba_available(), reason="numba is not installed"),
              pytest.mark.timeout(60)]

SOURCE = "def add(a, b):\n    return a + b\n"


def _fresh_dispatcher(folder, stream=None, heal=True):
    """A new dispatcher of the same function, as a new process would make (it loads
    from the disk cache on its first call)."""
    import numba
    spec = importlib.util.spec_from_file_location("tiny_cached", folder / "tiny_cached.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    dispatcher = numba.njit(cache=True)(module.add)
    return cache_heal.heal_on_load(dispatcher, stream) if heal else dispatcher


@pytest.fixture
def cached(tmp_path):
    (tmp_path / "tiny_cached.py").write_text(SOURCE)
    first = _fresh_dispatcher(tmp_path)
    assert first(1, 2) == 3
    files = cache_heal.cache_files(first._cache._cache_file)
    assert [p.suffix for p in files] == [".nbi", ".nbc"]
    second = _fresh_dispatcher(tmp_path)
    assert second(2, 3) == 5 and second.stats.cache_hits      # the cache works
    return tmp_path, files


def _truncate_data(index, data):
    data.write_bytes(data.read_bytes()[:40])


def _random_index(index, data):
    index.write_bytes(random.Random(16).randbytes(256))      # seeded: one damage every run


def _empty_index(index, data):
    index.write_bytes(b"")


@pytest.mark.parametrize("damage", [_truncate_data, _random_index, _empty_index])
def test_an_unreadable_cache_is_removed_and_rebuilt(cached, damage):
    folder, (index, data) = cached
    damage(index, data)
    with pytest.raises(Exception) as raw:           # what numba alone does: a traceback
        _fresh_dispatcher(folder, heal=False)(1, 2)
    assert not isinstance(raw.value, AssertionError)
    stream = io.StringIO()
    healed = _fresh_dispatcher(folder, stream)
    assert healed(1, 2) == 3 and not healed.stats.cache_hits   # compiled again
    lines = stream.getvalue().splitlines()
    assert len(lines) == 1 and "cache could not be read" in lines[0]
    assert data.name in lines[0] and index.name in lines[0] and str(index.parent) in lines[0]
    again = _fresh_dispatcher(folder, stream)
    assert again(1, 2) == 3 and again.stats.cache_hits          # the rebuilt cache loads
    assert len(stream.getvalue().splitlines()) == 1


def test_the_notice_is_one_line_whatever_the_error_says(tmp_path):
    """An unpickler's message can hold a newline (numba's cache index is a pickle): the
    notice is still one line on stderr."""
    stream = io.StringIO()
    error = pickle.UnpicklingError("A load persistent id instruction was encountered,\nbut no "
                                   "persistent_load function was specified.")
    cache_heal._notice(error, [tmp_path / "a.nbi"], tmp_path, stream)
    lines = stream.getvalue().splitlines()
    assert len(lines) == 1 and "encountered, but no" in lines[0] and "a.nbi" in lines[0]


def test_a_readable_cache_is_left_alone_and_errors_of_the_code_propagate(cached):
    folder, files = cached
    stream = io.StringIO()
    healed = _fresh_dispatcher(folder, stream)
    assert healed(1.5, 2) == 3.5                    # a new signature: compiled, not healed
    with pytest.raises(Exception):                  # numba's typing error, not a cache miss
        healed("a", 1)
    assert stream.getvalue() == "" and all(p.exists() for p in files)


def test_the_kernel_entries_are_guarded(monkeypatch):
    """`compiled_entry` and `compiled_function` wrap what they compile without compiling it
    (numba compiles lazily); the linear core is numba's dispatcher with FEM_IMPACT_AOT=0
    (the module built ahead of time heals itself: tests/unit/test_aot.py)."""
    from fem_impact.solvers.kernel import basis
    monkeypatch.setattr(jit, "_COMPILED", {})
    monkeypatch.setenv("FEM_IMPACT_AOT", "0")
    for kind in ("linear", "nonlinear"):
        entry = jit.compiled_entry(kind)
        entry = getattr(entry, "func", entry)                  # the first call's announcement
        assert getattr(entry._cache, "_heals", False) and not entry.signatures
    piece = jit.compiled_function(basis.fill_slot)
    assert getattr(piece._cache, "_heals", False) and not piece.signatures
