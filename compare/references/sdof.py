"""Rigid-body reference for the contact laws: a mass on a rigid flat, m γ̈ = −F(γ, γ̇, memory).

A sphere of mass m (or two rigid bodies of effective mass m* = m₁m₂/(m₁+m₂)) strikes at
v > 0 with any law of `fem_impact.contact.laws`. SciPy's DOP853 integrates each branch of the law
separately, ending exactly on the law's `branch_switch` roots and on separation (γ back to
the law's `contact_zero`), so no step straddles a kink of F. The plastic and viscous work
are integrated as two extra states from `power_split`, which the tests compare with the
state function `plastic_work` and with the energy balance.

This is the reference for the closed forms (Thornton's e(v/v_y), the viscous laws' exact
e(D v)) and, later, for the simulator with a rigid target.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fem_impact.contact import laws
from fem_impact.contact.hertz import hertz_contact_time

_MAX_SEGMENTS = 20          # branches per impact: Thornton has at most 3, viscous laws 1–3


@dataclass(frozen=True)
class RigidImpact:
    """One impact of a rigid mass on a rigid flat (SI units)."""
    velocity: float                 # v⁻, m/s
    e: float                        # v⁺ / v⁻
    peak_force: float               # N
    peak_indentation: float         # m
    contact_duration: float         # s, from first touch to separation
    permanent_indentation: float    # m, where the force vanishes after the impact
    kinetic_before: float           # J
    kinetic_after: float            # J
    plastic_work: float             # J, from the memory (state function)
    plastic_work_integrated: float  # J, ∫ plastic rate dt
    viscous_dissipation: float      # J, ∫ viscous rate dt
    balance_error: float            # (T⁻ − T⁺ − W_p − W_v − E_elastic) / T⁻
    segments: int                   # branches integrated
    memory: np.ndarray              # the law's memory after the impact


def rigid_impact(law, params, mass, velocity, memory=None, rtol=1e-13) -> RigidImpact:
    """Integrate one impact at v (m/s) of mass m (kg); memory carries history (re-impacts)."""
    if not (mass > 0 and velocity > 0):
        raise ValueError(f"mass and velocity must be positive, got {mass}, {velocity}")
    memory = laws.initial_memory(law, params) if memory is None else np.array(memory, float)
    plastic_before = laws.plastic_work(law, params, memory)
    zero = laws.contact_zero(law, params, memory)
    # The approach: in free flight the kernel's step ends tell the law γ̇ > 0 (reloading).
    memory = laws.update_memory(law, params, zero, velocity, memory)
    horizon = 20.0 * hertz_contact_time(mass, params[0], velocity)
    y = np.array([zero, velocity, 0.0, 0.0])
    t, peaks, segments = 0.0, [(0.0, zero)], 0
    while True:
        segments += 1
        if segments > _MAX_SEGMENTS:
            raise RuntimeError("impact did not end: more branch changes than any law makes")
        sol = _segment(law, params, mass, memory, t, y, horizon, velocity, zero, rtol)
        peaks += _peaks(law, params, memory, sol)
        t, y = sol.t[-1], sol.y[:, -1]
        if sol.status != 1:
            raise RuntimeError(f"integration ended without separation: {sol.message}")
        separated = len(sol.t_events[0]) > 0
        memory = laws.update_memory(law, params, y[0], y[1], memory, switched=not separated)
        if separated:
            break
    kinetic_before, kinetic_after = 0.5 * mass * velocity**2, 0.5 * mass * y[1]**2
    plastic = laws.plastic_work(law, params, memory) - plastic_before
    stored = laws.elastic_energy(law, params, y[0], memory)
    balance = kinetic_before - kinetic_after - y[2] - y[3] - stored
    return RigidImpact(
        velocity=velocity, e=-y[1] / velocity,
        peak_force=max(p[0] for p in peaks), peak_indentation=max(p[1] for p in peaks),
        contact_duration=t, permanent_indentation=laws.contact_zero(law, params, memory),
        kinetic_before=kinetic_before, kinetic_after=kinetic_after, plastic_work=plastic,
        plastic_work_integrated=y[2], viscous_dissipation=y[3],
        balance_error=balance / kinetic_before, segments=segments, memory=memory)


def rigid_impacts(law, params, mass, velocities, memory=None, rtol=1e-13) -> list:
    """A sequence of impacts on the same contact, the memory kept between them."""
    out = []
    for v in velocities:
        out.append(rigid_impact(law, params, mass, v, memory, rtol))
        memory = out[-1].memory
    return out


def _segment(law, params, mass, memory, t0, y0, horizon, velocity, zero, rtol):
    from scipy.integrate import solve_ivp

    def rhs(t, y):
        force = laws.contact_force(law, params, y[0], y[1], memory)[0]
        _, plastic, viscous = laws.power_split(law, params, y[0], y[1], memory)
        return [y[1], -force / mass, plastic, viscous]

    def separation(t, y):
        return y[0] - zero

    def switch(t, y):
        return laws.branch_switch(law, params, y[0], y[1], memory)

    def turning(t, y):          # γ̇ = 0: the maximum indentation
        return y[1]

    def force_turning(t, y):    # dF/dt = F_γ γ̇ + F_γ̇ γ̈ = 0: the peak force
        f, f_g, f_gd = laws.contact_force(law, params, y[0], y[1], memory)
        return f_g * y[1] - f_gd * f / mass

    for event, terminal in ((separation, True), (switch, True)):
        event.terminal, event.direction = terminal, -1.0
    turning.direction = force_turning.direction = -1.0
    length, energy = velocity * horizon, 0.5 * mass * velocity**2
    return solve_ivp(rhs, (t0, t0 + horizon), y0, method="DOP853", rtol=rtol,
                     atol=[rtol * length, rtol * velocity, rtol * energy, rtol * energy],
                     events=(separation, switch, turning, force_turning))


def _peaks(law, params, memory, sol):
    """(F, γ) at the segment's end, and at its indentation and force maxima (events)."""
    states = [sol.y[:, -1]] + [s for ys in sol.y_events[2:] for s in ys]
    return [(laws.contact_force(law, params, s[0], s[1], memory)[0], s[0]) for s in states]


def thornton_sweep(params, mass, ratios, rtol=1e-13) -> list:
    """(v/v_y, e from the integration, e from Thornton's closed form) for each ratio."""
    v_y = laws.yield_velocity(laws.THORNTON, params, mass)
    return [(r, rigid_impact(laws.THORNTON, params, mass, r * v_y, rtol=rtol).e,
             laws.rigid_restitution(laws.THORNTON, params, mass, r * v_y)) for r in ratios]


def viscous_relation_error(law, restitution) -> float:
    """e the law really gives minus the target e its published relation was built for
    (`fem_impact.contact.parameters.relation_error`); independent of K, m and v."""
    from fem_impact.contact.parameters import relation_error

    return relation_error(law, restitution)


def restitution_curve(law, params, mass, velocities, rtol=1e-13) -> list:
    """Rows (v, v/v_y, e integrated, e closed form, plastic share, viscous share of T⁻)."""
    v_y = laws.yield_velocity(law, params, mass)
    rows = []
    for v in velocities:
        r = rigid_impact(law, params, mass, v, rtol=rtol)
        rows.append((v, v / v_y, r.e, laws.rigid_restitution(law, params, mass, v),
                     r.plastic_work / r.kinetic_before, r.viscous_dissipation / r.kinetic_before))
    return rows


def main():
    """Print the tables quoted in the report: `python -m fem_impact.compare.references.sdof`."""
    print("Viscous laws: e given by the published relation's damping, against its target")
    print("  target e   Hunt-Crossley   Lankarani-Nikravesh")
    for e in (0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.99):
        print(f"  {e:8.2f}   {e + viscous_relation_error(laws.HUNT_CROSSLEY, e):13.5f}"
              f"   {e + viscous_relation_error(laws.LANKARANI_NIKRAVESH, e):19.5f}")
    from fem_impact.contact.hertz import effective_modulus

    params = laws.thornton_parameters(0.01, float(effective_modulus(2.1e11, 0.3, math.inf, 0.3)),
                                      1.6e9)
    print("Thornton, R = 1 cm steel sphere (p_y 1.6 GPa), m = 0.1 kg, on a rigid flat")
    print("  v/v_y   e (DOP853 1e-13)   e (closed form)   relative difference")
    for ratio, e_num, e_cf in thornton_sweep(params, 0.1, (1.0, 1.5, 2, 5, 10, 20, 50, 100)):
        print(f"  {ratio:5g}   {e_num:16.12f}   {e_cf:15.12f}   {e_num / e_cf - 1:+.1e}")
    print("Proposed spheres on the paper's scenes, rigid bodies (plasticity only)")
    print("  scene                                    K (N/m^1.5)   v_y (m/s)   e at 0.01/0.1/1/2/10 m/s"
          "   v with e = 0.58")
    for name, k, v_y, es, v_cross in paper_sphere_table():
        print(f"  {name:40s} {k:11.4g}   {v_y:9.4g}   {' '.join(f'{e:.3f}' for e in es)}"
              f"   {v_cross:.3g}")


# Proposed spheres for the paper's scenes (issue 12 item 4): the paper's relative radii
# (§5.1: 1.5 cm, §5.2: 0.4 m), a hardened-steel sphere (E 210 GPa, ν 0.3) on the softer
# body, p_y = 1.6 σ_y of the softer body (first yield of a Hertz contact, Johnson §6.2).
# (name, R m, E₁, ν₁, E₂, ν₂, effective mass kg, σ_y Pa of the softer body)
PAPER_SPHERES = (
    ("rod §5.1, Ti-alloy rod (σ_y 880 MPa)", 0.015, 2.1e11, 0.3, 98e9, 0.3, 0.2 * 4.0 / 4.2, 880e6),
    ("pendulum §5.2, Al 6061-T6 (σ_y 276 MPa)", 0.4, 2.1e11, 0.3, 71e9, 0.33,
     0.2 * 0.25**2 / 3 / 0.19**2, 276e6),
    ("pendulum §5.2, soft Al (σ_y 125 MPa)", 0.4, 2.1e11, 0.3, 71e9, 0.33,
     0.2 * 0.25**2 / 3 / 0.19**2, 125e6),
)


def paper_sphere_table(velocities=(0.01, 0.1, 1.0, 2.0, 10.0)):
    """Rows (name, K, v_y, [e closed form at each v], v where e = 0.58) for PAPER_SPHERES."""
    from scipy.optimize import brentq

    from fem_impact.contact.hertz import effective_modulus
    from fem_impact.contact import thornton

    rows = []
    for name, radius, e1, nu1, e2, nu2, mass, sigma_y in PAPER_SPHERES:
        params = laws.thornton_parameters(radius, float(effective_modulus(e1, nu1, e2, nu2)),
                                          1.6 * sigma_y)
        v_y = laws.yield_velocity(laws.THORNTON, params, mass)
        ratio = brentq(lambda r: thornton.closed_form_restitution(r) - 0.58, 1.0 + 1e-9, 1e6)
        rows.append((name, params[0], v_y,
                     [laws.rigid_restitution(laws.THORNTON, params, mass, v) for v in velocities],
                     ratio * v_y))
    return rows


if __name__ == "__main__":
    main()
