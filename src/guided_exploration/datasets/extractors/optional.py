"""Imports of the optional extras (``shape``: open3d, ``deep``: torch and a backbone),
turned into an error naming the file that needs them and how to install them."""

from __future__ import annotations

import importlib
from pathlib import Path
from types import ModuleType

from guided_exploration.common.errors import DataError


def require(module: str, extra: str, path: Path) -> ModuleType:
    try:
        return importlib.import_module(module)
    except Exception as exc:  # not installed, a system library missing, or built for another torch
        raise DataError(
            path,
            f"needs the optional extra '{extra}' ({module} does not import: {exc}); "
            f"install it with: pip install -r requirements-{extra}.lock",
        ) from None
