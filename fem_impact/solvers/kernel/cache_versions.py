"""The compiled kernel's cache folders: whether this version's can be written, and which
of other versions' are stale, and removing them.

Each version of the kernel's sources compiles into a folder of its own
(`jit.cache_dir()`: `fem-impact/numba/STAMP/`, about 3 MB with the nonlinear loop): an
upgrade, or a developer's edit of a kernel source, starts a new one and leaves the old
behind. When a version compiles into its folder for the first time, the folders of other
versions are pruned: the `OTHER_VERSIONS_KEPT` written last stay (switching back to a
recent version costs no compile), and of the rest only those not written for
`STALE_AFTER_S` go (a folder written lately may be another process's build in progress).
"""

from __future__ import annotations

import re
import shutil
import time
from pathlib import Path

OTHER_VERSIONS_KEPT = 3
STALE_AFTER_S = 24 * 3600.0
STAMP = re.compile(r"[0-9a-f]{16}")        # `jit.source_stamp()`: folders of ours, no other


def stale_versions(current: Path, keep: int = OTHER_VERSIONS_KEPT, now: float | None = None) -> list:
    """The folders beside `current` (this version's) that pruning removes, oldest first:
    real folders (no links) named like a stamp, beyond the `keep` written last, and not
    written for `STALE_AFTER_S`."""
    now = time.time() if now is None else now
    current = Path(current)
    try:
        siblings = [p for p in current.parent.iterdir()
                    if p.name != current.name and STAMP.fullmatch(p.name) and not p.is_symlink() and p.is_dir()]
        written = sorted(((p.stat().st_mtime, p) for p in siblings), reverse=True)
    except OSError:                 # no cache folder yet, or one we cannot list: nothing to prune
        return []
    return [p for mtime, p in reversed(written[keep:]) if now - mtime > STALE_AFTER_S]


def prune_other_versions(current: Path, keep: int = OTHER_VERSIONS_KEPT, now: float | None = None):
    """Remove `stale_versions(current)`; returns (folders removed, bytes freed). A folder
    whose removal fails is skipped without an error (pruning is housekeeping; what is
    left of it, its version recompiles if it ever runs again)."""
    removed, freed = [], 0
    for folder in stale_versions(current, keep, now):
        size = folder_bytes(folder)
        try:
            shutil.rmtree(folder)
        except OSError:
            continue
        removed.append(folder)
        freed += size
    return removed, freed


def folder_bytes(folder: Path) -> int:
    """Bytes of the regular files under `folder` (links not followed)."""
    total = 0
    for path in Path(folder).rglob("*"):
        try:
            if path.is_file() and not path.is_symlink():
                total += path.stat().st_size
        except OSError:
            pass
    return total


def unwritable(folder: Path) -> str:
    """Why `folder` cannot be made or written ("" if it can be), found by making it and a
    file in it."""
    import tempfile
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".probe-"):
            pass
    except OSError as error:
        return f"{folder} cannot be written ({error.strerror or error})"
    return ""
