"""What every stage script shares: reading params.yaml, turning bad input into a clear
message and a non-zero exit, and tracking the run in MLflow once the outputs are written."""

from __future__ import annotations

import logging
import sys
from collections.abc import Callable
from pathlib import Path

import yaml

from guided_exploration import tracking
from guided_exploration.errors import DataError

PARAMS = Path("params.yaml")


def params(path: str | Path = PARAMS) -> dict:
    return yaml.safe_load(Path(path).read_text())


def run(main: Callable[[], tracking.Tracked | None]) -> None:
    """Run a stage's ``main``; when it returns a :class:`~guided_exploration.tracking.Tracked`
    record, log it (with the whole params.yaml unless the record names its params)
    after ``main`` has written every output, so a tracking failure only warns."""
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    try:
        record = main()
    except DataError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    if isinstance(record, tracking.Tracked):
        tracking.log(record, params() if PARAMS.is_file() else None)
