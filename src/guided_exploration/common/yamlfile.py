"""YAML files (params.yaml, dvc.yaml, a dataset's behaviors.yaml) read as ``yaml.safe_load``
reads them: the same objects, with libyaml's parser when PyYAML has it (several times
faster on params.yaml, which every stage reads)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def load(text: str) -> Any:
    """``yaml.safe_load(text)``."""
    return yaml.load(text, Loader=LOADER)


def read(path: str | Path) -> Any:
    """``yaml.safe_load`` of the file at ``path``."""
    return load(Path(path).read_text())
