"""Results: what a run means, assembled by `result.summarise` into a SimulationResult.

* `rigid_equivalent` — rigid-body-equivalent velocities and the energy balance;
* `restitution` — the kinematic coefficient of restitution from them;
* `diagnostics` — conservation, drift and the modal figures of the run;
* `validity`, `trust` — the warnings a result carries;
* `history` — time series of a result (`fem_impact.history`).

Only `result` assembles; the others supply pieces and never import it.
"""
