"""Where the compiled kernel is cached, and when "auto" compiles (no compiling here)."""

import pytest

from fem_impact.kernel import driver, jit


def test_auto_never_compiles_a_small_run_unless_enabled(monkeypatch):
    monkeypatch.setattr(jit, "_ENABLED", [])
    monkeypatch.setattr(jit, "numba_available", lambda: True)
    monkeypatch.setattr(jit, "cache_is_warm", lambda: True)
    assert not jit.use_compiled("auto", 30)
    assert jit.use_compiled("auto", jit.LARGE_RUN_MODES)
    monkeypatch.setattr(jit, "cache_is_warm", lambda: False)
    assert not jit.use_compiled("auto", 10 * jit.LARGE_RUN_MODES)   # a cold cache: no surprise compile
    assert jit.use_compiled(True, 30) and not jit.use_compiled(False, 10_000)


def test_cache_folder_follows_the_sources_not_the_checkout(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    folder = jit.cache_dir()
    assert folder.parent == tmp_path / "fem-impact" / "numba"
    assert folder.name == jit.source_stamp() and len(folder.name) == 16
    assert not jit.cache_is_warm()
    folder.mkdir(parents=True)
    (folder / "elsewhere_0123abcd").mkdir()                 # numba's per-path subfolder layout
    (folder / "elsewhere_0123abcd" / "driver.run_kernel-148.py311.nbi").write_bytes(b"")
    assert not jit.cache_is_warm()                          # an index a run would not load
    (folder / "driver.run_kernel-kernel.py311.nbi").write_bytes(b"")
    assert jit.cache_is_warm()


@pytest.mark.skipif(not jit.numba_available(), reason="numba is not installed (the 'fast' extra)")
def test_the_kernel_locator_files_the_entry_in_the_cache_folder(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    from numba.core import caching
    _CacheImpl = getattr(caching, "CacheImpl", None) or caching._CacheImpl
    jit._install_locator()
    jit._install_locator()                                   # once only
    names = [c.__name__ for c in _CacheImpl._locator_classes]
    assert names.count("KernelLocator") == 1 and names[0] == "KernelLocator"
    locator = _CacheImpl._locator_classes[0]
    found = locator.from_function(driver.run_kernel, driver.__file__)
    assert found.get_cache_path() == str(jit.cache_dir())
    assert found.get_source_stamp() == jit.source_stamp()
    assert locator.from_function(driver.start_rest, driver.__file__) is None
