"""Let `kill` and a closed terminal stop a writer cleanly: kept here for existing imports;
the function lives in `fem_impact.outputs.stop_signals` (every output file of fem_impact uses it)."""

from fem_impact.outputs.stop_signals import stop_signals_raise

__all__ = ["stop_signals_raise"]
