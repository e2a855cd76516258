"""Compose ``conf/`` into ``params.yaml`` exactly as ``dvc exp run`` does (DVC's Hydra
integration), for edits made to ``conf/`` by hand: ``python -m guided_exploration.config.params``."""

from __future__ import annotations

import sys
from pathlib import Path

from dvc.utils.hydra import compose_and_dump


def compose(root: Path = Path("."), overrides: list[str] | None = None, output: Path | None = None) -> Path:
    root = root.resolve()
    output = output or root / "params.yaml"
    compose_and_dump(output, str(root / "conf"), None, "config", str(root), overrides or [])
    return output


if __name__ == "__main__":
    print(compose(overrides=sys.argv[1:]))
