"""Exit codes the commands share beyond 0, 1 and 2 (docs/cli.md)."""

from __future__ import annotations

import sys

STRICT_FAILED = 3       # --strict: the command worked, but its results are not all good


def strict_failure(count: int, what: str) -> int:
    """Say on stderr that `count` `what` (warnings, failed points) end the command under
    --strict, and return its exit code."""
    print(f"fem-impact: {count} {what} and --strict: exit {STRICT_FAILED}", file=sys.stderr, flush=True)
    return STRICT_FAILED
