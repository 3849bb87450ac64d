"""Writing files safely: atomic replacement (`atomic`), signal handling while writing
(`stop_signals`), and a history as CSV or a plot (`history_files`)."""
