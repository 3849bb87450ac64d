"""Switches inside a step: a contact that starts or ends, a law that changes branch.

A contact switches where γ − γ₀ changes sign (γ₀ = `laws.contact_zero`: 0, or the
permanent indentation after a Thornton yield); a law with branches (Thornton's yield,
maximum and reloading, a viscous law's clip) where `laws.branch_switch` turns negative.
The time loops' `shorten` (`linear.shorten`, `driver.shorten`) re-solves the step so that the
first switch lies at its end, to round-off, with `cubic_root` and `bracket`.
"""

from __future__ import annotations

from fem_impact.solvers.kernel.basis import LAG, NODES
from fem_impact.contact import dispatch as laws

CONTACT, BRANCH = 0, 1
MAX_EVENT_ITERATIONS = 60
ROUND_OFF_BRACKET = 4e-16          # relative width at which a switch's bracket is round-off
CONTACT_ROUND_OFF = 1e-15          # |γ − γ₀| at a located contact switch, of v·t_c


def switch_value(law, law_params, kind, k, gamma, rate, memory):
    """The switching function of kind CONTACT or BRANCH for contact k at (γ, γ̇)."""
    if kind == CONTACT:
        return gamma - laws.contact_zero(law[k], law_params[k], memory[k])
    return laws.branch_switch(law[k], law_params[k], gamma, rate, memory[k])


def first_switch(law, law_params, with_memory, active, gamma, rate, memory):
    """(contact, direction, kind) of the switch that shows first at the nodes, or (−1, 0, 0):
    direction +1 a contact starts, −1 it ends or a branch changes."""
    best, direction, kind, first = -1, 0.0, CONTACT, 5
    for k in range(active.shape[0]):
        for i in range(1, 4):
            value = switch_value(law, law_params, CONTACT, k, gamma[k, i], rate[k, i], memory)
            if (value < 0.0) if active[k] else (value > 0.0):
                if i < first:
                    best, direction, kind, first = k, (-1.0 if active[k] else 1.0), CONTACT, i
                break
            if active[k] and with_memory and \
                    switch_value(law, law_params, BRANCH, k, gamma[k, i], rate[k, i], memory) < 0.0:
                if i < first:
                    best, direction, kind, first = k, -1.0, BRANCH, i
                break
    return best, direction, kind


def node_switch_values(law, law_params, kind, k, gamma, rate, memory, values):
    """The switching function of (k, kind) at the four nodes, into values (4,)."""
    for i in range(4):
        values[i] = switch_value(law, law_params, kind, k, gamma[k, i], rate[k, i], memory)


def bracket(lo, hi, trial, g, prev_h, prev_g, direction):
    """One update of the search for a switch at a step's end: (lo, hi, accepted, next
    trial). `accepted`: the switch no longer lies beyond `trial` (it becomes the bracket's
    upper end); the next trial is the secant through the last two, which the caller keeps
    inside (lo, hi)."""
    beyond = (g > 0.0) if direction < 0 else (g < 0.0)
    if beyond:
        lo = trial
    else:
        hi = trial
    nxt = trial - g * (trial - prev_h) / (g - prev_g) if g != prev_g else 0.5 * (lo + hi)
    return lo, hi, not beyond, nxt


def next_trial(kind, g, rate_end, trial, secant):
    """The next trial length (s) of a switch's search after `trial`, whose switching value
    is g: for a contact, Newton's step on γ − γ₀ with γ̇ at the trial's end (`rate_end`, m/s:
    the switching function's derivative there), which lands within round-off of the switch
    from the cubic's first root where the secant through the full step's end took one more
    trial, each a fill of the basis and a collocation; a branch's switching function (mixed
    units, no derivative at hand) takes the `secant`."""
    if kind == CONTACT and rate_end != 0.0:
        return trial - g / rate_end
    return secant


def cubic_root(values, direction):
    """s in (0, 1] where the cubic through `values` at the nodes first changes sign the
    way `direction` says (−1: from > 0 to < 0), by bisection in the first bracketing pair."""
    c0 = c1 = c2 = c3 = 0.0
    for m in range(4):
        c0 += LAG[m, 0] * values[m]
        c1 += LAG[m, 1] * values[m]
        c2 += LAG[m, 2] * values[m]
        c3 += LAG[m, 3] * values[m]
    lo, hi = 0.0, 1.0
    for i in range(1, 4):
        if (values[i] < 0.0) if direction < 0 else (values[i] > 0.0):
            lo, hi = NODES[i - 1], NODES[i]
            break
    g_lo = c0 + lo * (c1 + lo * (c2 + lo * c3))
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        g = c0 + mid * (c1 + mid * (c2 + mid * c3))
        if (g > 0.0) == (g_lo > 0.0):
            lo, g_lo = mid, g
        else:
            hi = mid
    return hi
