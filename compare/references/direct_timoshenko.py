"""Direct time integration of the full FE Timoshenko pendulum: the modal-truncation-free
reference for e under Timoshenko theory (docs/timoshenko.md §6).

Problem (B) of `compare.references.direct_fe` with the beam modelled by the locking-free
P4 deflection / P3 rotation element of `modal.fe_timoshenko` (consistent mass with rotary
inertia ρI, stiffness EI∫ψ'² + κGA∫(w' − ψ)²), 'w' held at the pin, ψ free. The rigid
rotation about the pin is w = x, ψ = 1 (no shear strain), its inertia ∫ρA x² + ∫ρI. The
same linear-theory assumptions and the same trapezoidal march, separation criterion and
e = −ω⁺/ω⁻ as the Euler–Bernoulli reference.
"""

from __future__ import annotations

import numpy as np
from skfem import MeshLine

from fem_impact.compare.references.direct_fe import DEFAULT_TIME_STEP, _check_step, _run
from fem_impact.compare.references.fe_matrices import FEModel, _inertia_relief_compliance
from fem_impact.compare.references.problems import PendulumImpact
from fem_impact.modal.fe_timoshenko import DEFAULT_DEGREE, ROTATION, rigid_field, assemble, line_bases


def _nodes(length, l1, elements):
    """Uniform on [0, L1] and [L1, L] with a node at the contact point."""
    inner = min(max(1, int(round(elements * l1 / length))), elements - 1)
    return inner, np.concatenate([np.linspace(0.0, l1, inner + 1),
                                  np.linspace(l1, length, elements - inner + 1)[1:]])


def timoshenko_beam_model(problem: PendulumImpact, elements: int, shear_ratio: float,
                          degree: int = DEFAULT_DEGREE) -> FEModel:
    """FEModel of the pinned Timoshenko pendulum; shear_ratio = E/(κG)."""
    length, l1 = problem.length, problem.contact_position
    if elements < 2:
        raise ValueError(f"elements must be an integer >= 2, got {elements}")
    if l1 >= length:
        raise ValueError("the Timoshenko reference needs the stop inside the beam (L1 < L)")
    inner, nodes = _nodes(length, l1, elements)
    bw, bp = line_bases(MeshLine(nodes), degree)
    r2 = problem.second_moment / problem.area
    ei = problem.youngs_modulus * problem.second_moment
    m_unit, k_unit = assemble(bw, bp, r2, 1.0 / (shear_ratio * r2))
    m_all, k_all = problem.mass_per_length * m_unit, ei * k_unit
    pin = np.asarray(bw.get_dofs(lambda x: np.isclose(x[0], 0.0)).all())
    free = np.setdiff1d(np.arange(bw.N + bp.N), pin)
    index = -np.ones(bw.N + bp.N, dtype=int)
    index[free] = np.arange(free.size)
    mass, stiffness = m_all[free][:, free].tocsr(), k_all[free][:, free].tocsr()
    at_stop = np.asarray(bw.get_dofs(lambda x: np.isclose(x[0], l1)).all())
    contact = int(index[at_stop[0]])
    load = np.zeros(free.size)
    load[contact] = -1.0                                 # the stop pushes the beam back
    rigid = rigid_field(bw, bp, *ROTATION)[free]
    compliance = _inertia_relief_compliance(mass, stiffness, rigid, contact)
    return FEModel(mass, stiffness, load, rigid, float(rigid @ (mass @ rigid)),
                   np.arange(free.size), contact, problem.angular_speed * rigid, compliance)


def direct_fe_timoshenko(elements: int = 60, shear_ratio: float = 3.06,
                         time_step: float = DEFAULT_TIME_STEP["transverse"], *,
                         parameters: PendulumImpact | None = None, max_time: float = 5e-3):
    """Problem (B) under Timoshenko theory: a DirectFEResult (see `direct_fe`)."""
    problem = parameters or PendulumImpact()
    _check_step(time_step)
    return _run("transverse", timoshenko_beam_model(problem, elements, shear_ratio), problem,
                elements, time_step, max_time, 0.0)
