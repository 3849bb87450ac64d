"""Plane-stress bodies: FE invariants against closed forms, frame conventions, scene fields."""

from __future__ import annotations

import meshio
import numpy as np
import pytest
from skfem import Basis, BilinearForm, ElementTriP2, ElementVector, asm

from fem_impact import SceneError, load_scene
from fem_impact.modal import plane_stress as ps
from fem_impact.model.system import build_system

L, H, T = 0.5, 0.04, 0.01            # m: a small slender strip
E, RHO, NU = 7.1e10, 2700.0, 0.3
MASS = RHO * L * H * T


def rigid_closed_form(length, height):
    """(m, c₀, I_O) of the rectangle [0, L] × [−h/2, h/2] of thickness T."""
    m = RHO * T * length * height
    return m, np.array([m * length / 2, 0.0]), m * (length**2 / 3 + height**2 / 12)


def check_rigid(body, length, height):
    m, c0, inertia = rigid_closed_form(length, height)
    inv = ps.frame_invariants(ps.frame_modes(body, 4, "free-free"), gyroscopic=False)
    # quadratic fields are in the P2/Q2 space and the consistent mass integrates their
    # products exactly: only round-off is left
    assert inv.mass == pytest.approx(m, rel=1e-12)
    assert np.abs(inv.first_moment - c0).max() <= 1e-12 * m * length
    assert inv.inertia_origin == pytest.approx(inertia, rel=1e-12)


def test_rigid_invariants_of_the_generated_rectangle():
    check_rigid(ps.assemble(ps.rectangle(L, H, 12, 2), RHO, T, E, NU), L, H)


def test_rigid_invariants_of_a_triangle_mesh_file_shifted_to_the_centroid(tmp_path):
    # a rectangle on 0 <= y <= h (not centred), split into triangles: read_plane_mesh
    # moves it so that the centroid is on y = 0 and the invariants are the centred ones
    x, y = np.meshgrid(np.linspace(0, L, 9), np.linspace(0, H, 3), indexing="ij")
    pts = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    idx = np.arange(x.size).reshape(x.shape)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    tris = np.vstack([np.column_stack([a, b, c]), np.column_stack([a, d, c])])  # half clockwise
    path = tmp_path / "strip.vtk"
    meshio.write(path, meshio.Mesh(pts, [("triangle", tris)]))
    mesh = ps.read_plane_mesh(str(path), L)
    assert mesh.p[1].min() == pytest.approx(-H / 2, abs=1e-15)
    check_rigid(ps.assemble(mesh, RHO, T, E, NU), L, H)


def test_mesh_file_checks(tmp_path):
    path = tmp_path / "line.vtk"
    meshio.write(path, meshio.Mesh(np.array([[0, 0, 0], [L, 0, 0.0]]), [("line", np.array([[0, 1]]))]))
    with pytest.raises(ValueError, match="2D mesh"):
        ps.read_plane_mesh(str(path))


@pytest.fixture(scope="module")
def body():
    return ps.assemble(ps.rectangle(L, H, 24, 2), RHO, T, E, NU)


@pytest.mark.parametrize("attachment", ps.ATTACHMENTS)
def test_modes_are_orthonormal_and_in_the_frame(body, attachment):
    modes = ps.frame_modes(body, 8, attachment)
    inv = ps.frame_invariants(modes, gyroscopic=True)
    M, K, phi = body.mass_matrix, body.stiffness_matrix, modes.phi
    gram, stiff = phi.T @ M @ phi, phi.T @ K @ phi
    assert np.abs(gram - MASS * np.eye(8)).max() <= 1e-10 * MASS
    assert np.abs(stiff - np.diag(np.diag(stiff))).max() <= 1e-9 * np.diag(stiff).max()
    assert np.allclose(inv.k_diag / inv.m_diag, modes.omega**2, rtol=1e-10)
    assert np.all(np.diff(modes.omega) > 0) and modes.omega[0] > 0
    scale = MASS * L
    if attachment == "free-free":          # orthogonal to the three rigid motions
        assert np.abs(inv.sbar).max() <= 1e-10 * MASS and np.abs(inv.m_theta_f).max() <= 1e-10 * scale
    if attachment == "pinned-free":        # orthogonal to the rotation about the pin, pin fixed
        assert np.abs(inv.m_theta_f).max() <= 1e-10 * scale
        end = ps.face_mean(body, ps.nearest_location(body, (0, 0)), (-1.0, 0.0), 2 * H)
        assert np.abs(end @ modes.phi).max() <= 1e-12 * np.abs(modes.phi).max()   # the end face's mean
        assert np.abs(inv.sbar).max() > 0.1 * MASS
    if attachment == "cantilever":         # the whole end face held
        face = np.nonzero(body.locations[0] == 0.0)[0]
        assert np.abs(modes.displacements(np.ones(8))[:, face]).max() == 0.0


def test_gyroscopic_matrix_against_its_own_quadrature(body):
    """G = ∫ρt SᵀJS from the dof-wise turn equals the bilinear form ρt v·(J u) assembled."""
    modes = ps.frame_modes(body, 6, "free-free")
    inv = ps.frame_invariants(modes, gyroscopic=True)
    form = BilinearForm(lambda u, v, w: RHO * T * (-v[0] * u[1] + v[1] * u[0]))
    G = modes.phi.T @ asm(form, body.basis) @ modes.phi
    assert np.abs(inv.gyro - G).max() <= 1e-12 * MASS
    assert np.abs(inv.gyro + inv.gyro.T).max() == 0.0
    assert ps.frame_invariants(modes, gyroscopic=False).gyro.shape == (0, 0)


def test_triangles_and_quads_agree(body):
    tri = ps.assemble(ps.rectangle(L, H, 24, 2).to_meshtri(), RHO, T, E, NU)
    assert isinstance(tri.basis.elem, ElementVector) and isinstance(tri.basis.elem.elem, ElementTriP2)
    w_quad, w_tri = ps.frame_modes(body, 4, "free-free").omega, ps.frame_modes(tri, 4, "free-free").omega
    assert np.allclose(w_tri, w_quad, rtol=2e-2)        # same mesh density, different elements


def test_contact_point_faces_the_other_body(body):
    assert np.allclose(body.locations[:, ps.contact_location(body, 0.0, (-1.0, 0.0))], [0.0, 0.0])
    assert np.allclose(body.locations[:, ps.contact_location(body, 0.375, (0.0, 1.0))], [0.375, H / 2])
    assert np.allclose(body.locations[:, ps.contact_location(body, 0.4, (0.0, -1.0))], [38 * L / 48, -H / 2])


PLANE = ['bodies.rod.theory="plane-stress"', "bodies.rod.height=0.02", "bodies.rod.modes.count=12",
         "bodies.rod.modes.elements=[40, 2]"]


def test_scene_builds_a_plane_stress_body_with_the_1d_mass():
    scene = load_scene("axial-free", PLANE)
    rod = scene.bodies["rod"]
    assert rod.theory == "plane-stress" and rod.height == 0.02 and rod.modes.elements == (40, 2)
    system = build_system(scene)
    model = system.models[1]
    assert model.mass == pytest.approx(4.0, rel=1e-12)
    assert model.gyro.shape == (0, 0) and not model.coupled       # held θ: no G assembled
    assert system.contacts[0].b.material == 0.0 and system.contacts[0].b.material_y == 0.0


def test_transverse_contact_on_the_face_and_gyro_when_turning():
    scene = load_scene("transverse-free", ['bodies.beam.theory="plane-stress"', "bodies.beam.modes.count=6",
                                           "bodies.beam.modes.elements=[20, 2]"])
    system = build_system(scene)
    beam, side = system.models[0], system.contacts[0].a
    h = np.sqrt(12 * 2.1e-8 / 1.92e-4)            # from I = A h²/12
    assert scene.bodies["beam"].height == pytest.approx(h)
    assert side.material == pytest.approx(0.19, abs=0.25 / 40) and side.material_y == pytest.approx(h / 2)
    assert beam.coupled and beam.gyro.shape == (6, 6)
    # the stop sits at the face point: zero gap at t = 0
    assert system.contacts[0].indentation(system.models, system.q_base) == pytest.approx(0.0, abs=1e-15)
    assert system.layout.side_y[0, 0] == side.material_y
    # the point is on the face, h/2 off the mid-line, in the kernel's equations too
    from fem_impact.model.motion import side_point
    point, _ = side_point(system.layout, 0, 0, system.q_base)
    assert np.allclose(point, [side.material, h / 2], rtol=0, atol=1e-15)


@pytest.mark.parametrize("override, field, message", [
    (['bodies.rod.theory="plane-stress"'], "bodies.rod.height", "in-plane depth"),
    (['bodies.rod.theory="timoshenko"'], "bodies.rod.theory", "needs beam modes"),
    (['bodies.rod.theory="euler-bernoulli"'], "bodies.rod.theory", "needs beam modes"),
    (["bodies.rod.modes.symmetric=true"], "bodies.rod.modes.symmetric", "plane-stress"),
    (PLANE[:2] + ["bodies.rod.shear_modulus=30e9"], "bodies.rod.shear_modulus", "does not apply"),
    (PLANE[:2] + ['bodies.rod.modes.element="P2"'], "bodies.rod.modes.element", "unknown field"),
    (["bodies.rod.height=0.02"], "bodies.rod.height", "plane-stress"),
    (PLANE[:2] + ["bodies.rod.modes.elements=40"], "bodies.rod.modes.elements", "nx, ny"),
    (PLANE[:2] + ['bodies.rod.modes.source="analytic"'], "bodies.rod.modes.source", "FE modes"),
    (PLANE[:2] + ["bodies.rod.moment_of_inertia=1.0"], "bodies.rod.moment_of_inertia", "does not apply"),
    (PLANE[:2] + ['bodies.rod.modes.mesh="nowhere.vtk"'], "bodies.rod.modes", "neither a file"),
])
def test_bad_plane_stress_fields(override, field, message):
    with pytest.raises(SceneError, match=message) as info:
        build_system(load_scene("axial-free", override))
    assert info.value.field == field


def test_run_lists_the_plane_stress_modes_and_the_midline_moves():
    from fem_impact import history, simulate
    from fem_impact.results.history import body_field
    result = simulate(load_scene("axial-free", PLANE))
    (entry,) = result.to_dict()["modes"]["rod"]
    assert entry["theory"] == "plane-stress" and entry["count"] == 12 and entry["family"] == "bar-free-free"
    assert entry["attachment"] == "free-free" and entry["source"] == "fe (plane stress)"
    assert entry["description"].startswith("plane stress, 80 quads (Q2)")
    model = result.system.models[1]
    # the frequencies listed are the 2D modes' eigenvalues, ascending (run --json, as for 1D
    # sets); the equations' √(k/m) after the Rayleigh–Ritz step agrees to the eigensolver's
    # tolerance (measured 1e-10 relative), not to round-off
    omega = np.asarray(entry["frequencies_rad_s"])
    assert omega.shape == (12,) and np.all(np.diff(omega) > 0)
    assert np.allclose(omega, np.sqrt(model.k_diag / model.m_diag), rtol=1e-8)
    # mid-line shapes interpolate the nodal ones: exact at a dof location
    loc = ps.nearest_location(model.fe.body, (0.75, 0.0))
    assert np.allclose(model.midline_shapes([0.75])[:, 0], model.fe.shape(loc), rtol=0, atol=1e-12)
    y = result.trajectory.states[-1]
    pos, vel, strain, _ = body_field(result, "rod", y, np.array([0.0, 0.75, 1.5]))
    q = result.system.full(y)[0][result.system.offsets[1]:]
    assert np.allclose(pos[1], q[:2] + [0.75, 0.0] + model.fe.shape(loc) @ q[3:], rtol=0, atol=1e-14)
    assert np.isnan(strain).all()
    assert history(result).t.size > 0


def test_symmetric_half_gives_the_symmetric_modes_of_the_whole():
    whole = ps.assemble(ps.rectangle(L, H, 24, 2), RHO, T, E, NU)
    half = ps.assemble(ps.rectangle(L, H, 24, 1, half=True), RHO, T, E, NU, mirrored=True)
    w_half = ps.frame_modes(half, 3, "free-free").omega
    full = ps.frame_modes(whole, 16, "free-free")
    end = ps.nearest_location(whole, (0.0, 0.0))
    symmetric = full.omega[np.abs(full.shape(end)[0]) > 1e-6 * np.abs(full.shape(end)[0]).max()]
    assert np.allclose(w_half, symmetric[:3], rtol=1e-10)         # the same subspace, the same mesh
    inv = ps.frame_invariants(ps.frame_modes(half, 3, "free-free"), gyroscopic=True)
    m, c0, inertia = rigid_closed_form(L, H)
    assert inv.mass == pytest.approx(m, rel=1e-12) and inv.inertia_origin == pytest.approx(inertia, rel=1e-12)
    assert inv.first_moment[1] == 0.0 and not inv.sbar[1].any() and not inv.m_theta_f.any() and not inv.gyro.any()
    assert np.abs(inv.sbar[0]).max() <= 1e-10 * m                 # free–free: no translation left
    with pytest.raises(ValueError, match="pinned body turns"):
        ps.frame_modes(half, 3, "pinned-free")


def test_symmetric_scene_and_its_checks():
    system = build_system(load_scene("axial-free", PLANE + ["bodies.rod.modes.symmetric=true"]))
    assert system.models[1].fe.body.mirrored and system.models[1].fe.omega[0] == pytest.approx(
        np.pi / 1.5 * np.sqrt(98e9 / (4.0 / (np.pi * 1e-4 * 1.5))), rel=1e-3)   # axial mode 1 first
    with pytest.raises(SceneError, match="strikes a face"):
        build_system(load_scene("free-beam", ['bodies.beam.theory="plane-stress"', "bodies.beam.modes.count=4",
                                                    "bodies.beam.modes.symmetric=true"]))
    with pytest.raises(SceneError, match="even ny"):
        load_scene("axial-free", PLANE[:3] + ["bodies.rod.modes.elements=[40, 3]", "bodies.rod.modes.symmetric=true"])


def test_face_mean_is_the_mean_over_the_patch(body):
    ex, ey, pos, _ = body.fields
    end = ps.contact_location(body, 0.0, (-1.0, 0.0))
    b = ps.face_mean(body, end, (-1.0, 0.0), H)               # the whole end face
    assert np.allclose(b @ np.column_stack([ex, ey, pos]), [[1, 0, 0], [0, 1, 0]], rtol=0, atol=1e-14)
    y2 = np.zeros_like(pos)
    y2[body.ix] = body.locations[1] ** 2                        # mean of y² over the face: h²/12
    assert (b @ y2)[0] == pytest.approx(H**2 / 12, rel=1e-12)
    top = ps.contact_location(body, 0.375, (0.0, 1.0))
    patch = ps.face_mean(body, top, (0.0, 1.0), 4 * L / 24)     # 4 facets of the top face
    assert np.allclose(patch @ pos, [0.375, H / 2], rtol=0, atol=1e-14)
    assert ps.face_mean(body, top, (0.0, 1.0), 0.1 * L / 24) is None     # narrower than a facet


def test_contact_width_is_a_plane_stress_field():
    with pytest.raises(SceneError, match="plane-stress") as info:
        load_scene("axial-free", ["bodies.rod.contact_width=0.01"])
    assert info.value.field == "bodies.rod.contact_width"
    system = build_system(load_scene("axial-free", PLANE + ["bodies.rod.contact_width=0"]))
    end = ps.nearest_location(system.models[1].fe.body, (0.0, 0.0))
    assert np.array_equal(system.contacts[0].b.shape, system.models[1].fe.shape(end))


def test_contact_at_a_given_boundary_point():
    over = ['bodies.beam.theory="plane-stress"', "bodies.beam.modes.count=6", "bodies.beam.modes.elements=[20, 2]"]
    h = np.sqrt(12 * 2.1e-8 / 1.92e-4)
    by_x = build_system(load_scene("transverse-free", over)).contacts[0].a
    by_point = build_system(load_scene("transverse-free", over + [f"contacts.impact.position=[0.19, {float(h / 2)!r}]"])).contacts[0].a
    assert (by_point.material, by_point.material_y) == (by_x.material, by_x.material_y)
    assert np.array_equal(by_point.shape, by_x.shape)
    with pytest.raises(SceneError, match="off the body"):
        load_scene("transverse-free", over + ["contacts.impact.position=[0.3, 0.0]"])
    with pytest.raises(SceneError, match="must be a number"):
        load_scene("transverse-free", ["contacts.impact.position=[0.19, 0.0]"])     # 1D: x only


@pytest.fixture(scope="module", params=[("free-beam", 1), ("transverse-rigid", 0)])
def turning_strip(request):
    """Turning plane-stress beams (G assembled), 8 modes on a 16 × 2 mesh: free–free
    (S̄ = m_θf = 0) and clamped (S̄, m_θf ≠ 0)."""
    scene, index = request.param
    return build_system(load_scene(scene, ['bodies.beam.theory="plane-stress"', "bodies.beam.modes.count=8",
                                           "bodies.beam.modes.elements=[16, 2]"])).models[index]


@pytest.mark.parametrize("seed", [1, 2])
def test_floating_frame_inertia_is_the_fe_kinetic_energy(turning_strip, seed):
    """½ q̇ᵀM(q)q̇ from the invariants (m, c₀, I_O, S̄, s_x, m_θf, M_ff, G) equals ½ vᵀ M_FE v
    of the FE velocity field v = Aᵀ Ṙ + θ̇ J (x̄ + Φq) + Φq̇ (body axes) for a turning,
    deformed strip; likewise p and the angular momentum about the frame origin. Exact
    algebra on the same matrices: 1e-12. A wrong sign of G or of m_θf fails it."""
    model = turning_strip
    body, phi = model.fe.body, model.fe.phi
    M = body.mass_matrix
    ex, ey, pos, _ = body.fields
    rng = np.random.default_rng(seed)
    q = np.concatenate([[0.01, -0.02, 0.4], 1e-3 * rng.standard_normal(model.n)])
    qd = np.concatenate([[0.5, -0.2, 7.0], 0.3 * rng.standard_normal(model.n)])
    A = np.array([[np.cos(q[2]), -np.sin(q[2])], [np.sin(q[2]), np.cos(q[2])]])
    vr = A.T @ qd[:2]
    u = pos + phi @ q[3:]
    v = vr[0] * ex + vr[1] * ey + qd[2] * body.turn(u) + phi @ qd[3:]
    kinetic = 0.5 * v @ M @ v
    assert model.kinetic_energy(q, qd) == pytest.approx(kinetic, rel=1e-12)
    assert 0.5 * qd @ model.mass_matrix(q) @ qd == pytest.approx(kinetic, rel=1e-12)
    p, h, inertia, _ = model.momenta(q, qd)
    assert np.allclose(A.T @ p, [ex @ M @ v, ey @ M @ v], rtol=1e-12, atol=0)
    assert h == pytest.approx(body.turn(u) @ M @ v, rel=1e-12)           # ∫ρt (u × v) dA
    assert inertia == pytest.approx(u @ M @ u, rel=1e-12)


def test_a_scene_runs_a_triangle_mesh_file(tmp_path):
    """The rod from a meshio file of P2 triangles (on 0 <= y <= h: re-centred) against the
    generated Q2 rectangle of the same nodes: the same e (measured 3e-9 apart)."""
    from fem_impact import simulate
    mesh = ps.rectangle(1.5, 0.02, 60, 2).to_meshtri()
    points = np.column_stack([mesh.p[0], mesh.p[1] + 0.01, np.zeros(mesh.p.shape[1])])
    path = tmp_path / "rod.vtu"
    meshio.write(path, meshio.Mesh(points, [("triangle", mesh.t.T)]))
    base = ['bodies.rod.theory="plane-stress"', "bodies.rod.height=0.02", "bodies.rod.modes.count=30"]
    tri = simulate(load_scene("axial-free", base + [f'bodies.rod.modes.mesh="{path}"']))
    quad = simulate(load_scene("axial-free", base + ["bodies.rod.modes.elements=[60, 2]"]))
    assert isinstance(tri.system.models[1].fe.body.mesh, type(mesh))
    assert abs(tri.e - quad.e) < 1e-6
