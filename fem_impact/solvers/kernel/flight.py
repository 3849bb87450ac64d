"""Free flight of a linear scene in closed form: re-contact and separation for good.

Between contacts a linear scene moves exactly as its modes dictate (gravity adds a constant
forcing), so the state at any time is a closed form. The indentation of contact k splits
into a rigid part γ_rig(t) = γ₀ + ν t + ½ a t² (rigid modes, and the static deflection
under gravity) and an elastic part bounded by B_k = Σ |β_kj| A_j, A_j the amplitude of
mode j about its equilibrium. Hence (docs/kernel.md §4):

* separated for good: γ_rig + B_k < 0 with ν ≤ 0, for every contact: no vibration can close
  the gap while the rigid motion separates the bodies;
* otherwise γ_k cannot reach 0 sooner than the bound |γ̇_k| ≤ |ν| + |a|τ + Σ |β_kj| ω_j A_j
  allows, so the run marches in safe steps and locates a sign change on the closed form.

Plain arrays in (modes ω, ζ, which are rigid, contact directions β (K, modes), offsets γ₀,
modal gravity g), scalar loops: compiled with the linear core, interpreted elsewhere.
"""

from __future__ import annotations

import math

import numpy as np

from fem_impact.solvers.kernel.oscillators import free_motion_into, mode_responses, new_work

MAX_MARCH = 200_000
_AT_END = np.array([1.0])


def state_after_into(w, z, g_modal, gravity_on, eta, vel, tau, out_eta, out_vel, D1, V1, work):
    """(η, η̇) after τ (s) of contact-free motion from (η, η̇), into out_eta, out_vel;
    D1, V1 (1, 1, 1) and `work` are scratch for the response to gravity."""
    free_motion_into(w, z, eta, vel, tau, out_eta, out_vel)
    if gravity_on and tau > 0.0:
        for j in range(w.shape[0]):
            mode_responses(w[j], z[j], tau, _AT_END, 1, D1, V1, 0, work)
            out_eta[j] += g_modal[j] * D1[0, 0, 0]
            out_vel[j] += g_modal[j] * V1[0, 0, 0]


def state_after(w, z, g_modal, gravity_on, eta, vel, tau):
    """(η, η̇) after τ (s) of contact-free motion (new arrays)."""
    out_eta, out_vel = np.empty(w.shape[0]), np.empty(w.shape[0])
    D1, V1 = np.empty((1, 1, 1)), np.empty((1, 1, 1))
    state_after_into(w, z, g_modal, gravity_on, eta, vel, tau, out_eta, out_vel, D1, V1, new_work())
    return out_eta, out_vel


def bounds(w, z, rigid, beta, gamma_offset, g_modal, gravity_on, eta, vel, k):
    """(γ_rig, ν, a, B, V, D2) of contact k: rigid part of γ, its rate and acceleration,
    and bounds on the elastic part, its rate and the second derivative of γ (m, m/s, m/s²)."""
    g_rig, nu, acc, B, Vb, D2 = gamma_offset[k], 0.0, 0.0, 0.0, 0.0, 0.0
    for j in range(w.shape[0]):
        b = beta[k, j]
        if rigid[j]:
            g_rig += b * eta[j]
            nu += b * vel[j]
            if gravity_on:
                acc += b * g_modal[j]
            continue
        equilibrium = g_modal[j] / (w[j] * w[j])
        d = eta[j] - equilibrium
        wd = w[j] * math.sqrt(1.0 - z[j] * z[j])
        amplitude = math.sqrt(d * d + ((vel[j] + z[j] * w[j] * d) / wd) ** 2)
        g_rig += b * equilibrium
        B += abs(b) * amplitude
        Vb += abs(b) * w[j] * amplitude
        D2 += abs(b) * w[j] * w[j] * amplitude
    return g_rig, nu, acc, B, Vb, abs(acc) + D2


def separated_for_good(w, z, rigid, beta, gamma_offset, g_modal, gravity_on, eta, vel, zeros):
    """True when no contact can close again while the rigid motion separates the bodies
    (a contact closes at γ = zeros[k]: 0, or a permanent indentation)."""
    for k in range(beta.shape[0]):
        g_rig, nu, _, B, _, _ = bounds(w, z, rigid, beta, gamma_offset, g_modal, gravity_on, eta, vel, k)
        if not (g_rig - zeros[k] + B < 0.0 and nu <= 0.0):
            return False
    return True


def safe_interval(w, z, rigid, beta, gamma_offset, g_modal, gravity_on, eta, vel, gamma, rate):
    """A time τ > 0 (s) over which no inactive contact can reach γ = 0, from bounds;
    gamma, rate: the contacts' gaps γ − γ₀ and their rates now."""
    best = math.inf
    for k in range(beta.shape[0]):
        _, nu, acc, _, Vb, D2 = bounds(w, z, rigid, beta, gamma_offset, g_modal, gravity_on, eta, vel, k)
        g, gd = gamma[k], rate[k]
        if g < 0.0:
            c1 = abs(nu) + Vb            # |γ̇| ≤ c1 + |a| τ
            # the root of g + c1 τ + ½|a|τ² = 0, in the form that does not cancel for small a
            root = c1 + math.sqrt(c1 * c1 - 2.0 * abs(acc) * g)
            tau = -2.0 * g / root if root > 0.0 else math.inf
        elif gd < 0.0 and D2 > 0.0:
            tau = -gd / D2               # γ ≤ γ̇τ + ½ D2 τ² stays < 0 for τ < 2|γ̇|/D2
        else:
            tau = 0.0
        best = min(best, tau)
    return best


def contact_gaps_into(beta, gamma_offset, eta, vel, zeros, gap, rate):
    """γ − γ₀ and γ̇ of every contact at a modal state of a linear scene, into gap, rate."""
    for k in range(beta.shape[0]):
        g, r = gamma_offset[k] - zeros[k], 0.0
        for j in range(beta.shape[1]):
            g += beta[k, j] * eta[j]
            r += beta[k, j] * vel[j]
        gap[k], rate[k] = g, r


def first_contact(w, z, rigid, beta, gamma_offset, g_modal, gravity_on, duration, eta, vel, t,
                  t_end, tau_min, zeros):
    """March from (t, η, η̇) until a contact closes, the bodies are separated for good or
    t_end. Returns (kind, t, η, η̇, k): kind 1 contact k starts at t, 2 separated for good,
    3 time limit, 4 no progress (the bounds could not exclude a re-contact). A safe
    interval is taken at most as long as the time flown so far plus a contact time
    (`duration`, s), so the certificate is checked along the way and not only at t_end."""
    N, K = w.shape[0], beta.shape[0]
    eta, vel = eta.copy(), vel.copy()
    e2, v2 = np.empty(N), np.empty(N)
    gap, rate, g2, r2 = np.empty(K), np.empty(K), np.empty(K), np.empty(K)
    D1, V1, work = np.empty((1, 1, 1)), np.empty((1, 1, 1)), new_work()
    contact_gaps_into(beta, gamma_offset, eta, vel, zeros, gap, rate)
    start = t
    for _ in range(MAX_MARCH):
        if separated_for_good(w, z, rigid, beta, gamma_offset, g_modal, gravity_on, eta, vel, zeros):
            return 2, t, eta, vel, -1
        if t >= t_end:
            return 3, t, eta, vel, -1
        tau = safe_interval(w, z, rigid, beta, gamma_offset, g_modal, gravity_on, eta, vel, gap, rate)
        tau = min(max(tau, tau_min), t - start + duration, t_end - t)
        state_after_into(w, z, g_modal, gravity_on, eta, vel, tau, e2, v2, D1, V1, work)
        contact_gaps_into(beta, gamma_offset, e2, v2, zeros, g2, r2)
        k = 0
        for i in range(K):
            if g2[i] > g2[k]:
                k = i
        if g2[k] > 0.0:
            tc = locate(w, z, beta, gamma_offset, g_modal, gravity_on, eta, vel, 0.0, tau, k, zeros[k],
                        e2, v2, D1, V1, work)
            state_after_into(w, z, g_modal, gravity_on, eta, vel, tc, e2, v2, D1, V1, work)
            return 1, t + tc, e2, v2, k
        t = t + tau
        for j in range(N):
            eta[j], vel[j] = e2[j], v2[j]
        for i in range(K):
            gap[i], rate[i] = g2[i], r2[i]
    return 4, t, eta, vel, -1


def locate(w, z, beta, gamma_offset, g_modal, gravity_on, eta, vel, lo, hi, k, zero, e, v, D1, V1,
           work):
    """τ in (lo, hi] where γ_k crosses `zero` upward, to round-off (bisection on the closed
    form); e, v, D1, V1, work are scratch."""
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        state_after_into(w, z, g_modal, gravity_on, eta, vel, mid, e, v, D1, V1, work)
        g = gamma_offset[k]
        for j in range(beta.shape[1]):
            g += beta[k, j] * e[j]
        if g > zero:
            hi = mid
        else:
            lo = mid
    return hi
