"""Dataset layouts: each reader turns one on-disk layout into a :class:`Dataset`."""

from __future__ import annotations

from pathlib import Path

from guided_exploration.common.errors import DataError
from guided_exploration.datasets import custom, icra2014, ispy32, raw
from guided_exploration.datasets.dataset import EXPLORED, UNEXPLORED, Dataset, Observations, context_name, load, write

READERS = {"ispy32": ispy32.read, "icra2014": icra2014.read, "custom": custom.read, "raw": raw.read}

__all__ = ["EXPLORED", "UNEXPLORED", "Dataset", "Observations", "context_name", "load", "read", "write", "READERS"]


def read(name: str, config: dict) -> Dataset:
    """Read dataset ``name`` as configured: ``config['format']`` picks the layout and
    ``config['path']`` is the folder it is read from."""
    layout = config.get("format")
    if layout not in READERS:
        raise DataError("params.yaml", f"dataset.{name}.format must be one of {sorted(READERS)}, got {layout!r}")
    if not config.get("path"):
        raise DataError("params.yaml", f"dataset.{name}.path is not set: name the folder to read")
    root = Path(config["path"]).expanduser()
    if not root.is_dir():
        raise DataError(root, f"folder of dataset {name!r} does not exist")
    return READERS[layout](root, config, name=name)
