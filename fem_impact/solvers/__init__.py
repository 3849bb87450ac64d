"""Solvers: integrate the assembled system through its contacts.

* `kernel/` — the modal kernel (collocation steps, closed-form flight, compiled by numba);
* `scipy_ivp` — SciPy's `solve_ivp` methods with event location on the dense output;
* `separation` — the certificate that the bodies have separated for good.
"""
