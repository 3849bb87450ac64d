"""Cached report artefacts beside the runs: mode cross-validation and renders.

They live in the same `RunCache` (runs.json) as the simulations, under keys
`KIND-<hash>`; the hash covers the inputs, the engine's `code_fingerprint()` (modal,
fem_impact, meshes, numpy/scipy/scikit-fem), the source of the compare modules that
compute the artefact and the versions of the packages it uses, so an edit of any of them
recomputes it and nothing else. `Artifacts` counts what was reused and what computed.
"""

from __future__ import annotations

import base64
import dataclasses
import functools
import hashlib
import importlib.util
import json
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from typing import Callable

from fem_impact.compare.convergence.runs import SideTask, code_fingerprint


@functools.lru_cache(maxsize=None)
def source_digest(*modules: str) -> str:
    """Hash of the source files of the named modules."""
    digest = hashlib.sha256()
    for name in modules:
        digest.update(name.encode())
        digest.update(Path(importlib.util.find_spec(name).origin).read_bytes())
    return digest.hexdigest()[:20]


def _versions(packages) -> tuple:
    out = []
    for name in packages:
        try:
            out.append((name, version(name)))
        except PackageNotFoundError:
            out.append((name, None))
    return tuple(out)


def artifact_key(kind: str, inputs, modules=(), packages=()) -> str:
    """`KIND-<hash>` of repr(inputs) (plain values), the code and the package versions."""
    text = repr((kind, inputs, code_fingerprint(), source_digest(*modules),
                 _versions(packages)))
    return f"{kind}-" + hashlib.sha256(text.encode()).hexdigest()[:20]


def data_digest(value) -> str:
    """Hash of plain data: numbers (exact), strings, sequences, dicts (in order), numpy
    arrays (bytes) and dataclasses (their fields; a run's `cached` flag excluded)."""
    digest = hashlib.sha256()
    _feed(digest, value)
    return digest.hexdigest()[:20]


def _feed(digest, value):
    import numpy as np
    if isinstance(value, np.ndarray):
        value = np.ascontiguousarray(value)
        digest.update(f"A{value.dtype}{value.shape}".encode() + value.tobytes())
    elif isinstance(value, np.generic):
        _feed(digest, value.item())
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        digest.update(type(value).__name__.encode())
        for f in dataclasses.fields(value):
            if f.name != "cached":
                _feed(digest, f.name)
                _feed(digest, getattr(value, f.name))
    elif isinstance(value, dict):
        digest.update(f"D{len(value)}".encode())
        for k, v in value.items():
            _feed(digest, k)
            _feed(digest, v)
    elif isinstance(value, (list, tuple)):
        digest.update(f"L{len(value)}".encode())
        for v in value:
            _feed(digest, v)
    elif isinstance(value, (str, int, float, bool, type(None))):
        digest.update(f"{type(value).__name__}:{value!r};".encode())
    else:
        raise TypeError(f"cannot hash {type(value).__name__} for a cache key")


CROSSVAL_MODULES = ("fem_impact.compare.crossval", "fem_impact.compare.convergence.rates")
RENDER_MODULES = ("fem_impact.compare.export.render", "fem_impact.compare.export.vtk")
RENDER_PACKAGES = ("pyvista", "vtk")
FIGURE_MODULES = ("fem_impact.compare.report.figures",)
ARTEFACT_PREFIXES = ("history-", "crossval-", "render-", "figure-", "pareto-", "maps-", "plastic-",
                     "theories-")


def plain(value):
    """JSON fallback for numpy values (arrays as lists)."""
    import numpy as np
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def png_text(png: bytes) -> str:
    """PNG bytes as the text a cache record stores (base64)."""
    return base64.b64encode(png).decode("ascii")


def value_record(function, args) -> dict:
    """The cache record of an artefact: {"value": function(*args)} JSON round-tripped, so a
    computed value looks exactly like a reused one."""
    return {"value": json.loads(json.dumps(function(*args), default=plain))}


@dataclasses.dataclass(frozen=True)
class Artefact:
    """One cached artefact: its kind, cache key, and `function(*args)` that computes it (at
    module level, so that the report's pool can compute it beside the runs)."""
    kind: str
    key: str
    function: Callable
    args: tuple = ()

    def side_task(self) -> SideTask:
        return SideTask(self.key, self.kind, value_record, (self.function, self.args))


class Artifacts:
    """Reuse-or-compute on a RunCache, with counts per kind in `stats`; `prefetched` holds
    the keys computed by this report's pool (counted as computed, not reused)."""

    def __init__(self, cache):
        self.cache = cache
        self.stats = {}
        self.used = set()
        self.prefetched = set()

    def count(self, kind: str, reused: int = 0, computed: int = 0):
        entry = self.stats.setdefault(kind, {"reused": 0, "computed": 0})
        entry["reused"] += reused
        entry["computed"] += computed

    def get(self, kind: str, key: str, compute):
        """The cached JSON value under `key`, or `compute()` stored there (JSON
        round-tripped, so a computed value looks exactly like a reused one)."""
        self.used.add(key)
        record = self.cache.get(key) if self.cache is not None else None
        if record is not None:
            self.count(kind, **{"computed" if key in self.prefetched else "reused": 1})
            return record["value"]
        record = value_record(compute, ())
        self.count(kind, computed=1)
        if self.cache is not None:
            self.cache.put(key, record)
        return record["value"]

    def artefact(self, a: Artefact):
        """`get` of an Artefact."""
        return self.get(a.kind, a.key, lambda: a.function(*a.args))

    def prune(self, prefixes=ARTEFACT_PREFIXES):
        """Drop the cached artefacts of these kinds that this report did not use (they
        belong to older code or other scenes; the runs are kept)."""
        for key in [k for k in self.cache.runs if k.startswith(prefixes) and k not in self.used]:
            del self.cache.runs[key]

    def png(self, kind: str, key: str, compute) -> bytes:
        """PNG bytes, stored base64-encoded; compute() returns the bytes."""
        return base64.b64decode(self.get(kind, key, lambda: png_text(compute())))

    def png_artefact(self, a: Artefact) -> bytes:
        """The PNG bytes of an Artefact whose function returns `png_text`."""
        return base64.b64decode(self.artefact(a))
