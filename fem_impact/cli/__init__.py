"""The `fem-impact` command line: `commands` (argparse, one function per command),
`console` (what goes to stdout and stderr), `result_text` (a result as text)."""

from fem_impact.cli.commands import build_parser, main

__all__ = ["build_parser", "main"]
