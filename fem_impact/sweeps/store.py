"""A sweep's folder: results.csv (appended point by point), sweep.toml, results.parquet.

Nothing is lost: rows are appended, flushed and fsync'ed before their points are
reported, and a row cut short by a crash (no final newline) is dropped on the next run,
which computes that point again. So is a row that cannot be read (bytes that are not
UTF-8, a wrong number of cells, a result that is not a number, an unknown status), with
one line on stderr; the file is rewritten only once every line was read and checked.
Files rewritten whole (the sorted table at the end, sweep.toml, results.parquet) go
through `fem_impact.outputs.atomic` (a temporary file in the same folder, os.replace, the old
file's mode kept), so a reader never sees half of one. One sweep at a time holds the
folder (`sweeps.lock`). docs/outputs.md.
"""

from __future__ import annotations

import csv
import io
import os
import sys
from dataclasses import dataclass
from pathlib import Path

from fem_impact.outputs.atomic import atomic_path, check_output_file, file_kind, follow_link, write_text
from fem_impact.errors import SceneError
from fem_impact.sweeps.table import result_value
from fem_impact.sweeps.text import toml_document
from fem_impact.sweeps.worker import COLUMNS, RESULT_FIELDS

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

RESULTS, MANIFEST, PARQUET = "results.csv", "sweep.toml", "results.parquet"
MAP_CSV, MAP_PNG = "map.csv", "map.png"
FILES = (RESULTS, MANIFEST, PARQUET, MAP_CSV, MAP_PNG)
VERSIONED = ("numpy", "scipy", "scikit-fem")
STATUSES = ("ok", "error")
SECTIONS = ("vary", "versions", "table")     # the tables of sweep.toml


@dataclass(frozen=True)
class Remedy:
    """How a message about a store names its folder and says how to recover: a sweep
    names --out (another one, or --fresh to start over); `fem-impact plot` has neither and
    names its DIR (the sweep is run again)."""
    option: str
    fix: str


RESUME = Remedy("--out", "give another --out, or --fresh to discard its results")
PLOT = Remedy("DIR", "run the `fem-impact sweep ... --out DIR` that wrote it again, with --fresh")


def header(paths) -> list:
    return list(paths) + list(COLUMNS)


def software_versions() -> dict:
    """The versions whose code computes a point (a stored sweep is resumed only by them)."""
    from importlib.metadata import PackageNotFoundError, version
    import platform
    import fem_impact
    out = {"fem-impact": fem_impact.__version__, "python": platform.python_version()}
    for package in VERSIONED:
        try:
            out[package] = version(package)
        except PackageNotFoundError:      # pragma: no cover - a core dependency
            out[package] = "unknown"
    return out


def replace_text(path: Path, text: str):
    """Write `text` to `path` atomically, keeping its mode (fem_impact.outputs.atomic)."""
    write_text(path, text, "--out")


def _nearest_existing(path: Path) -> Path:
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def check_folder(folder, option: str = "--out") -> Path:
    """The store folder (a symbolic link followed), refused with a SceneError naming
    `option` when it is not a folder, cannot be written, or holds one of FILES as something
    other than a regular file (a FIFO would block the sweep, a device be replaced);
    checked before anything is computed."""
    folder = follow_link(folder)
    if folder.exists() and not folder.is_dir():
        raise SceneError(option, f"{str(folder)!r} is {file_kind(os.stat(folder).st_mode)}, "
                         "not a folder; give a new folder or one written by `fem-impact sweep`")
    existing = _nearest_existing(folder)
    if not existing.is_dir():
        raise SceneError(option, f"{str(existing)!r} is {file_kind(os.stat(existing).st_mode)}, "
                         f"so {str(folder)!r} cannot be made; give another folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise SceneError(option, f"{str(existing)!r} is not writable; give another folder")
    for name in FILES:
        path = folder / name
        if path.exists() or path.is_symlink():
            check_output_file(path, option)
    return folder


def write_manifest(folder: Path, manifest: dict):
    replace_text(folder / MANIFEST, "# fem-impact sweep: the scene, the varied paths and the "
                 "software versions of results.csv\n" + toml_document(manifest) + "\n")


def read_manifest(folder: Path, remedy: Remedy = PLOT, needs=()) -> dict:
    """sweep.toml, refused (SceneError naming `remedy.option`, saying `remedy.fix`) unless
    it reads back as a table with the varied paths and the sections in `needs`."""
    path = Path(folder) / MANIFEST
    if not Path(folder).is_dir():
        raise SceneError(str(folder), "no such folder: give the folder a `fem-impact sweep "
                         "--out` wrote")
    if not path.is_file():
        raise SceneError(str(folder), f"no {MANIFEST} here: not a folder written by "
                         "`fem-impact sweep --out`")
    meta, why = _parsed_manifest(path)
    if why is None:
        missing = [key for key in needs if key not in meta]      # a file cut short
        why = "no " + ", ".join(f"[{key}]" for key in missing) if missing else None
    if why is not None:
        raise SceneError(remedy.option, f"{path} cannot be read ({why}): {remedy.fix}")
    return meta


def _parsed_manifest(path: Path) -> tuple:
    """(sweep.toml's table, None), or (None, why it cannot be used)."""
    try:
        meta = tomllib.loads(path.read_bytes().decode("utf-8"))
    except OSError as exc:
        return None, exc.strerror or str(exc)
    except UnicodeDecodeError:
        return None, "not UTF-8 text"
    except tomllib.TOMLDecodeError as exc:
        return None, f"not valid TOML: {exc}"
    paths = meta.get("paths")
    if not isinstance(paths, list) or not paths or not all(isinstance(p, str) and p for p in paths):
        return None, "no list of varied paths" if paths is None else f"paths = {paths!r}"
    for key in SECTIONS:
        if not isinstance(meta.get(key, {}), dict):
            return None, f"{key} = {meta[key]!r}, not a table"
    if not all(isinstance(v, dict) for v in meta.get("vary", {}).values()):
        return None, "a [vary] entry that is not a table"
    return meta, None


def check_resumable(folder: Path, manifest: dict, remedy: Remedy = RESUME):
    """Refuse to add points to a folder holding another scene, paths or software, or a
    sweep.toml that cannot be read (then nothing says whose its results are)."""
    if not (folder / RESULTS).is_file():
        return
    if not (folder / MANIFEST).is_file():
        raise SceneError(remedy.option, f"{folder} holds {RESULTS} but no {MANIFEST}, which "
                         f"says what its points were computed from: {remedy.fix}")
    old = read_manifest(folder, remedy, needs=("versions", "table"))
    for key, what in (("paths", "varies other paths"), ("table", "holds another scene "
                      "(or other --set values)"), ("versions", "was computed by other software")):
        if old[key] != manifest[key]:
            where, was, now = _difference(old[key], manifest[key])
            raise SceneError(remedy.option, f"{folder} {what}: {key}{where} {was!r} here, "
                             f"{now!r} now; {remedy.fix}")


def _difference(old, new, where: str = "") -> tuple:
    """(".dotted.key", old value, new value) of the first difference of two tables, so a
    message shows the one field that differs rather than both whole tables."""
    if isinstance(old, dict) and isinstance(new, dict):
        for key in list(old) + [k for k in new if k not in old]:
            if old.get(key) != new.get(key):
                return _difference(old.get(key), new.get(key), f"{where}.{key}")
    return where, old, new


@dataclass(frozen=True)
class Stored:
    """results.csv as read: its usable rows (lists of cells), the lines dropped by reason,
    and whether the last line was cut short (no final newline: a crash mid-row)."""
    rows: list
    dropped: dict
    torn: bool


def _cells(line: bytes):
    """(cells, None) of one line of results.csv, or (None, why it cannot be read)."""
    try:
        text = line.decode("utf-8")
    except UnicodeDecodeError:
        return None, "not UTF-8"
    try:
        return next(csv.reader([text]), []), None
    except csv.Error:
        return None, "not CSV"


def _problem(row, paths):
    """Why a row of cells cannot be used (None when it can)."""
    n = len(paths)
    if len(row) != n + len(COLUMNS):
        return "with the wrong number of cells"
    try:
        for text, key in zip(row[n:], RESULT_FIELDS):
            result_value(text, key, None)
    except ValueError:
        return "with a result that is not a number"
    return None if row[n + len(RESULT_FIELDS)] in STATUSES else "with an unknown status"


def scan(folder: Path, paths, remedy: Remedy = RESUME) -> Stored:
    """Read and check every line of results.csv without changing the file; a header
    other than this sweep's is a SceneError naming `remedy.option`."""
    path = Path(folder) / RESULTS
    if not path.is_file():
        return Stored([], {}, False)
    *lines, tail = path.read_bytes().split(b"\n")
    if not lines:
        return Stored([], {}, bool(tail))
    head, why = _cells(lines[0])
    if head != header(paths):
        raise SceneError(remedy.option, f"{path} has the columns {head if why is None else why}, "
                         f"not the {header(paths)} its {MANIFEST} names; {remedy.fix}")
    rows, dropped = [], {}
    for line in lines[1:]:
        row, why = _cells(line)
        why = why or _problem(row, paths)
        if why is None:
            rows.append(row)
        else:
            dropped[why] = dropped.get(why, 0) + 1
    return Stored(rows, dropped, bool(tail))


def read_rows(folder: Path, paths, remedy: Remedy = RESUME) -> list:
    """The usable rows of results.csv ([] when there is none); the file is not changed."""
    return scan(folder, paths, remedy).rows


def load_rows(folder: Path, paths, stream=None, remedy: Remedy = RESUME) -> list:
    """The usable rows, for a sweep about to append: when lines were dropped or the last
    one is torn, results.csv is first rewritten with the usable rows only (once all were
    read and checked), and one line on `stream` (stderr) says how many were dropped."""
    stored = scan(folder, paths, remedy)
    if stored.dropped or stored.torn:
        rewrite(folder, paths, stored.rows)
    if stored.dropped:
        reasons = ", ".join(f"{n} {why}" for why, n in stored.dropped.items())
        print(f"fem-impact sweep: {Path(folder) / RESULTS}: dropped {sum(stored.dropped.values())} "
              f"unreadable row(s) ({reasons}); their points are computed again",
              file=stream or sys.stderr)
    return stored.rows


class Appender:
    """results.csv opened for appending; `write(rows)` returns once they are on disk."""

    def __init__(self, folder: Path, paths):
        path = Path(folder) / RESULTS
        fresh = not path.is_file() or path.stat().st_size == 0
        self.file = open(path, "a", newline="")
        self.writer = csv.writer(self.file, lineterminator="\n")
        if fresh:
            self.write([header(paths)])

    def write(self, rows):
        self.writer.writerows(rows)
        self.file.flush()
        os.fsync(self.file.fileno())

    def close(self):
        self.file.close()


def rewrite(folder: Path, paths, rows):
    """results.csv with exactly `rows` (in this order), replaced atomically."""
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerows([header(paths)] + list(rows))
    replace_text(Path(folder) / RESULTS, buffer.getvalue())


def write_parquet(folder: Path, columns: dict) -> Path | None:
    """results.parquet from {column: list of values} when pyarrow is installed."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return None
    target = Path(folder) / PARQUET
    with atomic_path(target, "--out") as tmp:
        pq.write_table(pa.table(columns), str(tmp))
    return target
