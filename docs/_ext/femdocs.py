"""Sphinx extension: the parts of the documentation generated from the code.

A page holds a marker comment, invisible on GitHub, that the build replaces with
Markdown made from the code that the program itself runs:

* `<!-- generated: scene-reference -->`: the scene-file fields, table by table, from
  `fem_impact.scene.schema` (what the validators accept), with the ranges of
  `fem_impact.scene.fields` and the accepted names from the tuples the validators check against;
* `<!-- generated: cli-reference -->`: every command's usage and options, from the argparse
  parser of `fem_impact.cli.build_parser`, plugin commands (`modes`, `report`) included;
* docstrings that are plain text rather than reStructuredText (most of the project's) are
  shown as written, in a literal block, instead of failing the build's warnings check;
* links in a Markdown file included from outside docs/ (the examples' README) are made
  relative to the including page, so they resolve as they do on GitHub;
* `<!-- generated: other-pages -->` (the root page): a toctree of the pages of docs/ that
  no other toctree of that page lists, so a page added later appears in the navigation
  without an edit here and a page not yet there breaks nothing.

The same functions print the references as text: `python docs/_ext/femdocs.py scenes|cli`.
"""

from __future__ import annotations

import argparse
import importlib
import os
import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))     # the checkout's fem_impact

MARKER = re.compile(r"<!-- generated: (?P<what>[a-z-]+) -->")


# ---------------------------------------------------------------- scene-file reference

def _resolve(ref: str):
    module, name = ref.split(":")
    return getattr(importlib.import_module(module), name)


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _limits(field) -> str:
    from fem_impact.scene import fields
    parts = []
    if field.limits:
        low, high = getattr(fields, field.limits)
        parts.append(f"{low:g} … {high:g}")
    if field.choices:
        parts.append(", ".join(f"`{c}`" for c in _resolve(field.choices)))
    return "; ".join(parts)


def _constants(text: str) -> str:
    """Named limits in a meaning (MAX_MODES, GRAVITY_MAX, ...) replaced by their values."""
    from fem_impact.scene import fields
    return re.sub(r"\b(MAX_[A-Z_]+|[A-Z][A-Z_]*_MAX)\b", lambda m: f"{getattr(fields, m[1]):g}", text)


def scene_reference() -> str:
    """Markdown tables of every scene-file field (fem_impact.scene.schema)."""
    from fem_impact.scene import schema as scene_schema
    out = []
    for heading, what, table in scene_schema.TABLES:
        title = f"`[{heading}]`" if heading else "Top level"
        out += [f"### {title}: {what}" if heading else f"### {title}", "",
                "| field | unit | meaning | range or values |", "|---|---|---|---|"]
        out += [f"| `{f.name}` | {f.unit} | {_cell(_constants(f.meaning))} | {_cell(_limits(f))} |"
                for f in table]
        out.append("")
    return "\n".join(out)


# ---------------------------------------------------------------- command-line reference

def _subcommands(parser):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            helps = {a.dest: a.help for a in action._choices_actions}
            return [(name, helps.get(name, ""), sub) for name, sub in action.choices.items()]
    return []


def _option(action) -> str:
    if action.option_strings:
        names = ", ".join(action.option_strings)
        if action.nargs == 0:
            return f"`{names}`"
        metavar = action.metavar or action.dest.upper()
        return f"`{names} {metavar}`"
    return f"`{action.metavar or action.dest}`"


def _help(action) -> str:
    text = (action.help or "").replace("%(default)s", str(action.default))
    if action.choices and not isinstance(action, argparse._SubParsersAction):
        text += f" (one of {', '.join(map(str, action.choices))})"
    return text


def _arguments(parser) -> list:
    return [f"- {_option(a)}: {_help(a)}" for a in parser._actions
            if not isinstance(a, (argparse._HelpAction, argparse._SubParsersAction))
            and a.help != argparse.SUPPRESS]


def cli_reference() -> str:
    """Markdown: usage and options of `fem-impact` and of each subcommand."""
    from fem_impact.cli import build_parser
    os.environ["COLUMNS"] = "88"          # argparse wraps the usage lines to the terminal
    top = build_parser(plugins=True)
    out = ["### `fem-impact`", "", "```text", top.format_usage().strip(), "```", "",
           top.description or "", ""] + _arguments(top) + [""]
    for name, summary, sub in _subcommands(top):
        out += [f"### `fem-impact {name}`", "", f"{summary}.", "", "```text",
                sub.format_usage().strip(), "```", ""]
        if sub.description:
            out += [sub.description, ""]
        out += _arguments(sub) + [""]
    return "\n".join(out)


# ---------------------------------------------------------------- the root's other pages

def _listed(source: str) -> set:
    """Documents named in the toctrees of a page's source (one entry a line)."""
    names, inside = set(), False
    for line in source.splitlines():
        if line.startswith("```{toctree}"):
            inside = True
        elif inside and line.startswith("```"):
            inside = False
        elif inside and line.strip() and not line.lstrip().startswith(":"):
            names.add(line.strip().removesuffix(".md"))
    return names


def other_pages(env, docname: str, source: str) -> str:
    rest = sorted(env.found_docs - _listed(source) - {docname})
    if not rest:
        return ""
    return "\n".join(["```{toctree}", ":caption: More", ":maxdepth: 1", ""] + rest + ["```"])


# ---------------------------------------------------------------- docstrings, included files

def _is_clean_rst(text: str) -> bool:
    """Whether docutils parses `text` without a warning."""
    import io
    from docutils.core import publish_doctree
    stream = io.StringIO()
    publish_doctree(text, settings_overrides={"warning_stream": stream, "report_level": 2,
                                              "halt_level": 5, "file_insertion_enabled": False})
    return not stream.getvalue()


def _docstring(app, what, name, obj, options, lines):
    if lines and not _is_clean_rst("\n".join(lines)):
        lines[:] = ["::", ""] + ["    " + line for line in lines] + [""]


LINK = re.compile(r"\]\((?![a-z]+:|#|/)(?P<target>[^)\s]+)\)")


# Files outside docs/ that a page of the site includes: a link to one goes to that page.
INCLUDED_AS = {"README.md": "overview.md", "CHANGELOG.md": "changelog.md",
               "examples/README.md": "gallery.md", "docs/README.md": "index.md"}


def rebased_links(text: str, source: str, srcdir: str, page: str) -> str:
    """The relative links of `text`, written in the file `source`, made relative to the
    page `page` (a path under `srcdir`); a link to a file that a page includes goes to
    that page (README.md to overview.md, ...), so it resolves on the site as on GitHub."""
    root, page_dir = os.path.dirname(srcdir), os.path.dirname(page)

    def rebase(match):
        path, _, anchor = match["target"].partition("#")
        target = os.path.normpath(os.path.join(os.path.dirname(source), path))
        included = INCLUDED_AS.get(os.path.relpath(target, root).replace(os.sep, "/"))
        target = os.path.join(srcdir, included) if included else target
        return "](" + os.path.relpath(target, page_dir) + (f"#{anchor}" if anchor else "") + ")"
    return LINK.sub(rebase, text)


def _include_read(app, relative_path, parent_docname, content):
    """Links of an included file outside docs/ made relative to the including page."""
    srcdir = os.path.abspath(app.srcdir)          # abspath, not resolve: keep symlinks
    source = os.path.abspath(os.path.join(srcdir, relative_path))
    if not source.startswith(srcdir + os.sep):
        content[0] = rebased_links(content[0], source, srcdir, os.path.join(srcdir, parent_docname))


# ---------------------------------------------------------------- Sphinx hooks

def _source_read(app, docname, source):
    def replace(match):
        what = match["what"]
        if what == "scene-reference":
            return scene_reference()
        if what == "cli-reference":
            return cli_reference()
        if what == "other-pages":
            return other_pages(app.env, docname, source[0])
        raise ValueError(f"{docname}: unknown generated block {what!r}")
    source[0] = MARKER.sub(replace, source[0])
    if "../" in source[0]:              # links out of docs/ to a file a page includes
        srcdir = os.path.abspath(app.srcdir)
        page = os.path.join(srcdir, docname)
        source[0] = rebased_links(source[0], page, srcdir, page)


def setup(app):
    app.connect("source-read", _source_read)
    app.connect("include-read", _include_read)
    app.connect("autodoc-process-docstring", _docstring)
    return {"parallel_read_safe": True, "parallel_write_safe": True}


if __name__ == "__main__":
    print({"scenes": scene_reference, "cli": cli_reference}[sys.argv[1]]())
