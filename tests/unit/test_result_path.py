"""The result path computes each thing once, and vectorised: its numbers must not move.

tests/unit/data/result_reference.json holds `simulate(scene).to_dict()` of four built-in
scenes (interpreted kernel, `solver.jit=false`, so no compile) made by the code before the
result path was reworked (issue 16 item 3; the commit is in the file). Every number that a
result reports is compared: values at 1e-12 relative (round-off of reordered sums, far below
any physics); the energy error, the conservation errors and the ledger's balance error are
differences of nearly equal totals already divided by their scale, so their round-off is
absolute: they are compared at 1e-13 absolute. Warnings must be the same strings.

Where the flight after the last separation ends is not compared: it ends at the
certificate of separation for good, which can read the sign of a round-off gap
(docs/kernel.md §6; numpy 2.4.6's round-off moved axial-free's end from 0.31 to 0.34 ms).
So the end time, and the split of the end state's vibration energy between kinetic and
strain, are left out; their sum, which free flight without damping keeps, is compared.
"""

import json
import math
from pathlib import Path

import pytest

import fem_impact

REFERENCE = json.loads((Path(__file__).parent / "data" / "result_reference.json").read_text(encoding="utf-8"))
RELATIVE = 1e-12
ABSOLUTE = 1e-13            # for normalised differences: energy_error, *_momentum_error, balance_error
DIFFERENCES = ("energy_error", "linear_momentum_error", "angular_momentum_error", "balance_error")
FLIGHT_END = (".solver.end_time_s", ".energy.vibration_kinetic", ".energy.strain")


def mismatches(got, want, path=""):
    """Paths at which `got` differs from `want` beyond the tolerances (module docstring)."""
    if isinstance(want, dict):
        if set(got) != set(want):
            return [f"{path}: keys {sorted(set(got) ^ set(want))}"]
        return [m for k in want for m in mismatches(got[k], want[k], f"{path}.{k}")]
    if isinstance(want, list):
        if len(got) != len(want):
            return [f"{path}: length {len(got)} != {len(want)}"]
        return [m for j, (g, w) in enumerate(zip(got, want)) for m in mismatches(g, w, f"{path}[{j}]")]
    if path in FLIGHT_END:
        return []
    if isinstance(want, float) and not isinstance(got, bool):
        if path.rsplit(".", 1)[-1] in DIFFERENCES:
            ok = abs(got - want) <= ABSOLUTE
        else:
            ok = math.isclose(got, want, rel_tol=RELATIVE, abs_tol=1e-300)
        return [] if ok else [f"{path}: {got!r} != {want!r}"]
    return [] if got == want else [f"{path}: {got!r} != {want!r}"]


@pytest.mark.timeout(60)
@pytest.mark.parametrize("name", sorted(REFERENCE["scenes"]))
def test_every_reported_number_as_before_the_rework(name):
    got = fem_impact.simulate(fem_impact.load_scene(name, ["solver.jit=false"])).to_dict()
    got.pop("wall_time_s")
    want = REFERENCE["scenes"][name]
    assert mismatches(got, want) == []
    vibration = [d["energy"]["vibration_kinetic"] + d["energy"]["strain"] for d in (got, want)]
    assert math.isclose(*vibration, rel_tol=RELATIVE), vibration


def test_the_comparison_sees_a_change_at_the_tolerance():
    want = REFERENCE["scenes"]["axial-free"]
    moved = json.loads(json.dumps(want))
    moved["e"] *= 1.0 + 10 * RELATIVE
    moved["conservation"]["linear_momentum_error"] += 10 * ABSOLUTE
    moved["warnings"] = ["a warning"]
    assert [m.split(":")[0] for m in mismatches(moved, want)] == [
        ".e", ".conservation.linear_momentum_error", ".warnings"]


def test_an_analytic_line_body_is_modelled_once_read_only_and_anew_when_it_changes():
    from dataclasses import replace

    from fem_impact.model.bodies import flexible_model
    rod = fem_impact.load_scene("axial-free").bodies["rod"]
    model = flexible_model(rod)
    assert flexible_model(fem_impact.load_scene("axial-free").bodies["rod"]) is model
    with pytest.raises(ValueError):
        model.k_diag[0] = 0.0
    longer = flexible_model(replace(rod, length=2 * rod.length))
    assert longer is not model and longer.length == 2 * rod.length


@pytest.mark.timeout(60)
@pytest.mark.parametrize("overrides", [[], ['solver.method="DOP853"', "bodies.rod.modes.count=4"]])
def test_a_result_holds_plain_values_and_shows_its_headline(overrides):
    """`to_dict()` holds Python numbers only (no numpy scalars to print as np.float64(…) or
    to trip a serialiser), and the repr is one short line of the headline figures."""
    import numpy as np
    result = fem_impact.simulate(fem_impact.load_scene("axial-free", ["solver.jit=false"] + overrides))

    def numpy_values(value, path=""):
        if isinstance(value, dict):
            return [p for k, v in value.items() for p in numpy_values(v, f"{path}.{k}")]
        if isinstance(value, (list, tuple)):
            return [p for i, v in enumerate(value) for p in numpy_values(v, f"{path}[{i}]")]
        return [path] if isinstance(value, (np.generic, np.ndarray)) else []

    assert numpy_values(result.to_dict()) == []
    text = repr(result)
    assert len(text) < 250 and "np." not in text and f"e={result.e:.9g}," in text
