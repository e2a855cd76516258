"""Atomic writes: outputs appear whole or not at all (write to a temporary, then rename).

A temporary is named ``.<final name>.<random>.tmp`` beside ``final``. A run killed
mid-write (SIGKILL: no ``except``/``finally`` runs) leaves its temporary behind; the next
write of the same output removes it. That cannot hit a live writer: DVC runs one stage
per output at a time (it holds the repository lock), so a temporary of an output being
written now is a leftover. Temporaries get the permissions a plain ``open``/``mkdir``
would (``0o666``/``0o777`` less the umask), not ``mkstemp``'s owner-only ones."""

from __future__ import annotations

import contextlib
import functools
import json
import logging
import os
import re
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

logger = logging.getLogger(__name__)


@functools.cache
def _umask() -> int:
    """The process's umask, read once (reading it means setting it)."""
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _remove_leftovers(final: Path) -> None:
    """Remove the temporaries of ``final`` that a killed run left (see the module's
    docstring for why none can belong to a live writer)."""
    pattern = re.compile(rf"\.{re.escape(final.name)}\.[^.]+\.tmp")  # not another output's: no dot inside
    leftovers = sorted(p for p in final.parent.iterdir() if pattern.fullmatch(p.name))
    for path in leftovers:
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path, ignore_errors=True)
        else:
            with contextlib.suppress(FileNotFoundError):
                path.unlink()
    if leftovers:
        logger.info(
            "removed %d temporary %s left by a killed run: %s",
            len(leftovers),
            "output" if len(leftovers) == 1 else "outputs",
            ", ".join(str(p) for p in leftovers),
        )


@contextlib.contextmanager
def atomic_dir(final: str | Path) -> Iterator[Path]:
    """Yield a fresh temporary folder beside ``final``; on success it replaces ``final``."""
    final = Path(final)
    final.parent.mkdir(parents=True, exist_ok=True)
    _remove_leftovers(final)
    tmp = Path(tempfile.mkdtemp(prefix=f".{final.name}.", suffix=".tmp", dir=final.parent))
    tmp.chmod(0o777 & ~_umask())
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if final.exists():
        shutil.rmtree(final)
    os.replace(tmp, final)


@contextlib.contextmanager
def atomic_file(final: str | Path, mode: str = "w") -> Iterator[Any]:
    """Open a temporary file beside ``final``; on success it is renamed to ``final``."""
    final = Path(final)
    final.parent.mkdir(parents=True, exist_ok=True)
    _remove_leftovers(final)
    fd, tmp = tempfile.mkstemp(prefix=f".{final.name}.", suffix=".tmp", dir=final.parent)
    try:
        os.chmod(fd, 0o666 & ~_umask())
        with os.fdopen(fd, mode) as handle:
            yield handle
        os.replace(tmp, final)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_json(obj: Any, path: str | Path) -> None:
    with atomic_file(path) as handle:
        json.dump(obj, handle, indent=2, sort_keys=False)
        handle.write("\n")


def write_text(text: str, path: str | Path) -> None:
    with atomic_file(path) as handle:
        handle.write(text)


def write_parquet(table: pd.DataFrame | pa.Table, path: str | Path) -> None:
    """Write one Parquet file, whole or not at all."""
    if isinstance(table, pd.DataFrame):
        table = pa.Table.from_pandas(table, preserve_index=False)
    with atomic_file(path, "wb") as handle:
        pq.write_table(table, handle)
