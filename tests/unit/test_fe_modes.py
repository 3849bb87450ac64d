"""Fast checks of the FE mode sets: interface, normalisation, signs, rigid modes, errors."""

from __future__ import annotations

import argparse
import json

import meshio
import numpy as np
import pytest

from fem_impact.modal import FAMILIES, ModeSet, analytic_modes, fe_modes
from fem_impact.modal.fe import fe_rigid_modes, fe_solution
from fem_impact.modal.fe_assembly import assemble, make_basis, strain_factor
from fem_impact.modal.fe_mesh import MESH_DIR, graded_line, read_line_mesh, uniform_line, write_line_mesh
from fem_impact.modal.modeset import gauss_rule

LENGTH = {"bar-free-free": 1.5, "bar-clamped-free": 1.5, "beam-pinned-free": 0.25,
          "beam-cantilever": 0.25, "beam-free-free": 0.25}
RIGID = {"bar-free-free": 1, "bar-clamped-free": 0, "beam-pinned-free": 1,
         "beam-cantilever": 0, "beam-free-free": 2}


def small(family, count=6, elements=40, **kw):
    return fe_modes(family, count, LENGTH[family], elements=elements, **kw)


@pytest.mark.parametrize("family", FAMILIES)
def test_interface_matches_analytic(family):
    fe = small(family)
    assert isinstance(fe, ModeSet) and fe.source == "fe" and fe.count == 6
    assert fe.family == family and fe.length == LENGTH[family]
    x = np.array([0.0, 0.1234 * fe.length, fe.length])
    for d in (0, 1, 2):
        assert fe.shape(x, d).shape == (6, 3)
    assert fe.shape(0.3 * fe.length).shape == (6, 1)
    with pytest.raises(ValueError, match="x must lie on the body"):
        fe.shape([1.1 * fe.length])
    # wavenumbers are dimensionless β and close to the analytic ones even on 40 elements
    np.testing.assert_allclose(fe.wavenumbers, analytic_modes(family, 6, fe.length).wavenumbers,
                               rtol=1e-4)
    assert fe.truncated(3).count == 3


@pytest.mark.parametrize("family", FAMILIES)
def test_normalisation_and_invariants_from_matrices(family):
    """(1/L) ΦᵀMΦ = I; stiffness_gram = L diag((β/L)^(2p)); shapes consistent with both."""
    fe = small(family)
    L, p = fe.length, fe.stiffness_order
    np.testing.assert_allclose(fe.invariants.gram / L, np.eye(6), atol=1e-12)
    np.testing.assert_allclose(fe.invariants.stiffness_gram / L,
                               np.diag((fe.wavenumbers / L) ** (2 * p)),
                               rtol=1e-12, atol=1e-10 * (fe.wavenumbers[-1] / L) ** (2 * p))
    # Gauss panels straddle the element boundaries, where the FE fields have kinks in a
    # higher derivative: quadrature is then accurate to ~1e-10, not to round-off.
    x, w = gauss_rule(L, 400.0)
    phi = fe.shape(x)
    np.testing.assert_allclose((phi * w) @ phi.T / L, np.eye(6), atol=1e-8)
    np.testing.assert_allclose(phi @ w, fe.invariants.integral, atol=1e-8 * L)
    np.testing.assert_allclose(phi @ (w * x), fe.invariants.first_moment, atol=1e-8 * L * L)


def test_stiffness_factor_reproduces_assembled_matrix():
    for family, element in (("bar-free-free", "P2"), ("beam-free-free", "hermite")):
        basis = make_basis(uniform_line(0.7, 12), element)
        _, K = assemble(basis, family)
        G = strain_factor(basis, 1 if family.startswith("bar") else 2)
        np.testing.assert_allclose((G.T @ G).toarray(), K.toarray(),
                                   atol=1e-10 * abs(K).max())


@pytest.mark.parametrize("family", FAMILIES)
def test_signs_aligned_to_analytic(family):
    fe = small(family, count=8, elements=24)
    an = analytic_modes(family, 8, fe.length)
    x, w = gauss_rule(fe.length, an.wavenumbers[-1])
    overlap = np.diag((fe.shape(x) * w) @ an.shape(x).T) / fe.length
    assert np.all(overlap > 0.99)


@pytest.mark.parametrize("family", FAMILIES)
def test_rigid_modes_separated(family):
    sol = fe_solution(family, 5, LENGTH[family], elements=30)
    rigid, elastic, L = sol.rigid, sol.elastic, LENGTH[family]
    assert rigid.count == RIGID[family] and elastic.count == 5
    assert rigid.source == "fe-rigid" and np.all(rigid.wavenumbers == 0.0)
    assert sol.rigid_residual < 1e-8 and sol.rigid_eigenvalue_ratio < 1e-12
    assert np.all(sol.eigenvalues > 0.0)
    if rigid.count:
        np.testing.assert_allclose(rigid.invariants.gram / L, np.eye(rigid.count), atol=1e-12)
        assert np.abs(rigid.invariants.stiffness_gram).max() < 1e-12 * sol.eigenvalues[0] * L
        # elastic modes are M-orthogonal to the rigid fields 1 and x: no momentum about
        # the pin (pinned-free), no momentum at all (free-free)
        inv = elastic.invariants
        assert np.abs(inv.first_moment if family == "beam-pinned-free"
                      else inv.integral).max() < 1e-12 * L
        if family == "beam-free-free":
            assert np.abs(inv.first_moment).max() < 1e-12 * L * L
    assert fe_rigid_modes(family, L, elements=30).count == RIGID[family]


def test_rigid_fields_are_translation_and_rotation():
    L = 0.25
    x = np.linspace(0, L, 7)
    r = fe_rigid_modes("beam-free-free", L, elements=10).shape(x)
    np.testing.assert_allclose(r[0], 1.0, atol=1e-12)
    np.testing.assert_allclose(r[1], np.sqrt(12.0) * (x - L / 2) / L, atol=1e-12)
    pin = fe_rigid_modes("beam-pinned-free", L, elements=10).shape(x)
    np.testing.assert_allclose(pin[0], np.sqrt(3.0) * x / L, atol=1e-12)


def test_derivatives_consistent_with_values():
    """Slopes/curvatures are the derivatives of the piecewise polynomials, inside elements."""
    for family, element in (("beam-cantilever", "hermite"), ("bar-clamped-free", "P3")):
        fe = fe_modes(family, 4, 1.0, element=element, elements=10)
        x = np.array([0.0137, 0.5051, 0.9449])   # away from nodes (multiples of 0.1)
        eps = 1e-6
        for d in (1, 2):
            fd = (fe.shape(x + eps, d - 1) - fe.shape(x - eps, d - 1)) / (2 * eps)
            np.testing.assert_allclose(fe.shape(x, d), fd, rtol=1e-5, atol=1e-5)
    # Hermite slopes are continuous across nodes; P1 curvature is zero
    fe = fe_modes("beam-free-free", 3, 1.0, elements=10)
    node = 0.3
    np.testing.assert_allclose(fe.shape(node - 1e-12, 1), fe.shape(node + 1e-12, 1), atol=1e-8)
    assert np.all(fe_modes("bar-free-free", 3, 1.0, element="P1", elements=20).shape(
        [0.2, 0.55], 2) == 0.0)


def test_dense_and_sparse_solvers_agree():
    a = fe_modes("beam-free-free", 8, 0.25, elements=100, solver="dense")
    b = fe_modes("beam-free-free", 8, 0.25, elements=100, solver="sparse")
    np.testing.assert_allclose(a.wavenumbers, b.wavenumbers, rtol=1e-11)
    x = np.linspace(0, 0.25, 50)
    np.testing.assert_allclose(a.shape(x), b.shape(x), atol=1e-8)


def test_element_names_and_defaults():
    assert "P2 x 720 elements" in fe_modes("bar-free-free", 30, 1.5).description
    assert "hermite x 64 elements" in fe_modes("beam-cantilever", 2, 0.25).description
    assert "P3 x 20" in fe_modes("bar-free-free", 3, 1.0, element="p3", elements=20).description
    assert "hermite" in fe_modes("beam-cantilever", 2, 0.25, element="Hermite",
                                 elements=8).description


@pytest.mark.parametrize("kwargs, words", [
    (dict(family="beam-cantilever", count=25, elements=10), ["count = 25", "at most 20",
                                                             "elements"]),
    (dict(family="bar-free-free", count=3, element="hermite"), ["element 'hermite'",
                                                                "P1, P2"]),
    (dict(family="beam-free-free", count=3, element="P1"), ["element 'P1'", "hermite"]),
    (dict(family="bar-free-free", count=3, element="Q7"), ["unknown element 'Q7'", "P2"]),
    (dict(family="bar-free-free", count=0), ["count must be a positive integer"]),
    (dict(family="bar-free-free", count=2.5), ["count must be a positive integer"]),
    (dict(family="bar-free-free", count=3, elements=0), ["elements must be a positive"]),
    (dict(family="bar-free-free", count=3, elements=10, mesh="rod-1.5m"), ["either elements",
                                                                          "mesh"]),
    (dict(family="bar-free-free", count=3, mesh="no-such-mesh"), ["mesh 'no-such-mesh'",
                                                                 "rod-1.5m"]),
    (dict(family="bar-fixed", count=3), ["unknown mode family"]),
])
def test_error_messages(kwargs, words):
    kwargs.setdefault("length", 1.5)
    with pytest.raises(ValueError) as info:
        fe_modes(**kwargs)
    for word in words:
        assert word in str(info.value)


def test_mesh_files_rejected_unless_1d_line_mesh(tmp_path):
    tri = tmp_path / "tri.vtk"
    meshio.write(tri, meshio.Mesh(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]]),
                                  [("triangle", np.array([[0, 1, 2]]))]))
    with pytest.raises(ValueError, match="is not a 1D line mesh: it has cells triangle"):
        fe_modes("bar-free-free", 2, 1.0, mesh=tri)
    along_y = tmp_path / "y.vtk"
    meshio.write(along_y, meshio.Mesh(np.array([[0, 0, 0], [0, 0.5, 0], [0, 1.0, 0]]),
                                      [("line", np.array([[0, 1], [1, 2]]))]))
    with pytest.raises(ValueError, match="along x"):
        fe_modes("bar-free-free", 1, 1.0, mesh=along_y)
    gap = tmp_path / "gap.vtk"
    meshio.write(gap, meshio.Mesh(np.array([[0, 0, 0], [0.4, 0, 0], [0.6, 0, 0], [1.0, 0, 0]]),
                                  [("line", np.array([[0, 1], [2, 3]]))]))
    with pytest.raises(ValueError, match="single chain"):
        fe_modes("bar-free-free", 1, 1.0, mesh=gap)
    with pytest.raises(ValueError, match="spans 0..1.5 m but the body length is 2"):
        fe_modes("bar-free-free", 2, 2.0, mesh="rod-1.5m")
    # a cell naming a point the file does not have (an IndexError before; -1 wrapped round)
    for cell, named in (([0, 5], "point 5 of 2"), ([-1, 0], "point -1 of 2")):
        bad = tmp_path / "bad.vtu"
        meshio.write(bad, meshio.Mesh(np.array([[0, 0, 0], [1.0, 0, 0]]), [("line", np.array([cell]))]))
        with pytest.raises(ValueError, match=named):
            fe_modes("bar-free-free", 1, 1.0, mesh=bad)


def test_mesh_roundtrip_and_graded_mesh(tmp_path):
    mesh = graded_line(0.25, 50, 0.19, ratio=2.0)
    assert np.any(np.isclose(mesh.p[0], 0.19, rtol=0, atol=1e-15))
    h = np.diff(mesh.p[0])
    assert 1.6 < h.max() / h.min() < 2.4
    path = write_line_mesh(mesh, tmp_path / "beam.vtk")
    assert meshio.read(path).points.shape == (51, 3)
    back = read_line_mesh(path, 0.25)
    np.testing.assert_array_equal(back.p, mesh.p)
    a = fe_modes("beam-pinned-free", 4, 0.25, mesh=path)
    b = fe_modes("beam-pinned-free", 4, 0.25, mesh=mesh)
    np.testing.assert_array_equal(a.wavenumbers, b.wavenumbers)


def test_shipped_meshes_are_what_make_meshes_writes(tmp_path):
    import importlib.util

    spec = importlib.util.spec_from_file_location("make_meshes", MESH_DIR / "make_meshes.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    for path in module.main(tmp_path):
        shipped = meshio.read(MESH_DIR / path.name)
        made = meshio.read(path)
        np.testing.assert_array_equal(shipped.points, made.points)
        np.testing.assert_array_equal(shipped.cells[0].data, made.cells[0].data)
        x = read_line_mesh(path.stem, module.MESHES[path.stem]["length"]).p[0]
        assert module.MESHES[path.stem]["toward"] in x


# --- compare: crossval helpers and the `modes` subcommand -------------------------------

def test_mac_and_rate_fit():
    from fem_impact.compare.crossval import mac_matrix, mac_summary
    from fem_impact.compare.convergence.rates import fitted_rate

    an = analytic_modes("beam-cantilever", 5, 0.25)
    summary = mac_summary(mac_matrix(an, an))
    assert summary["diag_min"] > 1 - 1e-12 and summary["offdiag_max"] < 1e-12
    h = 1.0 / np.array([8, 16, 32, 64, 128, 256])
    err = np.maximum(1e-6 * (h / h[0]) ** 4, 2e-13)      # the last point sits on a floor
    fit = fitted_rate(h, err, floor=1e-11)
    assert abs(fit.rate - 4.0) < 1e-9 and fit.used.tolist() == [True] * 5 + [False]
    with pytest.raises(ValueError, match="at least 2 errors"):
        fitted_rate(h, np.full(6, 1e-15))


def _cli(argv):
    from fem_impact.compare.modes_cli import register

    parser = argparse.ArgumentParser(prog="fem-impact")
    register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(argv)
    return args.handler(args)


def test_cli_table_json_and_errors(capsys):
    assert _cli(["modes", "beam-cantilever", "--count", "3", "--length", "0.25",
                 "--elements", "20"]) == 0
    out = capsys.readouterr().out
    assert "hermite x 20 elements" in out and "fitted frequency-error rates" in out
    header = out.splitlines()[2].split()        # [family] line, description, column names
    legend = next(line for line in out.splitlines() if line.startswith("columns: "))
    for name in header[1:]:                     # every column the table prints is explained
        assert name.replace("_", " ") in legend.replace("_", " "), name
    assert _cli(["modes", "bar-clamped-free", "--count", "2", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["element"] == "P2" and len(report["frequency_errors"]) == 2
    assert _cli(["modes", "bar-free-free", "--element", "hermite"]) == 2
    assert "element 'hermite'" in capsys.readouterr().err
    assert _cli(["modes", "no-such-family"]) == 2
    assert "unknown family or scene" in capsys.readouterr().err
    assert _cli(["modes", "beam-cantilver"]) == 2
    assert "(did you mean 'beam-cantilever'?)" in capsys.readouterr().err


def test_cli_blended_mass(capsys):
    assert _cli(["modes", "beam-free-free", "--count", "4", "--elements", "40", "--mass",
                 "blended", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["mass"] == "blended" and report["rates"]["expected"] == 6
    assert "blended mass" in report["description"]
    with pytest.raises(SystemExit) as info:
        _cli(["modes", "bar-free-free", "--mass", "lumped"])
    assert info.value.code == 2
    assert "invalid choice: 'lumped'" in capsys.readouterr().err


def test_cli_scene_specs():
    from fem_impact.compare.modes_cli import scene_mode_specs

    specs = scene_mode_specs("transverse-free")
    assert specs[0]["family"] == "beam-pinned-free" and specs[0]["length"] == 0.25
    with pytest.raises(ValueError, match="unknown built-in scene"):
        scene_mode_specs("no-such-scene")
