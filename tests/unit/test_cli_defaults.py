"""Rules the commands share, and pointers of their help texts that must hold."""

import re
from pathlib import Path

from fem_impact.cli import build_parser
from fem_impact.sweeps.backends import default_jobs

ROOT = Path(__file__).resolve().parents[2]


def _sub(name):
    return build_parser(plugins=True)._subparsers._group_actions[0].choices[name]


def test_report_and_sweep_default_to_the_same_jobs(monkeypatch, tmp_path):
    """One rule for --jobs: the cores this process may use (report used to default to 1)."""
    from fem_impact.compare.report import cli as report_cli
    seen = {}

    def stop(scenes, out, **kw):          # the report itself is not the point here
        seen["jobs"] = kw["jobs"]
        raise SystemExit(0)
    monkeypatch.setattr("fem_impact.compare.report.build.generate_report", stop)
    args = _sub("report").parse_args(["axial-free", "--out", str(tmp_path / "report")])
    assert args.jobs is None and _sub("sweep").parse_args(["axial-free"]).jobs is None
    try:
        report_cli.run_report(args)
    except SystemExit:
        pass
    assert seen.get("jobs") == default_jobs()
    for name in ("report", "sweep"):
        text = _sub(name).format_help()
        assert "the cores this process may use" in " ".join(text.split()), name


def test_report_help_points_to_a_section_that_holds_the_timings():
    text = " ".join(_sub("report").format_help().split())
    page, section = re.search(r"run times: (docs/[\w.-]+\.md), section '([^']+)'", text).groups()
    body = (ROOT / page).read_text(encoding="utf-8")
    heading = body.index(f"## {section}\n")
    rest = body[heading:]
    rest = rest[:rest.find("\n## ", 4)] if "\n## " in rest[4:] else rest
    assert "<!-- output: python tools/report_timings.py" in rest     # the measured table
    assert "fem-impact report" in rest and "wall (s)" in rest
