"""Locating a contact's switch inside a step (`events.next_trial`, the time loops' `shorten`):
to round-off, and in as few fills of the basis as Newton's steps need."""

import sys

import pytest

import fem_impact
from fem_impact.solvers.kernel import driver, events, linear


def _fills_by(module, name, monkeypatch, caller="shorten"):
    """A list that gets the length of every fill of the basis `module.name` does from `caller`."""
    lengths = []
    original = getattr(module, name)

    def counted(*args):
        if sys._getframe(1).f_code.co_name == caller:
            lengths.append(args[5])
        return original(*args)

    monkeypatch.setattr(module, name, counted)
    return lengths


def test_newton_step_on_a_contact_and_the_secant_on_a_branch():
    """A contact's next trial is Newton's step on γ − γ₀ with γ̇ at the trial's end; a
    branch's (mixed units) the secant it is given."""
    assert events.next_trial(events.CONTACT, 2e-9, -1.0, 1e-6, 5e-7) == pytest.approx(1e-6 + 2e-9)
    assert events.next_trial(events.BRANCH, 2e-9, -1.0, 1e-6, 5e-7) == 5e-7
    assert events.next_trial(events.CONTACT, 2e-9, 0.0, 1e-6, 5e-7) == 5e-7


@pytest.mark.timeout(60)
@pytest.mark.parametrize("scene", ["axial-free", "axial-rigid"])
def test_the_rods_separation_takes_two_fills(scene, monkeypatch):
    """The interpreted linear loop locates each rod's separation in two fills: the cubic's
    root (about 1e-7 of the step off), then one Newton step lands within round-off
    (|γ − γ₀| ≤ 1e-15 v t_c), and the slot is not filled again for the length it holds (the
    secant through the full step's end took three; a wrong step would take the bisection's
    dozens). e is that of the default compiled run to 1e-12."""
    lengths = _fills_by(linear, "fill_slot", monkeypatch)
    e = fem_impact.simulate(fem_impact.load_scene(scene, ["solver.jit=false"])).e
    assert len(lengths) == 2, lengths
    monkeypatch.undo()
    assert e == pytest.approx(fem_impact.simulate(scene).e, abs=1e-12)


@pytest.mark.timeout(60)
def test_the_nonlinear_loop_locates_a_separation_in_two_fills(monkeypatch):
    """The same in the nonlinear loop (transverse-free, interpreted: its one located
    switch, the separation): two fills, none again for the length the slot holds."""
    lengths = _fills_by(driver, "fill", monkeypatch)
    fem_impact.simulate(fem_impact.load_scene("transverse-free", ["solver.jit=false"]))
    assert len(lengths) == 2 and lengths[0] != lengths[1], lengths
