"""End-to-end: `fem-impact report axial-rigid --quick --out DIR` (subprocess).

One fresh quick report is computed per module; the other runs reuse its cache (runs and
artefacts), so each of them takes a few seconds.
"""

import html as htmllib
import importlib.util
import json
import re
import resource
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

# the report runs as a subprocess with its own 300 s limit; the test's limit is above it
pytestmark = [pytest.mark.example, pytest.mark.timeout(330)]
CLI = [sys.executable, "-m", "fem_impact.cli", "report"]
# The CLI with `import NAME` made to fail, as if NAME were not installed.
WITHOUT = ("import sys; sys.modules.update(dict.fromkeys(sys.argv.pop(1).split(','))); "
           "from fem_impact.cli import main; sys.exit(main())")
SECTIONS = ("Summary", "Contents", "The paper's figures beside ours", "Continuum references",
            "Convergence in the mode count", "FE modes: convergence in the mesh size",
            "FE modes against the analytic families", "Time histories", "Renders",
            "Where Euler–Bernoulli stops", "Parameters",
            "Software, timings, notes", "Appendix: every run")
ROOT = Path(__file__).resolve().parents[2]
RENDERS = importlib.util.find_spec("pyvista") is not None    # the renders need the render extra


def _cli(*args, timeout=300, without=None):
    argv = CLI if without is None else [sys.executable, "-c", WITHOUT, without, "report"]
    return subprocess.run(argv + list(args), capture_output=True, text=True, timeout=timeout)


def _children_cpu():
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "axial-rigid"
    cpu = _children_cpu()
    done = _cli("axial-rigid", "--quick", "--jobs", "1", "--out", str(out))
    return out, done, _children_cpu() - cpu


def _html(out):
    return (out / "report.html").read_text(encoding="utf-8")


def _json(out):
    return json.loads((out / "report.json").read_text())


def test_quick_report_writes_everything_and_shows_progress(quick_report):
    out, done, _ = quick_report
    assert done.returncode == 0, done.stderr[-3000:]
    assert (out / "report.html").is_file() and (out / "report.md").is_file()
    assert not list(out.parent.glob(".axial-rigid.tmp-*"))      # temp dir renamed away
    # not a terminal: one plain line per step of every long phase
    # the pool's other items: 3 references, 3 sections' artefacts, the scene's run with its
    # history, its mode cross-validation and (with pyvista) its two renders
    others = 8 + 2 * RENDERS
    phases = [f"24 runs and {others} other items on 1 process(es): {24 + others}/{24 + others}",
              "each scene's run, history and studies: 1/1",
              "continuum references", "mode cross-validation", "figures and sections", "writing HTML"]
    if RENDERS:
        phases.append("renders")
    for phase in phases:
        assert phase in done.stderr, phase


def test_html_is_self_contained_with_the_sections(quick_report):
    out, _, _ = quick_report
    text = _html(out)
    for section in SECTIONS:
        assert f">{section}" in text, section
    images = re.findall(r'<img alt="([^"]+)" src="data:image/png;base64,([A-Za-z0-9+/=]+)"', text)
    names = {name for name, _ in images}
    expected = {"convergence-axial", "cost-axial", "mesh", "history-axial", "force", "theories"}
    if RENDERS:
        expected |= {"render-modes-axial-rigid", "render-frames-axial-rigid"}
    assert expected <= names
    assert all(len(data) > 1000 for _, data in images)
    assert "src=\"figures/" not in text                     # nothing linked from outside
    assert "`" not in text                                   # Markdown code became <code>
    assert "<code>fem-impact report axial-rigid --quick" in text


def test_summary_at_the_top_from_the_computed_data(quick_report):
    out, _, _ = quick_report
    text, data = _html(out), _json(out)
    order = [text.index(f'id="{i}"') for i in ("summary", "contents", "paper", "continuum", "runs")]
    assert order == sorted(order)
    summary = text[text.index('id="summary"'):text.index('id="contents"')]
    cells = [htmllib.unescape(re.sub(r"<[^>]+>", "", c))
             for c in re.findall(r"<td[^>]*>(.*?)</td>", summary)]
    scene = data["scenes"][0]
    fit = scene["study"]["extrapolation"]
    e = scene["result"]["e"]
    assert cells[0] == "axial-rigid" and cells[2] == f"{e:#.4g}"
    value, error = cells[3].split(" ± ")
    assert float(value) == pytest.approx(fit["e_inf"], abs=float(error) / 10)
    assert float(error) == pytest.approx(fit["error_estimate"], rel=0.05)
    assert float(cells[4]) == pytest.approx(abs(e - fit["e_inf"]), rel=1e-3)
    # a quick report is a smoke test: the verdict column says so and gives the numbers
    assert cells[5].startswith("smoke test, not a validation: |Δe∞| = ")
    assert "agree" not in cells[5] and "full FE model" in cells[5]
    assert "It is a smoke test, not a validation" in summary
    continuum = htmllib.unescape(text[text.index('id="continuum"'):text.index('id="runs"')])
    assert "All pairs within their combined error estimates: smoke test, not a validation" in continuum
    assert "agree (smoke test, not a validation)" in continuum      # the pairs' column
    assert 'href="#continuum-axial"' in summary


def test_tables_four_digits_text_left_raw_runs_collapsed(quick_report):
    out, _, _ = quick_report
    text = _html(out)
    numbers = re.findall(r'<td class="right">([^<]*)</td>', text)
    assert len(numbers) > 100
    for value in numbers:
        if " ± " in value:
            continue                                         # rounded to its own error
        mantissa = re.sub(r"e[+-]\d+$", "", value).lstrip("-").replace(".", "").lstrip("0")
        assert len(mantissa) == 4 or value.isdigit() or value == "0", value
    assert re.search(r'<td class="left nowrap">axial-rigid</td>', text)
    appendix = text[text.index('id="runs"'):]
    assert appendix.count("<details>") >= 3 and "runs of axial-rigid (analytic" in appendix
    assert "<details open" not in text


def test_parameters_are_values_with_units(quick_report):
    out, _, _ = quick_report
    text = _html(out)
    part = text[text.index('id="parameters"'):text.index('id="software"')]
    cells = [htmllib.unescape(c) for c in re.findall(r"<td[^>]*>(.*?)</td>", part)]
    assert "9.8e10 Pa" in cells and "[2, 0] m/s" in cells and "6.4875e9 N/m^1.5" in cells
    assert not [c for c in cells if re.search(r"[()']|None|True|False|ModeSpec", c)]


def test_markdown_twin_links_existing_pngs(quick_report):
    out, _, _ = quick_report
    text = (out / "report.md").read_text(encoding="utf-8")
    links = re.findall(r"!\[[^\]]*\]\(([^)]+\.png)\)", text)
    assert len(links) >= 5
    for link in links:
        png = (out / link).read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n", link
    for section in SECTIONS:
        assert re.search(rf"^#+ {re.escape(section)}", text, re.M), section
    assert "| route | e∞ ± error | how | wall time (s) |" in text


def test_report_json_keeps_full_precision(quick_report):
    out, _, _ = quick_report
    data = _json(out)
    table = data["continuum"]["axial"]
    routes = [r["route"] for r in table["rows"]]
    assert any("wave" in r for r in routes) and any("full FE" in r for r in routes)
    assert len(repr(table["rows"][-1]["e_inf"])) > 10
    assert {"numpy", "scipy", "scikit-fem", "meshio", "matplotlib", "jinja2", "fem-impact",
            "python"} <= set(data["versions"])
    assert data["settings"]["quick"] is True
    for rep in data["mode_reports"]:
        assert rep["rates"]["expected"] + 2 == rep["rates_blended"]["expected"]
    assert all(v["computed"] > 0 for v in data["cache"].values())


def test_cached_rerun_computes_nothing_and_quiet_is_silent(quick_report, tmp_path):
    out, _, first_cpu = quick_report
    again_dir = tmp_path / "again"
    shutil.copytree(out, again_dir)
    cpu = _children_cpu()
    again = _cli("axial-rigid", "--quick", "--out", str(again_dir), "-q")
    cpu = _children_cpu() - cpu
    assert again.returncode == 0, again.stderr[-3000:]
    assert again.stderr == "" and again.stdout == ""
    cache = _json(again_dir)["cache"]
    kinds = {"simulations", "scene runs", "continuum references", "mode cross-validation",
             "figures", "pareto", "maps", "plastic", "theories"}
    if RENDERS:
        kinds.add("renders")
    assert set(cache) == kinds
    assert all(v["computed"] == 0 and v["reused"] > 0 for v in cache.values()), cache
    assert cpu < 0.5 * first_cpu                              # CPU time, as a ratio
    assert _html(again_dir).count("<img") == _html(out).count("<img")


def test_without_pyvista_the_renders_are_skipped_with_the_extra_named(quick_report, tmp_path):
    out, _, _ = quick_report
    done = _cli("axial-rigid", "--quick", "--out", str(tmp_path / "r"), "--cache",
                str(out / "runs.json"), without="pyvista")
    assert done.returncode == 0, done.stderr[-3000:]
    text = _html(tmp_path / "r")
    renders = text[text.index('id="renders"'):text.index('id="beyond"')]
    assert "<img" not in renders
    assert 'Renders skipped: pyvista is not installed. <code>pip install "fem-impact[render]"</code>' \
        in htmllib.unescape(renders)
    assert "renders (pyvista" not in done.stderr             # the phase did not run


def test_missing_matplotlib_exits_2_before_simulating(tmp_path):
    cache = tmp_path / "cache.json"
    done = _cli("axial-rigid", "--quick", "--out", str(tmp_path / "r"), "--cache", str(cache),
                without="matplotlib", timeout=60)
    assert done.returncode == 2
    assert 'matplotlib' in done.stderr and 'pip install "fem-impact[report]"' in done.stderr
    assert "Traceback" not in done.stderr and "runs on" not in done.stderr
    assert not cache.exists() and not (tmp_path / "r").exists()


def test_the_page_loads_in_a_headless_browser(quick_report, tmp_path):
    if shutil.which("chromium") is None:
        pytest.skip("chromium is not installed (apt-get install -y chromium)")
    out, _, _ = quick_report
    shot = tmp_path / "shot.png"
    done = subprocess.run([sys.executable, str(ROOT / "tools" / "check_report_browser.py"),
                           str(out / "report.html"), "--screenshot", str(shot)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "all checks pass" in done.stdout and "10 images" in done.stdout
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_browser_check_flags_a_broken_page(tmp_path):
    if shutil.which("chromium") is None:
        pytest.skip("chromium is not installed (apt-get install -y chromium)")
    page = tmp_path / "report.html"
    page.write_text('<!DOCTYPE html><html><head><meta charset="utf-8"><title>x</title></head>'
                    '<body><nav id="contents"><a href="#nowhere">x</a></nav>'
                    '<section id="summary">s</section><img alt="gone" src="missing.png">'
                    '<div style="width:3000px">wide</div><details open><summary>a</summary>'
                    'b</details></body></html>')
    done = subprocess.run([sys.executable, str(ROOT / "tools" / "check_report_browser.py"),
                           str(page)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 1
    for problem in ("resource failed", "images not decoded", "px wide in a", "not the summary",
                    "links without a target", "appendices are open"):
        assert problem in done.stdout, problem


@pytest.mark.parametrize("args, argument", [
    (["no-such-scene", "--quick"], "SCENE 'no-such-scene'"),
    (["axial-rigid", "--quick", "--jobs", "0"], "--jobs"),
])
def test_bad_input_exit_code_2(tmp_path, args, argument):
    done = _cli(*args, "--out", str(tmp_path / "r"), timeout=60)
    assert done.returncode == 2
    assert argument in done.stderr and "Traceback" not in done.stderr
    assert not (tmp_path / "r").exists()


def test_out_must_not_clobber_other_files(tmp_path):
    mine = tmp_path / "notes"
    mine.mkdir()
    (mine / "thesis.tex").write_text("precious")
    done = _cli("axial-rigid", "--quick", "--out", str(mine), timeout=60)
    assert done.returncode == 2 and "--out" in done.stderr
    assert (mine / "thesis.tex").read_text() == "precious"
    afile = tmp_path / "file.txt"
    afile.write_text("x")
    done = _cli("axial-rigid", "--quick", "--out", str(afile), timeout=60)
    assert done.returncode == 2 and "--out" in done.stderr and "not a directory" in done.stderr
