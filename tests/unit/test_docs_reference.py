"""The documentation's generated references hold what the code accepts: the scene-file
reference every field the validators read (fem_impact.scene.schema), with the ranges they
check; the CLI reference every option of every parser (docs/_ext/femdocs.py)."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

from fem_impact.scene import fields

from fem_impact.scene import schema as scene_schema
from fem_impact.cli import build_parser
from fem_impact.errors import SceneError
from fem_impact.scene.description import EFFECTS

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "docs" / "_ext"))
import femdocs  # noqa: E402

ALL_FIELDS = set().union(*(scene_schema.keys(table) for _, _, table in scene_schema.TABLES))


def test_every_field_the_validators_read_is_in_the_schema():
    """A key read as t.get("X"), t["X"] or "X" in t by the validators is documented."""
    read = set()
    for module in ("fem_impact/scene/loading.py", "fem_impact/contact/parameters.py"):
        text = (ROOT / module).read_text(encoding="utf-8")
        read |= set(re.findall(r'\bt(?:able)?\.get\("(\w+)"', text))
        read |= set(re.findall(r'\bt\["(\w+)"\]', text))
        read |= set(re.findall(r'"(\w+)" (?:not )?in t\b', text))
    assert read, "the patterns found nothing: the validators' style changed"
    assert read <= ALL_FIELDS, sorted(read - ALL_FIELDS)
    assert scene_schema.keys(scene_schema.EFFECTS) == set(EFFECTS)


def test_a_field_missing_from_the_schema_is_refused(monkeypatch):
    from fem_impact.scene import loading as scene_io
    monkeypatch.setattr(scene_io, "_CONTACT_KEYS", scene_io._CONTACT_KEYS - {"surface"})
    with pytest.raises(SceneError, match="contacts.impact.surface"):
        scene_io.load_scene("axial-free", 'contacts.impact.surface="point"')


def test_scene_reference_lists_every_field_with_its_range():
    text = femdocs.scene_reference()
    for heading, _, table in scene_schema.TABLES:
        assert (f"`[{heading}]`" if heading else "Top level") in text
        for field in table:
            assert f"| `{field.name}` |" in text, field.name
    low, high = fields.LENGTH_RANGE
    assert f"{low:g} … {high:g}" in text
    assert f"≤ {fields.GRAVITY_MAX:g}" in text and "MAX" not in text    # constants resolved
    assert "`beam-cantilever`" in text and "`thornton`" in text and "`blended`" in text


def test_cli_reference_lists_every_command_and_option():
    text = femdocs.cli_reference()
    parser = build_parser(plugins=True)
    commands = parser._subparsers._group_actions[0].choices
    assert {"run", "paper", "scenes", "sweep", "plot", "modes", "report"} <= set(commands)
    for name, sub in commands.items():
        assert f"### `fem-impact {name}`" in text
        for action in sub._actions:
            for option in action.option_strings:
                if option not in ("-h", "--help"):
                    assert option in text, (name, option)
    assert "`--version`" in text


def test_readme_synopsis_names_every_command_and_stays_short():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    synopsis = readme[readme.index("## Commands"):readme.index("## Is it converged?")]
    commands = build_parser(plugins=True)._subparsers._group_actions[0].choices
    for name in commands:
        assert f"fem-impact {name} " in synopsis, name
    assert "fem-impact --version" in synopsis
    assert len(readme.splitlines()) <= 250           # the rest lives in docs/


def test_every_quoted_output_names_its_command():
    """README.md and docs/*.md quote outputs only in blocks that tools/readme_outputs.py
    can re-run (an <!-- output: COMMAND --> line right before each text block of output)."""
    sys.path.insert(0, str(ROOT / "tools"))
    import readme_outputs
    files = readme_outputs.quoted_files(ROOT)
    assert ROOT / "docs" / "validation.md" in files
    commands = [c for f in files for c in readme_outputs.commands(f.read_text(encoding="utf-8"))]
    assert "fem-impact run axial-rigid" in commands and "fem-impact paper" in commands
    assert any(c.startswith("python tools/docs_figures.py") for c in commands)


def test_quoted_outputs_go_into_the_file_as_it_is_when_the_command_ends(tmp_path, monkeypatch):
    """tools/readme_outputs.py runs a block's command (benchmarks take minutes), then puts
    its output into the file as it is by then: an edit made meanwhile outside the block
    stays, a block of another command is left alone."""
    sys.path.insert(0, str(ROOT / "tools"))
    import readme_outputs
    page = tmp_path / "page.md"
    block = "<!-- output: python -c \"print('new')\" -->\n```text\nold\n```\n"
    other = "<!-- output: python -c \"print('other')\" -->\n```text\nkept\n```\n"
    page.write_text("intro\n" + block + other, encoding="utf-8")

    def run_and_edit(argv, **kwargs):
        page.write_text("edited meanwhile\n" + block + other, encoding="utf-8")
        return subprocess.CompletedProcess(argv, 0, stdout="new\n", stderr="")
    monkeypatch.setattr(readme_outputs.subprocess, "run", run_and_edit)
    assert readme_outputs.main(["--file", str(page), "print('new')"]) == 0
    assert page.read_text(encoding="utf-8") == ("edited meanwhile\n" + block.replace("old", "new")
                                                + other)
