"""A compiled-kernel cache that cannot be read is discarded and rebuilt, not a traceback.

numba loads a function's machine code from its cache folder (an index `NAME.nbi` and a
data file `NAME.N.nbc` per signature) on the first call of the process. A damaged file
(a truncated .nbc, a .nbi of random bytes, a disk error mid-write) makes that load raise
(`_pickle.UnpicklingError`, `EOFError`, ...) on every run until someone deletes it.
`heal_on_load` turns any failure of the load into a cache miss: the function's files are
removed, one line on stderr names them, and numba compiles the function again and
caches it afresh. Only the load is guarded; an error of the compiled code itself, or of
compiling it, propagates as before.
"""

from __future__ import annotations

import sys
from pathlib import Path


def cache_files(cache_file) -> list[Path]:
    """The index and data files numba keeps for one function (numba's IndexDataCacheFile)."""
    index = Path(cache_file._index_path)
    prefix = cache_file._data_name_pattern.split("{", 1)[0]
    data = sorted(index.parent.glob(f"{prefix}*.nbc"))
    return ([index] if index.exists() else []) + data


def discard(cache_file) -> list[Path]:
    """Remove the function's cache files; returns those removed."""
    removed = []
    for path in cache_files(cache_file):
        try:
            path.unlink()
            removed.append(path)
        except FileNotFoundError:
            pass
    return removed


def _notice(exc, removed, folder, stream):
    names = ", ".join(p.name for p in removed) or "nothing (the files could not be removed)"
    reason = " ".join(str(exc).split())[:80]        # one line, whatever the unpickler says
    print(f"fem-impact: the compiled-kernel cache could not be read ({type(exc).__name__}: "
          f"{reason}); removed {names} from {folder}; compiling it again",
          file=stream if stream is not None else sys.stderr, flush=True)


def heal_on_load(dispatcher, stream=None):
    """`dispatcher` (a numba.njit(cache=True) function), its cache loads guarded: a load
    that fails is reported (one line on `stream`, default stderr), the function's cache
    files are removed and the call compiles. Returns the same dispatcher."""
    cache = getattr(dispatcher, "_cache", None)
    cache_file = getattr(cache, "_cache_file", None)
    if cache_file is None or getattr(cache, "_heals", False):     # no disk cache, or done
        return dispatcher
    load = cache.load_overload

    def load_or_discard(sig, target_context):
        try:
            return load(sig, target_context)
        except Exception as exc:          # whatever unpickling garbage raises
            try:
                removed = discard(cache_file)
            except OSError:
                removed = []
            _notice(exc, removed, Path(cache_file._index_path).parent, stream)
            return None                   # a miss: numba compiles and saves anew

    cache.load_overload = load_or_discard
    cache._heals = True
    return dispatcher
