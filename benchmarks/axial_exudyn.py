"""The paper's axial impact modelled in Exudyn, as a peer of fem-impact in the benchmark.

What an Exudyn user would write for the axial-free scene (a 0.2 kg point mass at 2 m/s onto
the end of a free 1.5 m rod, E = 98 GPa, area π·1e-4 m², 4 kg, Hertz K_h = 6.4875e9 N/m^1.5,
n free–free modes): one `NodeGenericODE2` holding [x_s, X_r, q₁…qₙ] (striker position, the
rod's rigid translation, modal amplitudes of φᵢ(x) = √2 cos(iπx/L), unit modal mass per unit
rod mass) and one `ObjectGenericODE2` with the constant diagonal mass and stiffness of those
coordinates; the Hertz force at x = 0 is its `forceUserFunction` (Exudyn has no built-in
Hertz law between generic coordinates, so a Python user function is how it is done). Exudyn
has no terminal event: the run ends at `end_time` after separation (contact ends at 1.9e-4 s,
the rod's reflected wave would return at 2L/c = 8.8e-4 s) and e is taken from the rigid
velocities there (free–free modes carry no momentum, so Ẋ_r is the rod's rigid-equivalent
velocity).

With `attachment="rigid"` (axial-rigid) the rod's frame is clamped at the struck end and
the n modes are clamped–free, φᵢ(x) = √2 sin(kᵢx/L), kᵢ = (2i − 1)π/2: zero at the contact,
coupled to the frame by the constant mass matrix m [[1, bᵀ], [b, I]], bᵢ = √2/kᵢ (as in
axial_by_hand.py), and e is taken from the rigid-equivalent velocity Ẋ_r + b·q̇.

Settings (`SETTINGS`): Exudyn's explicit integrators, fixed step (RK44, RK67) or with its
automatic step size (DOPRI5: relative tolerance `rtol`, absolute `rtol` × 2e-4 m, steps of
at most `step`).

    python benchmarks/axial_exudyn.py [--modes 30]      # e and CPU time of each setting
"""

from __future__ import annotations

import argparse
import time

import numpy as np

SCENE = dict(striker=0.2, rod=4.0, length=1.5, area=np.pi * 1e-4, youngs=98e9,
             stiffness=6.4875e9, speed=2.0)
END_TIME = 3e-4           # s: after separation (1.9e-4 s), before the reflected wave returns


def available() -> bool:
    import importlib.util
    try:
        return importlib.util.find_spec("exudyn") is not None
    except ValueError:                      # sys.modules["exudyn"] is None: blocked
        return False


def build(modes=30, striker=0.2, rod=4.0, length=1.5, area=np.pi * 1e-4, youngs=98e9,
          stiffness=6.4875e9, speed=2.0, attachment="free"):
    """(SystemContainer, MainSystem, b) of the axial impact, assembled; b (n,) the modes'
    momentum per unit rod mass (zero for free–free modes)."""
    import exudyn as exu
    from exudyn.itemInterface import NodeGenericODE2, ObjectGenericODE2

    c = np.sqrt(youngs * area * length / rod)                 # bar wave speed, m/s
    from axial_by_hand import rod_modes                      # the same modes as the hand model
    k, phi0, b = rod_modes(modes, attachment)
    omega = k * c / length
    size = 2 + modes
    mass = np.diag(np.concatenate([[striker, rod], np.full(modes, rod)]))
    mass[1, 2:] = mass[2:, 1] = rod * b                       # the modes' momentum
    stiff = np.diag(np.concatenate([[0.0, 0.0], rod * omega ** 2]))
    direction = np.concatenate([[-1.0, 1.0], phi0])           # ∂γ/∂q, with the sign of the force

    def hertz(mbs, t, item, q, q_t):
        gamma = q[0] - q[1] - phi0 @ q[2:]                     # indentation, m
        if gamma <= 0.0:
            return np.zeros(size)
        return stiffness * gamma * np.sqrt(gamma) * direction  # generalized Hertz force, N

    system = exu.SystemContainer()
    mbs = system.AddSystem()
    initial_velocity = np.zeros(size)
    initial_velocity[0] = speed
    node = mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0] * size, initialCoordinates=[0.0] * size,
                                       initialCoordinates_t=list(initial_velocity),
                                       numberOfODE2Coordinates=size))
    mbs.AddObject(ObjectGenericODE2(nodeNumbers=[node], massMatrix=mass, stiffnessMatrix=stiff,
                                    forceUserFunction=hertz))
    mbs.Assemble()
    return system, mbs, b


def settings(solver: str, step: float, rtol: float | None = None):
    """Exudyn SimulationSettings for `solver` ("RK44", "RK67", "DOPRI5", ...): fixed steps
    of `step` s, or with `rtol` the automatic step size starting from `step`."""
    import exudyn as exu
    out = exu.SimulationSettings()
    ti = out.timeIntegration
    ti.endTime = END_TIME
    ti.numberOfSteps = max(1, round(END_TIME / step))
    ti.verboseMode = 0
    ti.explicit.computeEndOfStepAccelerations = False
    ti.reuseConstantMassMatrix = True
    ti.automaticStepSize = rtol is not None
    if rtol is not None:
        ti.relativeTolerance = rtol
        ti.absoluteTolerance = rtol * SCENE["speed"] * 1e-4    # m (indentation ~1e-4 m)
    out.solution.file.write = False
    out.solution.sensors.writePeriod = END_TIME
    out.show.statistics = False
    out.show.computationTime = False
    return out, getattr(exu.DynamicSolverType, solver)


def solve(mbs, b, solver="RK44", step=2e-6, rtol=None):
    """(e, steps) of one run of the assembled model `mbs` (modes' momenta b) from its
    initial state."""
    import exudyn as exu
    simulation, kind = settings(solver, step, rtol)
    exu.SolveDynamic(mbs, simulation, solverType=kind)
    velocity = np.asarray(mbs.systemData.GetODE2Coordinates_t())
    steps = mbs.sys["dynamicSolver"].it.currentStepIndex - 1      # the index counts from 1
    rigid_equivalent = velocity[1] + b @ velocity[2:]             # the rod's p/m, m/s
    return -(velocity[0] - rigid_equivalent) / SCENE["speed"], steps


def coefficient(modes=30, solver="RK44", step=2e-6, rtol=None, attachment="free"):
    """(e, steps) of the Exudyn model: built, solved, read back (what one run costs)."""
    _, mbs, b = build(modes, **SCENE, attachment=attachment)
    return solve(mbs, b, solver, step, rtol)


def best_setting(e_ref, modes=30, tolerance=1e-6, attachment="free"):
    """(rows, best): e and CPU s (build + solve, best of 2) of every setting in `SETTINGS`
    against `e_ref`, and the cheapest one
    whose error, and that of every finer setting of the same integrator, is within
    `tolerance` (a setting a user would trust after refining it once; a coarser step can
    land within the tolerance by a cancellation of errors, which no user could rely on)."""
    from fem_impact.compare.convergence.cost import timed_call
    rows = []
    for solver, step, rtol in SETTINGS:
        t = timed_call(lambda: coefficient(modes, solver, step, rtol, attachment), repeats=2)
        (e, steps) = t.result
        rows.append({"solver": solver, "step_s": step, "rtol": rtol, "e": float(e),
                     "error": float(abs(e - e_ref)), "steps": int(steps), "cpu_s": t.cpu})
    trusted = [r for i, r in enumerate(rows)
               if all(q["error"] <= tolerance for q in rows[i:] if q["solver"] == r["solver"])]
    best = min(trusted, key=lambda r: r["cpu_s"], default=None)
    return rows, best


# candidate settings, coarse to fine: (solver, step s, rtol or None for fixed steps)
SETTINGS = ([("RK44", h, None) for h in (6e-6, 4e-6, 3e-6, 2e-6, 1e-6, 5e-7)]
            + [("RK67", h, None) for h in (1e-5, 8e-6, 6e-6, 4e-6, 3e-6, 2e-6, 1e-6)]
            + [("DOPRI5", 1e-5, r) for r in (1e-4, 1e-5, 1e-6, 1e-8)])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--modes", type=int, default=30)
    parser.add_argument("--attachment", choices=("free", "rigid"), default="free")
    args = parser.parse_args(argv)
    for solver, step, rtol in SETTINGS:
        c = time.process_time()
        e, steps = coefficient(args.modes, solver, step, rtol, args.attachment)
        cpu = time.process_time() - c
        print(f"{solver:<7} step {step:.0e} rtol {rtol or 0:.0e}: e = {e:.10f}, {steps} steps, "
              f"{cpu * 1e3:.2f} ms CPU (first call: includes Exudyn's warm-up)")


if __name__ == "__main__":
    main()
