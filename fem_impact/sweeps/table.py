"""Rows of a sweep as CSV cells, and the cells back as typed columns (numpy, Parquet)."""

from __future__ import annotations

import math

from fem_impact.sweeps.grid import toml_value
from fem_impact.sweeps.text import cell, one_line
from fem_impact.sweeps.worker import RESULT_FIELDS

INTEGER_FIELDS = ("impacts",)


def row_cells(values, row: dict) -> list:
    """results.csv cells of one point: its varied values, then COLUMNS."""
    return [cell(v) for v in values] + [cell(row[k]) for k in RESULT_FIELDS] + \
        [row["status"], one_line(row["message"])]


def result_value(text: str, key: str, missing):
    if text == "":
        return missing
    return int(text) if key in INTEGER_FIELDS else float(text)


def _number_or_toml(text: str):
    """A varied cell as a value; float() first, as most cells are numbers."""
    try:
        return int(text) if text.lstrip("-").isdigit() else float(text)
    except ValueError:
        return toml_value(text)


def _varied_dtype(values) -> str:
    if all(isinstance(v, bool) for v in values):
        return "?"
    if all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        return "i8"
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return "f8"
    return "O"


def structured(paths, points, rows):
    """A numpy structured array: one field per varied path (the planned values), then
    RESULT_FIELDS (float64; NaN where a point has no value, impacts 0 for a failed point),
    status and message (str). `rows` are results.csv cells in the order of `points`."""
    import numpy as np
    columns = list(zip(*points)) if points else [()] * len(paths)
    dtype = [(p, _varied_dtype(c)) for p, c in zip(paths, columns)]
    dtype += [(k, "i8" if k in INTEGER_FIELDS else "f8") for k in RESULT_FIELDS]
    dtype += [("status", "O"), ("message", "O")]
    n = len(paths)
    records = []
    for values, cells in zip(points, rows):
        results = [result_value(text, key, 0 if key in INTEGER_FIELDS else math.nan)
                   for text, key in zip(cells[n:], RESULT_FIELDS)]
        varied = [v if _varied_dtype([v]) != "O" or isinstance(v, str) else cell(v) for v in values]
        records.append(tuple(varied) + tuple(results) + tuple(cells[n + len(RESULT_FIELDS):]))
    return np.array(records, dtype=dtype)


def varied_column(cells) -> list:
    """A varied path's cells as numbers where every one is a number, else as their text."""
    parsed = [_number_or_toml(text) for text in cells]
    numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in parsed)
    whole = numeric and all(isinstance(v, int) for v in parsed)
    return [int(v) for v in parsed] if whole else \
        [float(v) for v in parsed] if numeric else list(cells)


def typed_columns(paths, rows) -> dict:
    """{column: values} from results.csv cells: varied columns as numbers where every
    cell is one (else their text), results as numbers with None where missing."""
    n = len(paths)
    out = {path: varied_column([r[j] for r in rows]) for j, path in enumerate(paths)}
    for j, key in enumerate(RESULT_FIELDS):
        out[key] = [result_value(r[n + j], key, None) for r in rows]
    out["status"] = [r[n + len(RESULT_FIELDS)] for r in rows]
    out["message"] = [r[n + len(RESULT_FIELDS) + 1] for r in rows]
    return out
