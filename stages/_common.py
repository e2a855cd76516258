"""What every stage script shares: reading params.yaml and turning bad input into a
clear message and a non-zero exit."""

from __future__ import annotations

import logging
import sys
from collections.abc import Callable
from pathlib import Path

import yaml

from guided_exploration.errors import DataError


def params(path: str | Path = "params.yaml") -> dict:
    return yaml.safe_load(Path(path).read_text())


def run(main: Callable[[], None]) -> None:
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    try:
        main()
    except DataError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
