"""What every stage script shares: reading params.yaml, turning bad input into a clear
message and a non-zero exit, and tracking the run in MLflow once the outputs are written."""

from __future__ import annotations

import logging
import os
import sys
from collections.abc import Callable
from pathlib import Path

import yaml

# A stage runs the library of the tree it runs in: a queued or --temp experiment runs in
# a copy of the repository (.dvc/tmp/exps/...) whose src/ is its own snapshot, while the
# virtualenv's editable install points at the workspace's src/, edited since. So the
# tree's src/ goes first on the path, for this process and those it starts (workers).
SRC = Path(__file__).resolve().parents[1] / "src"
sys.path.insert(0, str(SRC))
os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(SRC), os.environ.get("PYTHONPATH")]))

import guided_exploration  # noqa: E402

if not Path(guided_exploration.__file__).resolve().is_relative_to(SRC):
    raise ImportError(f"guided_exploration imported from {guided_exploration.__file__}, not from {SRC}")

from guided_exploration import tracking  # noqa: E402
from guided_exploration.common.errors import DataError  # noqa: E402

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
