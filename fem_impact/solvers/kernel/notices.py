"""What the compiled kernel says on stderr, once a process each: a compile about to start
(an entry or a piece: what, why, how long), a kernel that runs interpreted because its
cache folder cannot be written, and the pruning of other versions' cache folders at the
first compile. `quiet_announcements` (the CLI's -q) silences the compile and pruning
lines; what is wrong is still said. `jit` decides when; here only what is said.
"""

from __future__ import annotations

import contextlib
import sys

_ANNOUNCED = set()      # what this process has said (or, under -q, would have)
_QUIET = []


def announce(kind):
    """Before entry `kind`'s compile (the nonlinear loop's line covers its state loops,
    compiled right after it)."""
    from fem_impact.solvers.kernel import jit
    if kind == "nonlinear":
        _ANNOUNCED.update(_piece_name(*loop) for loop in jit.STATE_LOOPS)
    _announce_once(kind, f"{kind} core", jit.COMPILE_SECONDS[kind], "version")


def announce_piece(func):
    """Before a piece is built (a run that calls it pauses for seconds otherwise)."""
    from fem_impact.solvers.kernel import jit
    name = _piece_name(func.__module__, func.__name__)
    _announce_once(name, f"piece {name}", jit.PIECE_SECONDS, "version and these argument types")


def _piece_name(module, name):
    return f"{module.rsplit('.', 1)[-1]}.{name}"


@contextlib.contextmanager
def quiet_announcements():
    """No compile or pruning lines on stderr while the block runs (the CLI's -q); what is
    wrong (a damaged module, a cache that cannot be written) is still said."""
    _QUIET.append(True)
    try:
        yield
    finally:
        _QUIET.pop()


def _announce_once(key, what, seconds, scope):
    from fem_impact.solvers.kernel.jit import cache_dir
    if key not in _ANNOUNCED:
        _ANNOUNCED.add(key)
        if not _QUIET:
            print(f"fem-impact: compiling the modal kernel's {what} with numba, once for this {scope} "
                  f"(about {seconds} s of CPU; later runs load it from {cache_dir()})",
                  file=sys.stderr, flush=True)
        _prune_once()


def note_interpreted(why):
    """The kernel runs interpreted in this process: its cache folder cannot be written."""
    if "interpreted" not in _ANNOUNCED:
        _ANNOUNCED.add("interpreted")
        print(f"fem-impact: the compiled kernel is not in its cache and the cache folder {why}; "
              "this process runs the kernel interpreted (the same results, slower): set "
              "XDG_CACHE_HOME to a writable folder to compile it once", file=sys.stderr, flush=True)


def _prune_once():
    """`prune_stale_versions` at a process's first compile into this version's folder."""
    if "pruned" not in _ANNOUNCED:
        _ANNOUNCED.add("pruned")
        prune_stale_versions()


def prune_stale_versions():
    """Remove the cache folders of other kernel versions that have gone stale
    (`cache_versions`), saying so in one line on stderr if there were any."""
    from fem_impact.solvers.kernel.cache_versions import prune_other_versions
    from fem_impact.solvers.kernel.jit import cache_dir
    removed, freed = prune_other_versions(cache_dir())
    if removed and not _QUIET:
        print(f"fem-impact: removed {len(removed)} cache folder{'s' if len(removed) > 1 else ''} of "
              f"other kernel versions ({freed / 1e6:.1f} MB) from {cache_dir().parent}",
              file=sys.stderr, flush=True)
    return removed
