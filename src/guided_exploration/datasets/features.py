"""Parsing and validating pre-extracted feature files (one row per observation).

Files are streamed, never read whole: memory holds one row of text, one chunk of
about :data:`CHUNK_CELLS` cells being parsed and the float matrix being built. A file over its size
limit, a row over :data:`ROW_BYTES`, a cell over the csv module's field limit, text that
is not UTF-8 or a row the csv module cannot parse is an error naming the file and row."""

from __future__ import annotations

import csv
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import BinaryIO

import numpy as np

from guided_exploration.common.errors import DataError

MAX_FILE_MIB = 2048  # the default of dataset.<name>.max_file_mib
ROW_BYTES = 16 * 2**20
CHUNK_CELLS = 2**16  # cells parsed into floats at a time (a few MB of text objects)
MAX_TRIALS = 32767  # trials are stored as int16


def _lines(path: Path, handle: BinaryIO) -> Iterator[str]:
    """The file's lines decoded as UTF-8 (a leading byte order mark dropped), each under
    :data:`ROW_BYTES`."""
    number = 0
    while line := handle.readline(ROW_BYTES + 1):
        number += 1
        if len(line) > ROW_BYTES:
            raise DataError(path, f"row longer than {ROW_BYTES // 2**20} MiB", number)
        try:
            yield line.decode("utf-8-sig" if number == 1 else "utf-8")
        except UnicodeDecodeError as exc:
            if number == 1 and line[:2] in (b"\xff\xfe", b"\xfe\xff"):
                raise DataError(path, "text is UTF-16: save the file as UTF-8", number) from None
            raise DataError(
                path,
                f"not UTF-8 text (byte {line[exc.start]:#04x} at position {exc.start + 1}): save the file as UTF-8",
                number,
            ) from None


def check_file(path: Path, max_mib: float = MAX_FILE_MIB) -> None:
    """``path`` is a file of at most ``max_mib`` MiB."""
    if not path.is_file():
        raise DataError(path, "not a file" if path.exists() else "file is missing")
    size = path.stat().st_size
    if size > max_mib * 2**20:
        raise DataError(
            path, f"file is {size:,} bytes, over the limit of {max_mib:g} MiB (dataset.<name>.max_file_mib)"
        )


def rows(path: Path, delimiter: str = ",", max_mib: float = MAX_FILE_MIB) -> Iterator[tuple[int, list[str]]]:
    """Stream the non-blank rows of a CSV file with the 1-based line each starts on."""
    check_file(path, max_mib)
    with path.open("rb") as handle:
        reader = csv.reader(_lines(path, handle), delimiter=delimiter)
        while True:
            start = reader.line_num + 1
            try:
                cells = next(reader)
            except StopIteration:
                return
            except csv.Error as exc:
                if "field limit" in str(exc):
                    raise DataError(path, f"a cell is longer than {csv.field_size_limit()} characters", start) from None
                if "new-line character" in str(exc):
                    raise DataError(
                        path, "a carriage return inside a cell: lines must end in \\n or \\r\\n", start
                    ) from None
                raise DataError(path, f"not a CSV row: {exc}", start) from None
            if any(cell.strip() for cell in cells):
                yield start, cells


def max_file_mib(config: dict, name: str) -> float:
    """``dataset.<name>.max_file_mib``: the largest file the layout reads, in MiB."""
    value = config.get("max_file_mib", MAX_FILE_MIB)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < float("inf"):
        raise DataError("params.yaml", f"dataset.{name}.max_file_mib must be a number of MiB > 0, got {value!r}")
    return float(value)


def read_rows(path: Path, delimiter: str = ",") -> list[tuple[int, list[str]]]:
    """All non-blank rows of a small CSV file with their 1-based line numbers."""
    found = list(rows(path, delimiter))
    if not found:
        raise DataError(path, "file is empty")
    return found


def parse_vector(path: Path, row: int, cells: list[str], first_column: int) -> np.ndarray:
    """Floats of one row; a non-numeric, NaN or infinite value is an error naming its column."""
    values = np.empty(len(cells))
    for offset, cell in enumerate(cells):
        try:
            values[offset] = float(cell)
        except ValueError:
            raise DataError(path, f"column {first_column + offset + 1}: non-numeric value {cell!r}", row) from None
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        column = first_column + int(bad[0]) + 1
        raise DataError(path, f"column {column}: {cells[bad[0]]!r} is not a finite number", row)
    return values


def _parse(path: Path, chunk: list[tuple[int, list[str]]], id_columns: int) -> np.ndarray:
    """One chunk of rows as floats; on a bad value, the row-by-row parse names it."""
    try:
        values = np.array([cells[id_columns:] for _, cells in chunk], dtype=np.float64)
    except ValueError:
        values = None
    if values is None or not np.isfinite(values).all():
        values = np.vstack([parse_vector(path, number, cells[id_columns:], id_columns) for number, cells in chunk])
    return values


def feature_matrix(
    path: Path, rows: Iterable[tuple[int, list[str]]], id_columns: int, dimension: int | None = None
) -> np.ndarray:
    """Stack the feature part of ``rows`` (any iterable, parsed a chunk of about
    :data:`CHUNK_CELLS` cells at a time); every row must have the same number of columns."""
    expected = (dimension + id_columns) if dimension is not None else None
    blocks, chunk = [], []
    for number, cells in rows:
        if expected is None:
            expected = len(cells)
        if expected <= id_columns:
            raise DataError(path, f"expected feature columns after {id_columns} id column(s)", number)
        if len(cells) != expected:
            raise DataError(path, f"expected {expected} columns, got {len(cells)}", number)
        chunk.append((number, cells))
        if len(chunk) * expected >= CHUNK_CELLS:
            blocks.append(_parse(path, chunk, id_columns))
            chunk = []
    if chunk:
        blocks.append(_parse(path, chunk, id_columns))
    if not blocks:
        raise DataError(path, "no observations")
    return blocks[0] if len(blocks) == 1 else np.concatenate(blocks)


def check_trials(path: Path, trials: list[int], rows: list[int], n_trials: int | None = None) -> None:
    """Trials of one object in one context must be 1..n, each exactly once."""
    seen: dict[int, int] = {}
    for trial, row in zip(trials, rows):
        if trial < 1:
            raise DataError(path, f"trial number must be >= 1, got {trial}", row)
        if trial > MAX_TRIALS:
            raise DataError(path, f"trial number must be <= {MAX_TRIALS}, got {trial}", row)
        if trial in seen:
            raise DataError(path, f"duplicated trial {trial} (first at row {seen[trial]})", row)
        seen[trial] = row
    expected = n_trials if n_trials is not None else max(seen)
    extra = sorted(t for t in seen if t > expected)
    if len(seen) - len(extra) < expected:
        missing = next(t for t in range(1, expected + 1) if t not in seen)
        raise DataError(path, f"missing trial {missing} (expected trials 1..{expected})")
    if extra:
        raise DataError(path, f"trial {extra[0]} beyond the {expected} trials of other objects", seen[extra[0]])
