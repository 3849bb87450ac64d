"""Indentation of a point of body A into a point or flat of body B (paper Eqs. 24, 31).

γ = n·(r_A − r_B) with n the unit normal from A into B: fixed in space ("point"), or
turning with body B ("flat"). The flat keeps γ invariant under a rigid rotation of the
whole scene, so contact forces then conserve angular momentum exactly.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from fem_impact.model import equations as eq
@dataclass(frozen=True)
class Side:
    """One side of a contact: a body (index into the layout) and its material point."""
    body: Optional[int]             # None for the ground
    offset: int                     # first full coordinate of the body
    ndof: int
    material: Optional[float]       # material coordinate on a flexible body, m
    ground_point: Optional[np.ndarray] = None
    shape: Optional[np.ndarray] = None   # S(material) of a flexible body, evaluated once
    label: str = "the ground"           # for messages: "striker", "rod's point at x = 0.19 m"
    material_y: float = 0.0             # the point's y off the mid-line (a plane-stress face), m


@dataclass(frozen=True)
class ContactModel:
    name: str
    a: Side
    b: Side
    normal0: np.ndarray
    stiffness: float                # K_h, N/m^1.5
    surface: str
    theta_b0: float

    def _point(self, side, models, q):
        if side.body is None:
            return side.ground_point, None
        qs = q[side.offset:side.offset + side.ndof]
        return models[side.body].point(qs, side.material, side.shape, side.material_y)

    @property
    def turns_with_b(self):
        return self.surface == "flat" and self.b.body is not None

    def normal(self, q):
        theta_b = q[self.b.offset + 2] if self.turns_with_b else 0.0
        return eq.contact_normal(self.normal0, self.turns_with_b, theta_b, self.theta_b0)

    def indentation(self, models, q) -> float:
        """γ (m); positive while the bodies overlap."""
        ra, _ = self._point(self.a, models, q)
        rb, _ = self._point(self.b, models, q)
        return float(eq.indentation(self.normal(q), ra, rb))

    def indentation_gradient(self, models, q):
        """(γ, ∂γ/∂q over all full coordinates); -F·∂γ/∂q is the generalized force."""
        ra, ja = self._point(self.a, models, q)
        rb, jb = self._point(self.b, models, q)
        n = self.normal(q)
        grad = np.zeros(q.shape[0])
        if ja is not None:
            grad[self.a.offset:self.a.offset + self.a.ndof] += n @ ja
        if jb is not None:
            grad[self.b.offset:self.b.offset + self.b.ndof] -= n @ jb
        if self.turns_with_b:
            grad[self.b.offset + 2] += eq.flat_turning_gradient(n, ra, rb)
        return float(eq.indentation(n, ra, rb)), grad

    def points(self, models, q):
        return self._point(self.a, models, q)[0], self._point(self.b, models, q)[0]
