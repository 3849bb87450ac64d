"""A small hand-written `solve_ivp` model of the axial impact, as a speed reference.

What a careful user would write for the paper's rod without fem-impact: a point mass
striking the end x = 0 of a rod, Hertz contact, DOP853 with a terminal event at the end of
contact, e from the rigid-body-equivalent velocities at that event. Two attachments of the
rod's frame, as in the paper:

* free: its rigid motion plus n free–free modes φᵢ(x) = √2 cos(iπx/L) (unit modal mass per
  unit rod mass); they carry no momentum, so the frame's velocity is the rigid-equivalent one;
* rigid (clamped at the struck end): n clamped–free modes φᵢ(x) = √2 sin(kᵢx/L),
  kᵢ = (2i − 1)π/2, which vanish at the contact and carry momentum m bᵢ q̇ᵢ with
  bᵢ = (1/L)∫φᵢ dx = √2/kᵢ: the mass matrix m [[1, bᵀ], [b, I]] couples them to the frame,
  and the rigid-equivalent velocity is Ẋ + b·q̇.

    python benchmarks/axial_by_hand.py --modes 30 --rtol 1e-10 [--attachment rigid]
"""

from __future__ import annotations

import argparse

import numpy as np
from scipy.integrate import solve_ivp


def rod_modes(n: int, attachment: str):
    """(kᵢ, φᵢ(0), bᵢ) of n unit-mass-normalised modes of the rod's attachment: wavenumbers
    (ω = k c/L), values at the struck end, momenta per unit rod mass (1/L)∫φᵢ dx."""
    if attachment == "free":
        return np.arange(1, n + 1) * np.pi, np.sqrt(2.0) * np.ones(n), np.zeros(n)
    k = (2 * np.arange(1, n + 1) - 1) * np.pi / 2
    return k, np.zeros(n), np.sqrt(2.0) / k


def axial_impact(modes=30, rtol=1e-10, striker=0.2, rod=4.0, length=1.5, area=np.pi * 1e-4,
                 youngs=98e9, stiffness=6.4875e9, speed=2.0, attachment="free"):
    """(e, right-hand-side evaluations) of the paper's axial impact from a direct model."""
    c = np.sqrt(youngs * area * length / rod)                 # bar wave speed, m/s
    n = modes
    k, phi0, b = rod_modes(n, attachment)
    omega2 = (k * c / length) ** 2
    coupling = 1.0 - b @ b                                    # the frame's share of the rod's mass

    def deriv(_t, y):
        # y = [x_s − X_r, v_s, Ẋ_r, q (n), q̇ (n)]: the relative position keeps γ exact
        q, qd = y[3:3 + n], y[3 + n:]
        gamma = y[0] - phi0 @ q
        force = stiffness * gamma * np.sqrt(gamma) if gamma > 0 else 0.0
        # m(Ẍ + b·q̈) = F, m(bẌ + q̈ + ω²q) = φ(0) F: Ẍ by elimination of q̈
        frame = (force / rod * (1.0 - b @ phi0) + b @ (omega2 * q)) / coupling
        out = np.empty_like(y)
        out[0] = y[1] - y[2]
        out[1] = -force / striker
        out[2] = frame
        out[3:3 + n] = qd
        out[3 + n:] = force * phi0 / rod - omega2 * q - b * frame
        return out

    def separation(_t, y):
        return y[0] - phi0 @ y[3:3 + n]

    separation.terminal, separation.direction = True, -1
    y0 = np.zeros(3 + 2 * n)
    y0[1] = speed
    m_hat = striker * rod / (striker + rod)
    t_contact = 3.2181 * (m_hat ** 2 / (stiffness ** 2 * speed)) ** 0.2      # the Hertz time
    scale = np.concatenate([[speed * t_contact, speed, speed], np.full(n, speed * t_contact),
                            np.full(n, speed)])
    # the event must not fire at t = 0, where γ = 0 while it grows
    solution = solve_ivp(deriv, (0.0, 50 * t_contact), y0, method="DOP853", rtol=rtol,
                         atol=rtol * scale, events=separation, first_step=1e-3 * t_contact)
    y = solution.y_events[0][0]
    rigid_equivalent = y[2] + b @ y[3 + n:]                   # the rod's p/m, m/s
    return -(y[1] - rigid_equivalent) / speed, solution.nfev


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--modes", type=int, default=30)
    parser.add_argument("--rtol", type=float, default=1e-10)
    parser.add_argument("--attachment", choices=("free", "rigid"), default="free")
    args = parser.parse_args(argv)
    e, evals = axial_impact(args.modes, args.rtol, attachment=args.attachment)
    print(f"e = {e:.10f} ({evals} evaluations)")


if __name__ == "__main__":
    main()
