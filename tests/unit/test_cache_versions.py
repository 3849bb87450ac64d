"""The compiled kernel's cache folders of other versions are pruned, and nothing else is.

No kernel is compiled: the folders are made here, with set modification times."""

import os
import subprocess
import sys
import time

import pytest

from fem_impact.solvers.kernel import cache_versions

pytestmark = pytest.mark.timeout(60)

NOW = 2_000_000_000.0
DAY = 24 * 3600.0


def _version(root, stamp, days_ago, size=1000, now=NOW):
    folder = root / stamp
    (folder / "sub").mkdir(parents=True)
    (folder / "sub" / "module.so").write_bytes(b"x" * size)
    os.utime(folder, (now - days_ago * DAY, now - days_ago * DAY))
    return folder


@pytest.fixture
def root(tmp_path):
    root = tmp_path / "fem-impact" / "numba"
    root.mkdir(parents=True)
    return root


def test_the_versions_written_last_and_this_one_stay(root):
    current = _version(root, "0" * 16, days_ago=400)           # this version's, however old
    ages = {f"{k:016x}": days for k, days in enumerate([30, 2, 5, 9, 60, 0.1], start=1)}
    folders = {stamp: _version(root, stamp, days) for stamp, days in ages.items()}
    removed, freed = cache_versions.prune_other_versions(current, keep=2, now=NOW)
    # kept: the two written last (0.1 and 2 days ago); removed: the rest, older than a day
    assert removed == [folders[f"{k:016x}"] for k in (5, 1, 4, 3)]      # oldest first
    assert freed == 4 * 1000
    assert sorted(p.name for p in root.iterdir()) == sorted([current.name, f"{6:016x}", f"{2:016x}"])


def test_a_folder_written_within_a_day_is_never_removed(root):
    current = _version(root, "0" * 16, days_ago=0)
    recent = [_version(root, f"{k:016x}", days_ago=0.5) for k in range(1, 6)]
    assert cache_versions.prune_other_versions(current, keep=1, now=NOW) == ([], 0)
    assert all(p.is_dir() for p in recent)


def test_only_folders_named_like_a_stamp_are_candidates(root, tmp_path):
    current = _version(root, "0" * 16, days_ago=0)
    other = _version(root, "f" * 16, days_ago=90)
    odd = [_version(root, name, days_ago=90) for name in ("numba", "F" * 16, "a" * 15, "a" * 17)]
    plain_file = root / ("b" * 16)
    plain_file.write_bytes(b"not a folder")
    elsewhere = _version(tmp_path, "c" * 16, days_ago=90)
    link = root / ("d" * 16)
    link.symlink_to(elsewhere, target_is_directory=True)
    assert cache_versions.stale_versions(current, keep=0, now=NOW) == [other]
    removed, _ = cache_versions.prune_other_versions(current, keep=0, now=NOW)
    assert removed == [other]
    assert all(p.is_dir() for p in odd) and plain_file.is_file()
    assert link.is_symlink() and (elsewhere / "sub" / "module.so").is_file()   # the link's target untouched


def test_no_cache_folder_yet_prunes_nothing(tmp_path):
    assert cache_versions.prune_other_versions(tmp_path / "none" / ("0" * 16), now=NOW) == ([], 0)


def test_a_folder_that_cannot_be_removed_is_skipped(root, monkeypatch):
    current = _version(root, "0" * 16, days_ago=0)
    stuck, gone = _version(root, "a" * 16, days_ago=90), _version(root, "b" * 16, days_ago=80)

    def rmtree(path):
        if path == stuck:
            raise PermissionError(13, "Permission denied", str(path))
        real(path)
    real = cache_versions.shutil.rmtree
    monkeypatch.setattr(cache_versions.shutil, "rmtree", rmtree)
    assert cache_versions.prune_other_versions(current, keep=0, now=NOW) == ([gone], 1000)
    assert stuck.is_dir() and not gone.exists()


def test_pruning_says_so_on_stderr(tmp_path):
    """What a cold compile and `fem-impact compile` call (`notices.prune_stale_versions`), in a
    process of its own with the cache in tmp_path, at the real time."""
    env = dict(os.environ, XDG_CACHE_HOME=str(tmp_path))
    root = tmp_path / "fem-impact" / "numba"
    root.mkdir(parents=True)
    old = [_version(root, f"{k:016x}", days_ago=30 + k, now=time.time()) for k in range(1, 6)]
    code = "from fem_impact.solvers.kernel import notices; print(len(notices.prune_stale_versions()))"
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=50)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "2"              # five old versions, three kept
    assert "removed 2 cache folders of other kernel versions (0.0 MB)" in done.stderr
    assert [p.exists() for p in old] == [True, True, True, False, False]
