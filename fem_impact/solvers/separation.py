"""When are the bodies separated for good?

After a contact ends the gap may close again only through vibration: the contact point's
deviation δ from its rigid-body-equivalent motion is a linear functional cᵀq of the modal
coordinates, bounded by Cauchy–Schwarz as |n·δ| ≤ √(cᵀK⁻¹c) · √(2 E_vib), with E_vib the
body's energy beyond its rigid-equivalent motion (conserved in free flight). So once the
gap exceeds twice the sum of these bounds (with a margin) while the rigid-equivalent
motion separates the contact points, no re-contact can occur while that motion lasts.
"""

from __future__ import annotations

import numpy as np

from fem_impact.model.bodies import FlexibleModel, rotation
from fem_impact.results.restitution import normal_relative_velocity, rigid_model, rigid_velocities
from fem_impact.results.rigid_equivalent import rigid_content, vibration_energy

MARGIN = 1.2


def deviation_shapes(model: FlexibleModel, held, x: float, theta0: float, y: float = 0.0,
                     shape=None) -> np.ndarray:
    """(2, n) local deviation of material point (x, y) from the rigid projection, per mode;
    `shape`: the contact's S there, if known (a plane-stress contact's is a face mean)."""
    shape = model.shape_matrix(x, y) if shape is None else shape
    fields, coeff = rigid_content(model, held, theta0)
    if not fields:
        return shape
    at_x = [field if kind == "t" else np.array([-y, x]) for kind, field in fields]
    return shape - np.array(at_x).T @ coeff


class SeparationCheck:
    """Callable stop criterion for `fem_impact.solvers.scipy_ivp.integrate`."""

    def __init__(self, system):
        self.system = system
        self.sides = []          # per contact: list of (body index, deviation, K⁻¹)
        for contact in system.contacts:
            sides = []
            for side in (contact.a, contact.b):
                model = None if side.body is None else system.models[side.body]
                if isinstance(model, FlexibleModel):
                    dev = deviation_shapes(model, system.held(side.body), side.material,
                                           system.theta0[side.body], side.material_y, side.shape)
                    sides.append((side.body, dev, 1.0 / model.k_diag))
            self.sides.append(sides)
        self.threshold = [0.0] * len(system.contacts)   # last gap needed, per contact

    def bound(self, k, q, qd) -> float:
        """Largest possible |normal deviation| of contact k's points from rigid motion (m)."""
        n = self.system.contacts[k].normal(q)
        total = 0.0
        for i, dev, k_inv in self.sides[k]:
            c = (rotation(self.system.block(i, q)[2]).T @ n) @ dev
            energy = max(vibration_energy(self.system, i, q, qd), 0.0)
            total += np.sqrt((c * k_inv) @ c * 2.0 * energy)
        return total

    def __call__(self, t, y, active, trajectory):
        if any(active) or not any(e[2] < 0 for e in trajectory.events):
            return None
        system = self.system
        gaps = -system.indentations(y)
        # the needed gap changes slowly in free flight: skip the full check while far below it
        if any(g <= 0.9 * th for g, th in zip(gaps, self.threshold)):
            return None
        q, qd = system.full(y)
        for k in range(len(system.contacts)):
            self.threshold[k] = 2.0 * MARGIN * self.bound(k, q, qd) + 1e-12
            if gaps[k] <= self.threshold[k]:
                return None
            model = rigid_model(system, k, q)
            if normal_relative_velocity(model, rigid_velocities(system, model, q, qd)) <= 0.0:
                return None
        return "separated for good"
