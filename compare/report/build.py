"""`generate_report(scenes, out)`: the validation report as HTML (self-contained) + Markdown.

    from fem_impact.compare.report.build import generate_report
    generate_report(["axial-free", "axial-rigid"], "report-dir", quick=True)

Writes OUT/report.html (figures embedded as base64 PNG), OUT/report.md with its figures in
OUT/figures/*.png, OUT/report.json (every number of the report, full precision) and
OUT/runs.json (the cache of runs and artefacts: regenerating the report reuses them).
Output is written atomically: everything goes to a temporary directory beside OUT, which
then replaces OUT, so a failed run leaves the previous report untouched (runs finished so
far are kept in the cache, OUT/runs.json, to be reused). OUT must be absent, empty, or a
previous report holding nothing else (`check_out_dir`): the report replaces it as a whole.

Order: a summary (e per scene, e∞ ± error, truncation error, verdict), the contents, the
paper's figures beside ours, continuum references, convergence in n and h, FE-vs-analytic
modes, time histories, renders (pyvista, optional), parameters, software and timings;
appendix: every run.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import time
from fnmatch import fnmatch
from pathlib import Path

from fem_impact.errors import SceneError
from fem_impact.outputs.atomic import follow_link, temp_dir_beside
from fem_impact.outputs.stop_signals import stop_signals_raise
from fem_impact.compare.convergence.runs import RunCache
from fem_impact.compare.progress import Progress
from fem_impact.compare.report.context import versions
from fem_impact.compare.report.data import PAPER_SCENES, compute, report_settings, scene_data
from fem_impact.compare.report.deps import require

__all__ = ["PAPER_SCENES", "REPORT_FILES", "check_cache_path", "check_out_dir", "foreign_entries",
           "generate_report", "versions"]

REPORT_FILES = ("report.html", "report.md", "report.json", "runs.json")
FIGURES = "figures"                                # holds the report's PNG files only
CACHE_TEMP = ".runs.json.*.tmp"                    # the cache's temporary file, if a run was killed
_OURS = f"{', '.join(REPORT_FILES)}, {FIGURES}/ with PNG files"


def _regular(path: Path) -> bool:
    return path.is_file() and not path.is_symlink()


def foreign_entries(folder: Path) -> list:
    """What in `folder` the report did not write (figures/NAME for one in figures/). It
    writes REPORT_FILES, and FIGURES/*.png together with report.md (which links them), as
    did the reports of earlier versions; a folder holding anything else is not replaced,
    nor one whose file of a report's name is not what the report writes there
    (`_written_by_report`: a user's own report.json, say)."""
    entries = sorted(folder.iterdir())
    with_md = any(p.name == "report.md" and _regular(p) for p in entries)
    foreign = []
    for path in entries:
        if path.name == FIGURES and with_md and path.is_dir() and not path.is_symlink():
            foreign += [f"{FIGURES}/{p.name}" for p in sorted(path.iterdir())
                        if not (_regular(p) and p.suffix == ".png")]
        elif not (_regular(path) and (fnmatch(path.name, CACHE_TEMP) or
                                      (path.name in REPORT_FILES and _written_by_report(path)))):
            foreign.append(path.name)
    return foreign


TITLE = "fem-impact validation report"
CACHE_KEYS = {"version", "digests", "runs"}          # RunCache's store (`runs.store_text`)


def _written_by_report(path: Path) -> bool:
    """Whether a file of one of REPORT_FILES' names reads as the report writes it (as it
    has since 2026-12-15): the page and the Markdown under the report's title, report.json
    an object with the command and the scenes, runs.json the run cache's object."""
    try:
        if path.name == "report.html":
            return f"<title>{TITLE}" in _head(path)
        if path.name == "report.md":
            return _head(path).startswith(f"# {TITLE}")
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):       # unreadable: not known to be ours
        return False
    if not isinstance(data, dict):
        return False
    if path.name == "report.json":
        return {"command", "scenes"} <= set(data)
    return set(data) <= CACHE_KEYS                      # runs.json


def _head(path: Path) -> str:
    """The first 4 kB of a text file (a report's page may be megabytes of figures)."""
    with path.open("rb") as f:
        return f.read(4096).decode("utf-8", "replace")


def _names(names, shown=5) -> str:
    more = f" and {len(names) - shown} more" if len(names) > shown else ""
    return ", ".join(names[:shown]) + more


def check_out_dir(out) -> Path:
    """OUT as a Path (a symbolic link followed: the folder it points at is replaced);
    SceneError naming --out unless it is absent, an empty directory or a previous report
    holding nothing else (it is replaced as a whole: never delete anything else), with a
    writable parent."""
    out = follow_link(Path(out).expanduser())
    if out.exists():
        if not out.is_dir():
            raise SceneError("--out", f"{out} exists and is not a directory")
        try:
            foreign = foreign_entries(out)
        except OSError as exc:
            raise SceneError("--out", f"cannot read the folder {out}: "
                             f"{exc.strerror or exc}") from None
        if foreign:
            raise SceneError("--out", f"{out} holds {_names(foreign)}, which the report did not "
                             "write, and the report replaces the whole folder: give a new or "
                             f"empty folder, or one holding a previous report only ({_OURS})")
    parent = out.resolve().parent
    if not parent.is_dir():
        raise SceneError("--out", f"parent directory {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise SceneError("--out", f"parent directory {parent} is not writable")
    return out


def check_cache_path(cache_path, out: Path):
    """SceneError naming --cache if the cache is a file inside OUT other than OUT/runs.json:
    the finished report replaces OUT, which would take the cache with it."""
    if cache_path is None:
        return
    cache, folder = Path(os.path.realpath(Path(cache_path).expanduser())), out.resolve()
    if folder in cache.parents and cache != folder / "runs.json":
        raise SceneError("--cache", f"{cache_path} is inside the report folder {out}, which the "
                         "report replaces as a whole: give a file outside it, or leave --cache "
                         f"out to keep the cache in {out / 'runs.json'}")


def _json_data(data, wall):
    return {
        "command": data.command, "settings": data.settings.to_dict(), "versions": versions(),
        "scenes": [{"name": sd.scene.name, "source": sd.name, "result": sd.result_dict,
                    "study": sd.study.to_dict(), "fe_study": sd.fe_study.to_dict(),
                    "mesh_study": sd.mesh.to_dict(), "timings": sd.timings} for sd in data.scenes],
        "attachment_agreement": data.agreements,
        "continuum": {k: t.to_dict() for k, t in data.tables.items()},
        "mode_reports": data.mode_reports, "notes": data.notes,
        "renders_skipped": data.renders_skipped, "cache": data.cache_stats,
        "timings": {**data.timings, "report total": wall},
    }


def _document(data, quick, start, progress):
    """The Document: each section builds its own figures (the slow part)."""
    from fem_impact.compare.report import beyond, context, motion, sections, summary, theories
    from fem_impact.compare.report.document import Document
    from fem_impact.compare.report.format import Paragraph
    builders = [lambda: summary.summary_section(data), lambda: sections.paper_section(data),
                lambda: sections.continuum_section(data),
                lambda: sections.convergence_section(data), lambda: sections.modes_section(data),
                lambda: motion.history_section(data), lambda: motion.renders_section(data),
                lambda: beyond.beyond_section(data, quick),
                lambda: theories.theories_section(data, quick), lambda: context.parameters_section(data)]
    built = []
    with progress.phase("figures and sections", len(builders) + 2) as phase:
        for build in builders:
            built.append(build())
            phase.update(built[-1].title)
        appendix = sections.runs_appendix(data)
        phase.update(appendix.title)
        wall = time.perf_counter() - start
        built.append(context.software_section(data, wall))
        phase.update(built[-1].title)
    intro = (Paragraph(f"Scenes: {', '.join(sd.scene.name for sd in data.scenes)}. "
                       f"Generated by `{data.command}` in {wall:.0f} s."),)
    title = TITLE + (" (quick)" if quick else "")
    return Document(title, intro, tuple(built), (appendix,)), wall


def generate_report(scenes=PAPER_SCENES, out="fem-impact-report", *, quick=False, jobs=1,
                    cache_path=None, reuse=True, progress=True, command="") -> dict:
    """Compute and write the report; returns {'html', 'markdown', 'json', 'wall_time_s'}.

    scenes: built-in names or TOML files; quick: reduced sizes (CI); jobs: parallel
    processes for the simulations; cache_path: a cache (JSON) to read and extend (default
    OUT/runs.json); reuse=False recomputes everything; progress: True (on stderr), False,
    or a `fem_impact.compare.progress.Progress`. MissingDependency (ImportError) without
    matplotlib/jinja2, ValueError / SceneError on bad input: before anything is computed.
    """
    start = time.perf_counter()
    require()
    out = check_out_dir(out)
    check_cache_path(cache_path, out)
    names = list(dict.fromkeys(scenes)) or list(PAPER_SCENES)      # a scene named twice is reported once
    for name in names:
        scene_data(name)                           # validate every scene up front
    if not isinstance(progress, Progress):
        progress = Progress(quiet=not progress)
    cache = RunCache((cache_path or out / "runs.json") if reuse else None)
    tmp = temp_dir_beside(out.resolve(), f".{out.name}.tmp-")        # the old folder's mode
    try:
        with stop_signals_raise():             # SIGTERM, SIGHUP: clean up like Ctrl-C
            with progress:
                data = compute(names, report_settings(quick), cache, jobs, progress)
                data.command = command or " ".join(["fem-impact report", *names]
                                                   + (["--quick"] if quick else []))
                document, wall = _document(data, quick, start, progress)
                with progress.phase("writing HTML, Markdown, JSON", 1) as phase:
                    _write(tmp, document, data, wall, cache)
                    phase.update(str(out))
            _replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return {"html": out / "report.html", "markdown": out / "report.md",
            "json": out / "report.json", "wall_time_s": time.perf_counter() - start}


def _write(tmp, document, data, wall, cache):
    from fem_impact.compare.report.document import to_html, to_markdown
    from fem_impact.compare.report.format import figures
    (tmp / "figures").mkdir()
    blocks = [b for s in document.sections + document.appendices for b in s.blocks]
    for fig in figures(blocks):
        (tmp / "figures" / f"{fig.name}.png").write_bytes(fig.png)
    (tmp / "report.html").write_text(to_html(document), encoding="utf-8")
    (tmp / "report.md").write_text(to_markdown(document), encoding="utf-8")
    (tmp / "report.json").write_text(json.dumps(_json_data(data, wall), indent=1,
                                                default=_default), encoding="utf-8")
    data.store.prune()
    cache.save(tmp / "runs.json")


def _default(value):
    try:
        from fem_impact.compare.report.cache import plain
        return plain(value)
    except TypeError:
        return str(value)


def _replace(tmp: Path, out: Path):
    """Move the finished report into place; the old one is removed only afterwards, and
    only if it still holds nothing but a report (checked again: the run takes minutes)."""
    out = check_out_dir(out).resolve()             # resolved: `--out .` has no name to rename
    old = None
    if out.exists():
        old = out.with_name(f".{out.name}.old-{os.getpid()}")
        os.replace(out, old)
    os.replace(tmp, out)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


if __name__ == "__main__":                         # pragma: no cover
    print(generate_report(sys.argv[1:] or PAPER_SCENES, quick=True))
