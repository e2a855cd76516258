"""Arrays and columns made without I/O: the distinct rows of arrays side by side (by their
bytes), and a text column from distinct texts and their codes."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pyarrow as pa


def distinct_rows(*arrays: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(first, inverse) for the rows of ``arrays`` side by side (each of the same length,
    any shape and dtype after the first axis): ``first`` the position of each distinct
    row's first appearance, in that order, and ``inverse`` [row] its index among them, so
    that ``a[first][inverse]`` is ``a`` for every array. Rows are equal when their bytes
    are (-0.0 and 0.0 differ; nothing merges that is not equal). Hashing the bytes is
    linear: np.unique(axis=0) sorts rows column by column."""
    n = len(arrays[0])
    if any(len(a) != n for a in arrays):
        raise ValueError(f"the arrays differ in length: {[len(a) for a in arrays]}")
    parts = [np.ascontiguousarray(a).reshape(n, -1).view(np.uint8) for a in arrays] if n else []
    if not parts:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp)
    key = np.concatenate(parts, axis=1) if len(parts) > 1 else parts[0]
    slot: dict[bytes, int] = {}
    inverse = np.fromiter((slot.setdefault(row.tobytes(), len(slot)) for row in key), dtype=np.intp, count=n)
    first = np.full(len(slot), n, dtype=np.intp)
    np.minimum.at(first, inverse, np.arange(n))
    return first, inverse


def text_column(distinct: list[str], codes: np.ndarray) -> pd.Series:
    """``distinct[codes]`` as a text column (pyarrow strings, what ``astype(str)`` gives),
    made in one pass without a Python string per row: millions of rows with far fewer
    distinct texts (the policy table's sequences, the evaluator's labels)."""
    return pd.Series(pd.array(pa.array(distinct, pa.large_string()).take(codes), dtype="str"))
