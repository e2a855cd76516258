"""Haptic features: each joint's effort over the recording, resampled into ``time_bins``
equal spans of its time column (the mean effort of each span)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from guided_exploration.common.errors import DataError
from guided_exploration.datasets.features import parse_vector, read_rows

POSITION = "position_"  # prefix of the optional joint position columns


def _read(path: Path) -> tuple[list[str], int, np.ndarray]:
    """Header, its row number and the [sample, column] values of an effort file."""
    rows = read_rows(path)
    header = [cell.strip() for cell in rows[0][1]]
    if not header or header[0] != "time" or len(header) < 2:
        raise DataError(path, f"header must be 'time,<joint>,...', got {','.join(header)!r}", rows[0][0])
    body = rows[1:]
    if len(body) < 2:
        raise DataError(path, f"needs at least 2 samples, has {len(body)}")
    values = []
    for number, cells in body:
        if len(cells) != len(header):
            raise DataError(path, f"expected {len(header)} columns, got {len(cells)}", number)
        values.append(parse_vector(path, number, cells, 0))
    table = np.vstack(values)
    steps = np.flatnonzero(np.diff(table[:, 0]) <= 0)
    if steps.size:
        raise DataError(path, "time must increase from row to row", body[steps[0] + 1][0])
    return header, rows[0][0], table


def joint_names(path: Path) -> list[str]:
    """The effort columns of a file, in order (what ``joints: null`` stands for)."""
    header = [cell.strip() for cell in read_rows(path)[0][1]]
    return [c for c in header[1:] if not c.startswith(POSITION)]


def resample(time: np.ndarray, values: np.ndarray, time_bins: int) -> np.ndarray:
    """[bin, column] mean of the samples in each of ``time_bins`` equal spans of ``time``;
    a span holding no sample takes the value interpolated at its center."""
    start, span = time[0], (time[-1] - time[0]) / time_bins
    which = np.minimum(((time - start) / span).astype(int), time_bins - 1)
    counts = np.bincount(which, minlength=time_bins)
    sums = np.stack([np.bincount(which, weights=column, minlength=time_bins) for column in values.T], axis=1)
    out = sums / np.maximum(counts, 1)[:, None]
    empty = counts == 0
    if empty.any():
        centers = start + span * (np.flatnonzero(empty) + 0.5)
        out[empty] = np.stack([np.interp(centers, time, column) for column in values.T], axis=1)
    return out


def extract(path: Path, time_bins: int = 10, joints: list[str] | None = None, positions: bool = False) -> np.ndarray:
    """[joint, time bin] mean effort, flattened: ``time_bins * len(joints)`` values (then
    as many for the positions, when ``positions``). ``joints`` names the expected effort
    columns; a file lacking one is an error."""
    header, header_row, table = _read(path)
    joints = list(joints) if joints is not None else joint_names(path)
    columns = joints + ([POSITION + j for j in joints] if positions else [])
    missing = [c for c in columns if c not in header]
    if missing:
        raise DataError(path, f"no column for joint {missing[0]!r} (expected {', '.join(columns)})", header_row)
    chosen = table[:, [header.index(c) for c in columns]]
    return resample(table[:, 0], chosen, time_bins).T.reshape(-1)
