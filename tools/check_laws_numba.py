"""Compile the kernel-facing contact-law functions with numba.njit, unchanged, and compare.

    python tools/check_laws_numba.py        (needs numba; exit 0 when all agree)

The laws are written as plain scalar code so the kernel can compile them; this checks it:
every function the dispatcher reaches (and fem_impact.contact.hertz's Hertz functions they call)
is jitted in place, then the dispatcher's results for random states of every law are
compared with the pure-Python results, bit for bit.
"""

from __future__ import annotations

import math
import sys

import numpy as np

_HERTZ = ("hertz_force", "hertz_energy", "hertz_force_slope")
_JITTED = {
    "viscous": ("force", "elastic_energy", "power_split", "branch_switch", "update_memory"),
    "thornton": ("virgin_force", "virgin_work", "unloading_curve", "_on_virgin_curve", "force",
                 "elastic_energy", "plastic_work", "power_split", "update_memory",
                 "_set_maximum", "branch_switch"),
    "dispatch": ("contact_force", "update_memory", "branch_switch", "contact_zero",
                 "elastic_energy", "plastic_work", "power_split"),
}


def _cases(seed=0, n=1500):
    from fem_impact.contact import laws
    from fem_impact.contact.hertz import effective_modulus

    th = laws.thornton_parameters(0.01, float(effective_modulus(2.1e11, 0.3, math.inf, 0.3)), 1.6e9)
    visc = np.zeros(laws.PARAMS_SIZE)
    visc[:2] = 1.3e10, 0.4
    rng = np.random.default_rng(seed)
    for law, p in ((laws.HERTZ, visc), (laws.HUNT_CROSSLEY, visc),
                   (laws.LANKARANI_NIKRAVESH, visc), (laws.THORNTON, th)):
        scale = th[4]
        yield law, p, [(rng.uniform(-1, 8) * scale, rng.uniform(-3, 3), bool(rng.integers(2)))
                       for _ in range(n)]


def _run(dispatch, law, p, states):
    """Walk the states, memory carried along; every dispatcher output in one flat list."""
    from fem_impact.contact import laws
    memory, out = laws.initial_memory(law, p), []
    for g, gd, switched in states:
        out += list(dispatch.contact_force(law, p, g, gd, memory))
        out += list(dispatch.power_split(law, p, g, gd, memory))
        out += [dispatch.branch_switch(law, p, g, gd, memory),
                dispatch.elastic_energy(law, p, g, memory), dispatch.plastic_work(law, p, memory),
                dispatch.contact_zero(law, p, memory)]
        memory = dispatch.update_memory(law, p, g, gd, memory, switched)
        out += list(memory)
    return np.array(out, dtype=float)


def main() -> int:
    import numba

    from fem_impact.contact import hertz as contact
    from fem_impact.contact import dispatch, thornton, viscous

    cases = list(_cases())
    reference = [_run(dispatch, law, p, states) for law, p, states in cases]
    for name in _HERTZ:
        setattr(contact, name, numba.njit(getattr(contact, name)))
        for module in (viscous, thornton):
            setattr(module, name, getattr(contact, name))
    for module in (viscous, thornton, dispatch):
        for name in _JITTED[module.__name__.rsplit(".", 1)[1]]:
            setattr(module, name, numba.njit(getattr(module, name)))
    bad = 0
    for (law, p, states), ref in zip(cases, reference):
        got = _run(dispatch, law, p, states)
        if not np.array_equal(got, ref, equal_nan=True):
            bad += 1
            print(f"law {law}: jitted and Python results differ (max |Δ| "
                  f"{np.nanmax(np.abs(got - ref)):.3g})")
    print("numba-compiled laws agree with Python" if not bad else f"{bad} laws differ")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
