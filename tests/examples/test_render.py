"""Off-screen renders (compare/export/render.py): colour bars on the mode panels, and the
`render` extra named when pyvista is missing."""

import sys

import pytest

from fem_impact import modal

pytestmark = pytest.mark.example


def test_mode_panels_have_colour_bars(tmp_path):
    pytest.importorskip("pyvista", reason="needs pyvista (VTK): the test or render extra")
    from matplotlib.image import imread
    from fem_impact.compare.export.render import render_modes_png
    count = 4
    image = imread(render_modes_png(modal.analytic_modes("beam-free-free", count, 0.25),
                                    tmp_path / "modes.png", count=count))[..., :3]
    height, width = image.shape[:2]
    strip = image[:, int(0.88 * width):int(0.96 * width)]      # right of the drawing
    for k in range(count):                                       # one bar in every panel
        panel = strip[k * height // count:(k + 1) * height // count].reshape(-1, 3)
        red = (panel[:, 0] > 0.6) & (panel[:, 2] < 0.4)
        blue = (panel[:, 2] > 0.6) & (panel[:, 0] < 0.4)
        assert red.sum() > 50 and blue.sum() > 50, f"panel {k + 1}: no colour bar"


def test_missing_pyvista_names_the_render_extra(tmp_path, monkeypatch):
    from fem_impact.compare.export import render
    monkeypatch.setitem(sys.modules, "pyvista", None)
    monkeypatch.setattr(render, "_offscreen_backend",
                        lambda: pytest.fail("probed OpenGL although pyvista is missing"))
    with pytest.raises(RuntimeError, match=r'pip install "fem-impact\[render\]"'):
        render.render_modes_png(modal.analytic_modes("bar-free-free", 2, 1.0), tmp_path / "m.png")
    assert not (tmp_path / "m.png").exists()
