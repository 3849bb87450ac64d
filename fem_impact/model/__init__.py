"""The mechanical model: bodies, contact geometry, equations of motion, the assembled system.

* `equations` — the floating-frame equations of motion (docs/model.md);
* `bodies` — a flexible or rigid body's invariants from its modes (`plane_stress`: 2D bodies);
* `contact_geometry` — where the contact points are and how they move;
* `layout` — the state vector; `motion` — the reference motion's forcing;
* `system` — a scene assembled into one system of equations.
"""
