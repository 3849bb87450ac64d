"""A plane-stress body (`theory = "plane-stress"`) as a FlexibleModel (docs/plane-stress.md).

The body's modes and invariants come from `modal.plane_stress` (FE matrices of a 2D mesh);
everything the simulator reads (S̄, s_x, m_θf, G, the diagonal modal blocks, S at the
contact point) has the meaning it has for the 1D bodies (`fem_impact.model.bodies`), so
`fem_impact.model.equations` and the kernel run it unchanged. The frame's origin is the
mid-line point x = 0 (the struck end, the pin or the clamp), its x axis the mid-line
through the centre of mass; the contact point is a boundary dof location (x, y).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fem_impact.model.bodies import FlexibleModel
from fem_impact.errors import SceneError
from fem_impact.scene.description import FlexibleBody

DEFAULT_ACROSS = 2            # elements across the height of a generated rectangle


@dataclass(frozen=True)
class PlaneStressModel(FlexibleModel):
    """FlexibleModel of a plane-stress body; `fe` holds its `PlaneStressModes`."""
    fe: object = None
    contact_width: float = 0.0      # m: face patch a contact's force spreads over (0: a node)
    family: str = ""                # the scene's mode family (it names the frame)

    @property
    def coupled(self):
        """G ≠ 0 is assembled only for a body that turns (`plane_stress_model`)."""
        return self.gyro.shape[0] > 0

    @property
    def frequencies(self):
        return self.fe.omega

    def set_frequencies(self):
        """One mode set: the 2D modes in frequency order (rad/s)."""
        return [self.frequencies]

    def modes_for_frequency(self, target):
        """(modes it has, modes up to `target` rad/s): all if the highest reaches it, else
        the count scaled by target/ω_max (the strip's axial modes grow linearly in ω, its
        bending ones like √ω: a linear extrapolation does not under-count)."""
        n, top = self.n, float(self.fe.omega[-1])
        return n, n if top >= target else int(np.ceil(n * target / top))

    def mode_summary(self):
        """What `run --json` lists under modes.BODY."""
        from skfem import MeshQuad
        body = self.fe.body
        kind = "quads (Q2)" if isinstance(body.mesh, MeshQuad) else "triangles (P2)"
        return [{"family": self.family, "count": self.n, "source": "fe (plane stress)",
                 "theory": "plane-stress", "attachment": self.fe.attachment,
                 "description": f"plane stress, {body.mesh.t.shape[1]} {kind}, thickness "
                                f"{body.thickness:.4g} m, {body.basis.N} DOFs",
                 "frequencies_rad_s": self.frequencies.tolist()}]

    def midline_shapes(self, x):
        """(2, len(x), n): S at the mid-line points (x, 0), interpolated in the elements."""
        x = np.atleast_1d(np.asarray(x, float))
        probe = self.fe.body.basis.probes(np.vstack([x, np.zeros_like(x)]))
        return (probe @ self.fe.phi).reshape(2, len(x), self.n)

    def location(self, x, y):
        from fem_impact.modal.plane_stress import nearest_location
        return nearest_location(self.fe.body, (x, y), boundary=True)

    def shape_matrix(self, x, y=0.0):
        """S at the boundary dof location nearest (x, y) (m): (2, n)."""
        return self.fe.shape(self.location(x, y))

    def contact_point(self, position, outward):
        """(x, y, S) of a contact at `position` facing `outward` (unit vector in the frame):
        the boundary dof location it touches (`modal.plane_stress.contact_location`; for a
        position (x, y), the boundary dof location nearest that point) and S,
        the mean of the modes over the face patch of width `contact_width` around it (the
        node's S for width 0 or a patch narrower than the facets; `modal.plane_stress.face_mean`)."""
        from fem_impact.modal.plane_stress import contact_location, face_mean, nearest_location
        if self.fe.body.mirrored and abs(outward[1]) > abs(outward[0]):
            raise SceneError(f"bodies.{self.name}.modes.symmetric", "symmetric modes take a contact "
                             "on the mid-line along the body's axis; this one strikes a face: remove it")
        body = self.fe.body
        k = (nearest_location(body, position, boundary=True) if isinstance(position, tuple)
             else contact_location(body, position, outward))
        x, y = body.locations[:, k]
        mean = face_mean(body, k, outward, self.contact_width) if self.contact_width > 0 else None
        return float(x), float(y), (self.fe.shape(k) if mean is None else mean @ self.fe.phi)


def default_elements(body: FlexibleBody, height: float):
    """[nx, ny] of the generated rectangle when `modes.elements` is not given: two Q2
    elements across the height, and along the length 2 per mode counted (plus 4), at
    least L/h so that no element is longer than high. On the paper's rod at 320 modes this
    mesh moves e by 7e-7 from one 1.5 times finer (docs/plane-stress.md)."""
    count = body.modes.count
    nx = max(int(np.ceil(body.length / height)), 2 * (count + 2))
    return nx, DEFAULT_ACROSS


def plane_stress_model(body: FlexibleBody) -> PlaneStressModel:
    """The plane-stress model of `body` (its scene fields checked by `fem_impact.scene.loading`)."""
    from fem_impact.modal import plane_stress as ps
    path = f"bodies.{body.name}"
    spec = body.modes
    height = body.height
    try:
        if spec.mesh is not None:
            mesh = ps.read_plane_mesh(spec.mesh, body.length)
        else:
            nx, ny = spec.elements if spec.elements is not None else default_elements(body, height)
            mesh = ps.rectangle(body.length, height, nx, ny // 2 if spec.symmetric else ny,
                                half=spec.symmetric)
        fe_body = ps.assemble(mesh, body.density, body.area / height, body.youngs_modulus,
                              body.poisson_ratio, mirrored=spec.symmetric)
        attachment = ps.FAMILY_ATTACHMENT[spec.family]
        modes = ps.frame_modes(fe_body, spec.count, attachment)
    except ValueError as exc:
        raise SceneError(f"{path}.modes", str(exc)) from None
    inv = ps.frame_invariants(modes, gyroscopic="theta" not in body.held)
    c_diag = 2.0 * spec.damping_ratio * modes.omega * inv.m_diag
    return PlaneStressModel(body.name, inv.mass, body.length, float(inv.first_moment[0]),
                            inv.inertia_origin, (), (), inv.sbar, inv.s_x, inv.m_theta_f,
                            inv.m_diag, inv.k_diag, c_diag, inv.gyro, fe=modes,
                            contact_width=height if body.contact_width is None else body.contact_width,
                            family=spec.family)
