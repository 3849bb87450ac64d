"""ASCII fallback for consoles that cannot encode the symbols (docs: fem_impact/cli/console.py)."""

import io

import pytest

from fem_impact.cli.console import ascii_name, console_text, emit, guard_streams


@pytest.mark.parametrize("text, expected", [
    ("ω⁺", "omega+"), ("V₁⁺", "V1+"), ("Ẋ₂⁺", "X_dot2+"), ("θ̇⁺", "theta_dot+"),
    ("µm", "um"), ("kg·m²", "kg*m^2"), ("Domínguez", "Dominguez"), ("≈ 4e-06", "~ 4e-06"),
    ("docs/model.md §4", "docs/model.md section 4"), ("漢", "?"),
])
def test_ascii_names(text, expected):
    assert console_text(text, "ascii") == expected
    assert "".join(ascii_name(c) for c in text).isascii()


def test_only_what_the_encoding_lacks_is_replaced():
    assert console_text("peak 9 µm, ω = 2 rad/s, 3 m²", "cp1252") == "peak 9 µm, omega = 2 rad/s, 3 m²"
    assert console_text("ω θ̇ µ", "utf-8") == "ω θ̇ µ"


def test_columns_stay_aligned():
    rows = [("e", 0.58), ("θ̇⁺ reference (rad/s)", -75.97), ("V₁⁺ striker (m/s)", -1.009)]
    table = "\n".join(f"{label:<30} {value:>9.4g}  note" for label, value in rows)
    lines = console_text(table, "cp1252").splitlines()
    assert lines[1].startswith("theta_dot+ reference (rad/s)")
    assert len({line.index("note") for line in lines}) == 1


def test_emit_on_a_cp1252_stream_does_not_raise():
    raw = io.BytesIO()
    stream = io.TextIOWrapper(raw, encoding="cp1252")
    emit("ω⁺ = −6.29 rad/s, 41 µm", stream)
    stream.flush()
    assert raw.getvalue().decode("cp1252") == "omega+ = -6.29 rad/s, 41 µm\n"


def test_guarded_stream_falls_back_for_anyone_writing_to_it():
    raw = io.BytesIO()
    stream = io.TextIOWrapper(raw, encoding="cp1252")
    guard_streams(stream)
    stream.write("e∞ ± δ²")
    stream.flush()
    assert raw.getvalue().decode("cp1252") == "einf ± delta²"
