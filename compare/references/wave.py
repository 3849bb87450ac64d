"""Continuum reference for the axial impact (paper §5.1): d'Alembert solution of the rod.

End response of a free–free rod (derivation)
--------------------------------------------
u(x, t) = f(t − x/c) + g(t + x/c) solves ρ u_tt = E u_xx. The struck end carries the
compressive contact force F(t) ≥ 0 pushing in +x, so E A u_x(0, t) = −F; the far end is
free, u_x(L, t) = 0. With σ = ρc(g' − f') the two conditions give

    f'(t) = g'(t) + F(t)/Z,      g'(t) = f'(t − T),      Z = ρAc,  T = 2L/c,

i.e. the end emits a compression wave F/Z, which returns from the free end after T as a
tension wave of the same particle velocity. Hence f'(t) = Σ_{k≥0} F(t − kT)/Z and the end

    velocity      v₀(t) = [F(t) + 2 Σ_{k≥1} F(t − kT)] / Z,
    displacement  u₀(t) = [I(t) + 2 Σ_{k≥1} I(t − kT)] / Z,     I(t) = ∫₀ᵗ F ds.

Everything the striker feels after a delay kT is the force history (the "history term"
H(t) = (2/Z) Σ_{k≥1} I(t − kT)). The rod's momentum is I(t) (no other force acts), its
energy Z ∫_{t−T}^{t} f'² ds. Since F ≥ 0, v₀ ≥ 0: the end of a free rod struck in
compression only moves forward, in steps.

Separation for good
-------------------
After a separation at t_s with no further force, I(t) = I_tot and the formula above gives
u₀(t + T) − u₀(t) = 2 I_tot / Z = V₂ T for every t ≥ t_s, with V₂ = I_tot / m₂ the rod's
rigid-body-equivalent velocity; the striker moves by V₁ T. So the gap obeys
gap(t + T) = gap(t) + (V₁ − V₂) T: if V₁ ≤ V₂ and the gap stays open over one window
[t_s, t_s + T], it stays open forever. The solver integrates that window and stops; if
the window sees a re-contact the next contact phase is integrated, and so on.

Numerics
--------
Method of steps: the time axis is cut at every "breakpoint" t_j + kT (t_j a contact start
or end, where F is not smooth), so on each piece the delayed terms are smooth known
functions. Contact pieces are integrated by DOP853 (8th order) with event location of
γ = 0; the dense output of every piece is kept and interpolates the history (7th order).
Free-flight pieces are exact (F = 0) and are scanned for re-contact. The state carries the
work W = ∫F v₀ dt done on the rod, so the energy balance ½m₁v₁² + (2/5)K_h γ^{5/2} + W =
½m₁v⁻² measures the integration error. The error estimate of e is |e(rtol) − e(1000 rtol)|,
an upper bound given the tolerance proportionality of DOP853 (error ∝ rtol).
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from fem_impact.compare.references.problems import AxialImpact
from fem_impact.contact.hertz import hertz_energy, hertz_force, hertz_peak_indentation


@dataclass(frozen=True)
class WaveResult:
    """Outcome of `wave_solution` (SI units).

    e                       kinematic coefficient of restitution, (V₂⁺ − V₁⁺)/v⁻
    e_error_estimate        |e(rtol) − e(1000·rtol)|, an upper bound of the error of e
    striker_velocity_after  V₁⁺ (m/s);  rod_velocity_after V₂⁺ = I_tot/m₂ (m/s)
    contact_duration        time of the last separation (s); first contact at t = 0
    contact_intervals       number of separate contact phases
    peak_force              max F (N);  impulse I_tot (N·s)
    energy_residual         max over the history of |E(t) − E₀|/E₀
    times, force, end_displacement, end_velocity, striker_position, striker_velocity,
    rod_work                sampled histories (s, N, m, m/s, m, m/s, J)
    """

    e: float
    e_error_estimate: float
    striker_velocity_after: float
    rod_velocity_after: float
    contact_duration: float
    contact_intervals: int
    peak_force: float
    impulse: float
    energy_residual: float
    times: np.ndarray
    force: np.ndarray
    end_displacement: np.ndarray
    end_velocity: np.ndarray
    striker_position: np.ndarray
    striker_velocity: np.ndarray
    rod_work: np.ndarray


def rod_end_displacement(impulse, t, round_trip, impedance):
    """u₀(t) = [I(t) + 2 Σ_{k≥1} I(t − kT)]/Z of a free–free rod under an end force (m).

    impulse: callable, I(s) = ∫₀ˢ F (N·s), zero for s ≤ 0; round_trip T = 2L/c (s);
    impedance Z = ρAc (kg/s).
    """
    total = impulse(t) if t > 0 else 0.0
    s = t - round_trip
    while s > 0:
        total += 2.0 * impulse(s)
        s -= round_trip
    return total / impedance


class _History:
    """Pieces of the solution, (start, end, kind, data); evaluates any past state."""

    def __init__(self, p: AxialImpact):
        self.p, self.z, self.T = p, p.impedance, p.round_trip
        self.starts, self.pieces = [], []

    def add(self, start, end, kind, data):
        self.starts.append(start)
        self.pieces.append((start, end, kind, data))

    def state(self, t):
        """(x1, v1, I, W, in_contact) at time t ≥ 0 from the stored pieces."""
        i = max(bisect.bisect_right(self.starts, t) - 1, 0)
        start, _, kind, data = self.pieces[i]
        if kind == "contact":
            y = data(t)
            return y[0], y[1], y[2], y[3], True
        x1, v1, imp, work = data
        return x1 + v1 * (t - start), v1, imp, work, False

    def impulse(self, t):
        return self.state(t)[2] if t > 0 else 0.0

    def delayed(self, t):
        """H(t) = (2/Z) Σ_{k≥1} I(t − kT), the displacement returned by the far end."""
        total, s = 0.0, t - self.T
        while s > 0:
            total += self.impulse(s)
            s -= self.T
        return 2.0 * total / self.z

    def delayed_rate(self, t):
        """(2/Z) Σ_{k≥1} F(t − kT), the end velocity returned by the far end."""
        total, s = 0.0, t - self.T
        while s > 0:
            total += self.force(s)
            s -= self.T
        return 2.0 * total / self.z

    def gap(self, t, x1, imp):
        return x1 - imp / self.z - self.delayed(t)

    def force(self, t):
        x1, _, imp, _, contact = self.state(t)
        return float(hertz_force(self.gap(t, x1, imp), self.p.stiffness)) if contact else 0.0


def _next_breakpoint(t, sources, period):
    """Smallest s + kT > t (k ≥ 1) over the breakpoint sources s."""
    best = np.inf
    for s in sources:
        k = max(1, int(np.floor((t - s) / period)) + 1)
        b = s + k * period
        if b <= t * (1 + 1e-14) + 1e-14 * period:
            b += period
        best = min(best, b)
    return best


def _solve(p: AxialImpact, rtol: float, max_contacts: int, max_time: float):
    hist = _History(p)
    m1, z, T, K = p.striker_mass, p.impedance, p.round_trip, p.stiffness
    gamma_scale = hertz_peak_indentation(m1, p.striker_speed, K)
    energy0 = 0.5 * m1 * p.striker_speed**2
    atol = rtol * np.array([gamma_scale, p.striker_speed, m1 * p.striker_speed, energy0])

    def rhs(t, y):
        f = float(hertz_force(hist.gap(t, y[0], y[2]), K))
        v0 = f / z + hist.delayed_rate(t)
        return [y[1], -f / m1, f, f * v0]

    def release(t, y):
        return hist.gap(t, y[0], y[2])

    release.terminal, release.direction = True, -1

    t, y, sources, shortest = 0.0, np.array([0.0, p.striker_speed, 0.0, 0.0]), [0.0], np.inf
    contacts, contact_start = 1, 0.0
    while True:                                      # contact phase, piece by piece
        end = _next_breakpoint(t, sources, T)
        sol = solve_ivp(rhs, (t, end), y, method="DOP853", rtol=rtol, atol=atol,
                        dense_output=True, events=release)
        if sol.status < 0:
            raise RuntimeError(f"wave_solution: integration failed at t = {t}: {sol.message}")
        hist.add(t, sol.t[-1], "contact", sol.sol)
        t, y = sol.t[-1], sol.y[:, -1]
        if sol.status == 0:
            continue
        sources.append(t)                            # separation: F not smooth here
        shortest = min(shortest, t - contact_start)
        separated_at, restart = t, None
        while restart is None:                       # free flight, exact
            end = min(_next_breakpoint(t, sources, T), separated_at + T)
            hist.add(t, end, "free", tuple(y))
            restart = _scan_for_contact(hist, t, end, y, max(8, int(32 * (end - t) / shortest)))
            if restart is None:
                y = np.array([y[0] + y[1] * (end - t), y[1], y[2], y[3]])
                t = end
                if t >= separated_at + T * (1 - 1e-12):
                    if y[1] <= y[2] / p.rod_mass:    # V1 <= V2: separated for good
                        return hist, t, separated_at, contacts
                    separated_at = t                 # slower rod: keep watching
            if t > max_time:
                raise RuntimeError(f"wave_solution: no separation for good by t = {max_time} s")
        hist.pieces.pop()                            # redo the piece up to contact
        hist.starts.pop()
        t_on = restart
        hist.add(t, t_on, "free", tuple(y))
        y = np.array([y[0] + y[1] * (t_on - t), y[1], y[2], y[3]])
        t, contact_start = t_on, t_on
        sources.append(t)
        contacts += 1
        if contacts > max_contacts:
            raise RuntimeError(f"wave_solution: more than max_contacts = {max_contacts} contacts")


def _scan_for_contact(hist: _History, a, b, y, samples):
    """First time in (a, b] where the free-flight gap turns positive, or None."""
    x1, v1, imp = y[0], y[1], y[2]

    def gap(t):
        return hist.gap(t, x1 + v1 * (t - a), imp)

    prev_t, prev_g = a, min(gap(a), 0.0)
    for tt in np.linspace(a, b, samples + 1)[1:]:
        g = gap(tt)
        if g > 0:
            if prev_g == 0.0:
                return prev_t
            return brentq(gap, prev_t, tt, xtol=1e-16 * max(b, 1e-300), rtol=4e-16)
        prev_t, prev_g = tt, g
    return None


def _run(p, rtol, samples, max_contacts, max_time):
    hist, t_end, t_sep, contacts = _solve(p, rtol, max_contacts, max_time)
    x1, v1, imp, _, _ = hist.state(t_end)
    v2 = imp / p.rod_mass
    e = (v2 - v1) / p.striker_speed
    times = np.union1d(np.linspace(0.0, t_end, samples), [s[0] for s in hist.pieces])
    rows = np.array([hist.state(s)[:4] for s in times])
    force = np.array([hist.force(s) for s in times])
    end_u = np.array([rod_end_displacement(hist.impulse, s, p.round_trip, p.impedance)
                      for s in times])
    end_v = force / p.impedance + np.array([hist.delayed_rate(s) for s in times])
    gamma = rows[:, 0] - end_u
    energy0 = 0.5 * p.striker_mass * p.striker_speed**2
    energy = 0.5 * p.striker_mass * rows[:, 1] ** 2 + hertz_energy(gamma, p.stiffness) + rows[:, 3]
    return dict(e=e, striker_velocity_after=v1, rod_velocity_after=v2, contact_duration=t_sep,
                contact_intervals=contacts, peak_force=float(force.max()), impulse=imp,
                energy_residual=float(np.max(np.abs(energy - energy0)) / energy0),
                times=times, force=force, end_displacement=end_u, end_velocity=end_v,
                striker_position=rows[:, 0], striker_velocity=rows[:, 1], rod_work=rows[:, 3])


def wave_solution(striker_mass=0.2, striker_speed=2.0, length=1.5, density=None,
                  area=np.pi * 1e-4, youngs_modulus=98e9, stiffness=6.4875e9, *,
                  rtol=1e-12, samples=2001, max_contacts=1000, max_time=None) -> WaveResult:
    """d'Alembert reference of a rigid point mass hitting a free–free rod through Hertz.

    striker_mass m1 (kg), striker_speed v⁻ (m/s, toward the rod), length L (m), density ρ
    (kg/m³; default: rod mass 4 kg, ρ = 4/(A L)), area A (m²), youngs_modulus E (Pa),
    stiffness K_h (N/m^1.5). Defaults are the paper's §5.1 values. rtol: DOP853 relative
    tolerance (≥ 1e-13); samples: points of the output histories; max_contacts, max_time
    (s, default 1000 round trips): guards that raise RuntimeError.
    """
    if density is None:
        density = 4.0 / (area * length)
    p = AxialImpact(float(striker_mass), float(striker_speed), float(length), float(area),
                    float(density), float(youngs_modulus), float(stiffness))
    if not 1e-13 <= rtol <= 1e-4:
        raise ValueError(f"rtol must lie in [1e-13, 1e-4], got {rtol}")
    if max_time is None:
        max_time = 1000 * p.round_trip
    fine = _run(p, rtol, samples, max_contacts, max_time)
    coarse = _run(p, rtol * 1e3, 3, max_contacts, max_time)
    return WaveResult(e_error_estimate=abs(fine["e"] - coarse["e"]), **fine)
