"""Terminal manners of the CLI: text that every console can show, quiet chatter, a status line.

A console that cannot encode a symbol (`PYTHONIOENCODING=cp1252`, an old Windows code page)
gets its ASCII name instead (ω -> omega, V₁⁺ -> V1+, θ̇ -> theta_dot, µm -> um), through
`console_text`, the one place that does it. Tables keep their columns: the extra width of a
name is taken out of the next run of padding spaces on the same line.
"""

from __future__ import annotations

import codecs
import contextlib
import sys
import unicodedata

_NAMES = {
    "α": "alpha", "β": "beta", "γ": "gamma", "δ": "delta", "ε": "epsilon", "ζ": "zeta",
    "η": "eta", "θ": "theta", "κ": "kappa", "λ": "lambda", "μ": "mu", "ν": "nu", "ξ": "xi",
    "π": "pi", "ρ": "rho", "σ": "sigma", "τ": "tau", "φ": "phi", "χ": "chi", "ψ": "psi",
    "ω": "omega", "Δ": "Delta", "Σ": "Sigma", "Φ": "Phi", "Ψ": "Psi", "Ω": "Omega",
    "µ": "u",                                   # the micro sign, as in µm and µs
    "⁺": "+", "⁻": "-", "ᵀ": "^T", "¹": "^1", "²": "^2", "³": "^3", "⁴": "^4", "⁵": "^5",
    "⁶": "^6", "\u0307": "_dot", "\u0308": "_ddot", "\u0304": "_bar", "\u0302": "_hat",
    "−": "-", "–": "-", "—": "--", "…": "...", "·": "*", "×": "x", "±": "+/-", "½": "1/2",
    "→": "->", "←": "<-", "≈": "~", "∝": "~", "≤": "<=", "≥": ">=", "≠": "!=", "∞": "inf",
    "√": "sqrt", "∫": "int", "∂": "d", "∈": "in", "°": "deg", "§": "section ",
    "‘": "'", "’": "'", "“": '"', "”": '"',
}
_LATIN = ("\u00c0", "\u024f")      # accented Latin letters: é -> e, not e_acute
_HANDLER = "fem_impact.ascii_names"


def ascii_name(ch: str) -> str:
    """ASCII stand-in for one character (the character itself if it is ASCII)."""
    if ch.isascii():
        return ch
    if ch in _NAMES:
        return _NAMES[ch]
    if unicodedata.combining(ch):
        return ""
    base, *marks = unicodedata.normalize("NFKD", ch)
    if not base.isascii() and base not in _NAMES:
        return "?"
    if _LATIN[0] <= ch <= _LATIN[1]:
        marks = []
    return _NAMES.get(base, base) + "".join(_NAMES.get(m, "") for m in marks)


def _encodable(ch: str, encoding: str) -> bool:
    try:
        ch.encode(encoding)
    except (UnicodeEncodeError, LookupError):
        return False
    return True


def console_text(text: str, encoding: str | None) -> str:
    """`text` with every character `encoding` cannot encode replaced by its ASCII name,
    padding runs (two or more spaces) shortened to keep later columns in place."""
    encoding = encoding or "utf-8"
    if _encodable(text, encoding):
        return text
    lines = []
    for line in text.split("\n"):
        out, surplus, i = [], 0, 0
        while i < len(line):
            if line[i] == " " and surplus:
                end = len(line) - len(line[i:].lstrip(" "))
                cut = min(surplus, end - i - 1)
                out.append(" " * (end - i - cut))
                surplus, i = surplus - cut, end
                continue
            name = line[i] if _encodable(line[i], encoding) else ascii_name(line[i])
            surplus += len(name) - 1
            out.append(name)
            i += 1
        lines.append("".join(out))
    return "\n".join(lines)


def emit(text: str, stream=None) -> None:
    """Print one message (stdout by default) in a form the stream's encoding can show."""
    stream = sys.stdout if stream is None else stream
    print(console_text(text, getattr(stream, "encoding", None)), file=stream)


def _ascii_errors(exc):
    if not isinstance(exc, UnicodeEncodeError):
        raise exc
    return "".join(ascii_name(c) for c in exc.object[exc.start:exc.end]), exc.end


def guard_streams(*streams) -> None:
    """Make text written by anyone (argparse, subcommands from other packages) fall back
    to ASCII names instead of raising UnicodeEncodeError on these streams."""
    try:
        codecs.lookup_error(_HANDLER)
    except LookupError:
        codecs.register_error(_HANDLER, _ascii_errors)
    for stream in streams:
        encoding = (getattr(stream, "encoding", None) or "utf-8").lower().replace("_", "-")
        if not encoding.startswith("utf") and hasattr(stream, "reconfigure"):
            stream.reconfigure(errors=_HANDLER)


def note(message: str, quiet: bool) -> None:
    """A non-essential message on stderr (progress, files written); none with -q."""
    if not quiet:
        emit(message, sys.stderr)


def status(message: str, quiet: bool):
    """A spinner with the elapsed time on stderr while a block runs, on a terminal only
    (nothing with -q, when stderr is a file or pipe, or without rich)."""
    if quiet or not sys.stderr.isatty():
        return contextlib.nullcontext()
    try:
        from rich.console import Console
        from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn
    except ImportError:
        return contextlib.nullcontext()
    console = Console(stderr=True)
    utf = console.encoding.lower().startswith("utf")
    progress = Progress(SpinnerColumn("dots" if utf else "line"), TextColumn("{task.description}"),
                        TimeElapsedColumn(), console=console, transient=True)
    progress.add_task(console_text(message, console.encoding), total=None)
    return progress
