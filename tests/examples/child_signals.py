"""The signal dispositions the tests' child processes need (a helper, not a test module)."""

import signal


def default_sigint():
    """`preexec_fn` of a child that must see Ctrl-C. A shell script that starts the tests
    in the background (`cmd &`) ignores SIGINT in them, children inherit that, and Python
    then installs no KeyboardInterrupt handler: the child would run on through the
    interrupt the test sends."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
