"""Ctrl-C while numba compiles takes effect when the compile ends (`kernel.interrupts`):
raised inside llvmlite's ctypes callbacks it was lost, or left a half-built library (a
run that went on, "no compiled object yet", a segmentation fault)."""

import os
import signal

import pytest

from fem_impact.solvers.kernel import jit
from fem_impact.solvers.kernel.interrupts import deferred_interrupt, whole_compiles


def _interrupt_me():
    os.kill(os.getpid(), signal.SIGINT)


@pytest.fixture(autouse=True)
def pythons_own_handler():
    """Python's own SIGINT handler, as an interactive run has it: a suite started in the
    background inherits SIGINT ignored, and deferred_interrupt leaves a caller's choice alone."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


@pytest.mark.timeout(30)
def test_an_interrupt_inside_is_held_then_raised_and_the_handler_restored():
    done = []
    with pytest.raises(KeyboardInterrupt):
        with deferred_interrupt():
            _interrupt_me()
            done.append("the body ran on")
    assert done == ["the body ran on"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    with deferred_interrupt():                         # nothing came: nothing raised
        pass


@pytest.mark.timeout(60)
def test_a_real_numba_compile_interrupted_midway_completes_then_raises():
    """The interrupt is sent from inside numba's compile (its compiler's own call): the
    function is compiled whole, and the KeyboardInterrupt comes after."""
    numba = pytest.importorskip("numba")
    dispatcher = whole_compiles(numba.njit(lambda x: 2.0 * x + 1.0))
    compiler = dispatcher._compiler.compile

    def compile_interrupted(*args, **kwargs):
        _interrupt_me()
        return compiler(*args, **kwargs)
    dispatcher._compiler.compile = compile_interrupted
    with pytest.raises(KeyboardInterrupt):
        dispatcher(1.0)
    assert dispatcher.signatures and dispatcher(1.0) == 3.0


def test_the_kernels_dispatchers_hold_interrupts_while_they_compile():
    """Every compiled entry and piece comes from `jit._dispatcher` (nothing compiles here)."""
    pytest.importorskip("numba")
    assert jit._dispatcher(lambda x: x).compile.__qualname__.startswith("whole_compiles")
