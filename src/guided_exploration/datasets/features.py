"""Parsing and validating pre-extracted feature files (one row per observation)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from ..errors import DataError


def read_rows(path: Path, delimiter: str = ",") -> list[tuple[int, list[str]]]:
    """All non-blank rows of a CSV file with their 1-based line numbers."""
    if not path.is_file():
        raise DataError(path, "file is missing")
    text = path.read_text(encoding="utf-8", errors="replace")
    rows = [
        (number, row)
        for number, row in enumerate(csv.reader(text.splitlines(), delimiter=delimiter), start=1)
        if any(cell.strip() for cell in row)
    ]
    if not rows:
        raise DataError(path, "file is empty")
    return rows


def parse_vector(path: Path, row: int, cells: list[str], first_column: int) -> np.ndarray:
    """Floats of one row; a non-numeric, NaN or infinite value is an error naming its column."""
    try:
        values = np.array(cells, dtype=np.float64)
    except ValueError:
        for offset, cell in enumerate(cells):
            try:
                float(cell)
            except ValueError:
                raise DataError(
                    path, f"column {first_column + offset + 1}: non-numeric value {cell!r}", row
                ) from None
        raise
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        column = first_column + int(bad[0]) + 1
        raise DataError(path, f"column {column}: {cells[bad[0]]!r} is not a finite number", row)
    return values


def feature_matrix(
    path: Path, rows: list[tuple[int, list[str]]], id_columns: int, dimension: int | None = None
) -> np.ndarray:
    """Stack the feature part of ``rows``; every row must have the same number of columns."""
    expected = (dimension + id_columns) if dimension is not None else len(rows[0][1])
    if expected <= id_columns:
        raise DataError(path, f"expected feature columns after {id_columns} id column(s)", rows[0][0])
    vectors = []
    for number, cells in rows:
        if len(cells) != expected:
            raise DataError(path, f"expected {expected} columns, got {len(cells)}", number)
        vectors.append(parse_vector(path, number, cells[id_columns:], id_columns))
    return np.vstack(vectors)


def check_trials(path: Path, trials: list[int], rows: list[int], n_trials: int | None = None) -> None:
    """Trials of one object in one context must be 1..n, each exactly once."""
    seen: dict[int, int] = {}
    for trial, row in zip(trials, rows):
        if trial < 1:
            raise DataError(path, f"trial number must be >= 1, got {trial}", row)
        if trial in seen:
            raise DataError(path, f"duplicated trial {trial} (first at row {seen[trial]})", row)
        seen[trial] = row
    expected = n_trials if n_trials is not None else max(seen)
    missing = sorted(set(range(1, expected + 1)) - set(seen))
    if missing:
        raise DataError(path, f"missing trial {missing[0]} (expected trials 1..{expected})")
    extra = sorted(set(seen) - set(range(1, expected + 1)))
    if extra:
        raise DataError(path, f"trial {extra[0]} beyond the {expected} trials of other objects", seen[extra[0]])
