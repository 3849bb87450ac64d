"""Step-size control and end codes shared by the kernel's time loops (docs/kernel.md §3).

Steps follow the usual order-4 rule on the scaled error estimate (≤ 1 accepts), with growth
factors in [MIN_FACTOR, MAX_FACTOR], and take lengths from the ladder of `basis` so that
the per-length arrays come from a small cache.
"""

from __future__ import annotations

from fem_impact.solvers.kernel.basis import ladder

END_CONTACT, END_SEPARATED, END_TIME, END_STUCK, END_STEPS, END_FAILED = 1, 2, 3, 4, 5, 6
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 4.0
FIRST_STEP = 1e-3             # of the contact-time scale, at t = 0 and after a contact starts
FLIGHT_MIN = 1e-4             # of the contact time: the shortest free-flight step
UNDERFLOW = 1e-14             # a step below this fraction of max(t, contact time) has failed
ERROR_FLOOR = 1e-12           # error estimates below this grow the step by MAX_FACTOR


def rejected(h_ref, h, err, h_max):
    """(level, length) of the retry after a step whose scaled error err > 1 was rejected."""
    return ladder(h_ref, min(h * max(MIN_FACTOR, SAFETY * err ** -0.25), h_max))


def accepted(h_ref, h, err, h_max):
    """(level, length) of the step after an accepted one with scaled error err ≤ 1."""
    return ladder(h_ref, min(h * min(MAX_FACTOR, SAFETY * max(err, ERROR_FLOOR) ** -0.25), h_max))
