"""The report's mode cross-validation (FE against analytic modes) and renders (pyvista),
each cached in the report's artefact cache (`fem_impact.compare.report.cache`) as an
`Artefact`, so that the report's pool computes them beside the runs."""

from __future__ import annotations

from fem_impact.compare.convergence.runs import flexible_body, scene_key
from fem_impact.compare.report import cache as artefacts

RENDER_MODES = 4                  # modes drawn by fem_impact.compare.export.render


def _families(data) -> list:
    """[(mode family, length)] of the scenes' flexible bodies, each once, in order."""
    keys = []
    for sd in data:
        body = sd.scene.bodies[flexible_body(sd.scene)]
        if (body.modes.family, body.length) not in keys:
            keys.append((body.modes.family, body.length))
    return keys


def mode_report(family, count, length) -> dict:
    """`crossval.family_report` of a family with its blended-mass rates."""
    from fem_impact.compare.crossval import family_report
    from fem_impact.compare.convergence.rates import frequency_convergence
    rep = family_report(family, count, length)
    rep["rates_blended"] = frequency_convergence(family, rep["element"], mass="blended")
    return rep


def crossval_artefacts(data, settings) -> list:
    """[(family, Artefact)] of the FE-vs-analytic reports, one per family and length."""
    out = []
    for family, length in _families(data):
        inputs = (family, settings.crossval_count, length)
        key = artefacts.artifact_key("crossval", inputs, modules=artefacts.CROSSVAL_MODULES)
        out.append((family, artefacts.Artefact("mode cross-validation", key, mode_report, inputs)))
    return out


def mode_reports_of(data, settings, notes, progress, store) -> list:
    """FE-vs-analytic reports (`crossval.family_report` + blended-mass rates), one per
    family and length of the scenes; failures become notes."""
    out = []
    todo = crossval_artefacts(data, settings)
    with progress.phase("mode cross-validation (FE against analytic)", len(todo)) as phase:
        for family, artefact in todo:
            try:
                out.append(store.artefact(artefact))
            except (ValueError, RuntimeError) as exc:
                notes.append(f"mode comparison of {family} failed: {exc}")
            phase.update(family)
    return out


def modes_render(family, count, length) -> str:
    """The PNG (base64 text) of the first `count` analytic modes of a family."""
    from fem_impact.compare.export.render import render_modes_png
    from fem_impact.modal import analytic_modes
    return _png_text(render_modes_png, analytic_modes(family, count, length), count=count)


def frames_render(scene) -> str:
    """The PNG (base64 text) of the key frames of the scene's impact."""
    from fem_impact import simulate
    from fem_impact.compare.export.render import render_frames_png
    return _png_text(render_frames_png, simulate(scene), frame_indices=None)


def _png_text(render, subject, **options) -> str:
    import tempfile
    from pathlib import Path
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "render.png"
        render(subject, path, **options)
        return artefacts.png_text(path.read_bytes())


def render_artefacts(data) -> list:
    """[(name, Artefact, caption)]: each scene's modes and impact frames."""
    out = []
    for sd in data:
        body = sd.scene.bodies[flexible_body(sd.scene)]
        name = sd.scene.name
        specs = [(f"render-modes-{name}", modes_render,
                  (body.modes.family, RENDER_MODES, body.length),
                  (body.modes.family, RENDER_MODES, body.length),
                  f"{name}: first {RENDER_MODES} {body.modes.family} modes"),
                 (f"render-frames-{name}", frames_render, (sd.scene,), scene_key(sd.scene),
                  f"{name}: key frames of the impact")]
        for label, function, args, inputs, caption in specs:
            key = artefacts.artifact_key("render", (label, inputs), modules=artefacts.RENDER_MODULES,
                                         packages=artefacts.RENDER_PACKAGES)
            out.append((label, artefacts.Artefact("renders", key, function, args), caption))
    return out


def renders_of(data, notes, progress, store):
    """PNG renders from fem_impact.compare.export.render (needs pyvista), cached:
    [(name, png bytes, caption)]; a render that fails becomes a note."""
    out = []
    todo = render_artefacts(data)
    with progress.phase("renders (pyvista, off-screen)", len(todo)) as phase:
        for name, artefact, caption in todo:
            try:
                out.append((name, store.png_artefact(artefact), caption))
            except (ImportError, RuntimeError, OSError, ValueError, TypeError) as exc:
                notes.append(f"render {name} unavailable: {type(exc).__name__}: {exc}")
            phase.update(name)
    return out
