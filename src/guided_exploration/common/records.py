"""A stage's tracking record: what a stage's ``main()`` returns (:class:`Tracked`) and the
small JSON file it becomes, ``data/processed/records/<dvc stage>.json``, a DVC output of
the stage (cached, not committed: it holds the stage's wall and CPU seconds). The stage
`track` logs every record present into the MLflow store (guided_exploration.tracking), so
that no other stage opens the store or imports MLflow, and a stage DVC skipped (its
outputs, the record among them, restored or unchanged) is in the store all the same.

A record holds the stage's name and dataset, its metrics, the params it names (else the
whole params.yaml of its run), the paths of its artifacts, its nested runs, its seconds
and the DVC context it ran in (stage, experiment, baseline commit)."""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

from guided_exploration.common.errors import DataError
from guided_exploration.common.io import atomic_file

RECORDS = Path("data/processed/records")
VERSION = 1


class Nested(NamedTuple):
    """A child run: ``name`` as listed in the UI, its ``params`` (also set as tags, to
    filter on, e.g. ``tags.estimator = 'lex'``) and its ``metrics``. A plain
    ``(name, params, metrics)`` tuple does as well."""

    name: str
    params: dict
    metrics: dict

    @classmethod
    def grid(cls, metrics: Mapping, keys: tuple[str, ...], name: str) -> list[Nested]:
        """One child per cell of a nested metrics dict whose first ``len(keys)`` levels
        are named ``keys``: ``grid(m, ("estimator", "budget"), "{estimator} @ {budget} s")``
        on ``{"lex": {"108": {"kappa": ...}}}`` gives "lex @ 108 s" with params
        estimator=lex, budget=108 and metrics kappa, ..."""

        def walk(level: Mapping, path: tuple) -> Iterator[Nested]:
            if len(path) == len(keys):
                params = dict(zip(keys, path))
                yield cls(name.format(**params), params, dict(level))
                return
            for key, inner in level.items():
                yield from walk(inner, (*path, str(key)))

        return list(walk(metrics, ()))


@dataclass
class Tracked:
    """What a stage's ``main()`` returns for ``stages/_common.run`` to record, once its
    outputs are written: ``metrics`` (nested dicts are flattened with '/', non-numbers
    are dropped when logged), ``artifacts`` (files or folders, e.g. the metrics JSON and
    figures; missing ones are skipped), ``nested`` child runs, and ``params`` (None: those
    of the whole params.yaml, as stages/_common.run records them). Params are flattened with '.'."""

    stage: str
    dataset: str | None = None
    metrics: dict = field(default_factory=dict)
    artifacts: list[str | Path] = field(default_factory=list)
    nested: list[Nested | tuple[str, dict, dict]] = field(default_factory=list)
    params: dict | None = None


def stage_name(script: str | Path, key: str | None = None) -> str:
    """The DVC stage a script runs as: ``<script stem>`` or ``<script stem>@<key>``
    (dvc.yaml names each stage after its script, a foreach stage's key its first argument)."""
    stem = Path(script).stem
    return f"{stem}@{key}" if key else stem


def record_path(stage: str, folder: str | Path = RECORDS) -> Path:
    return Path(folder) / f"{stage}.json"


def _plain(value: Any) -> Any:
    """JSON for what metrics and params hold: numpy scalars as numbers, paths as text,
    NaN and infinities as null."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if hasattr(value, "item") and callable(value.item):  # numpy scalars
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return str(value)


def to_json(
    record: Tracked, params: Mapping | None, wall_seconds: float, cpu_seconds: float, stage: str | None = None
) -> dict:
    """The record as written: ``params`` are the record's own when it names them."""
    return {
        "version": VERSION,
        "stage": record.stage,
        "dataset": record.dataset,
        "dvc": {
            "stage": stage or os.environ.get("DVC_STAGE"),
            "exp_name": os.environ.get("DVC_EXP_NAME"),
            "baseline_rev": os.environ.get("DVC_EXP_BASELINE_REV"),
        },
        "seconds": {"wall": round(wall_seconds, 3), "cpu": round(cpu_seconds, 3)},
        "metrics": _plain(record.metrics),
        "params": _plain(record.params if record.params is not None else (params or {})),
        "artifacts": [Path(p).as_posix() for p in record.artifacts],
        "nested": [_plain(list(child)) for child in record.nested],
    }


def write(
    record: Tracked,
    path: str | Path,
    params: Mapping | None = None,
    wall_seconds: float = 0.0,
    cpu_seconds: float = 0.0,
    stage: str | None = None,
) -> Path:
    """Write ``record`` to ``path`` (atomically), with the seconds the stage took."""
    path = Path(path)
    with atomic_file(path) as handle:
        json.dump(to_json(record, params, wall_seconds, cpu_seconds, stage), handle, indent=1, sort_keys=True)
        handle.write("\n")
    return path


def read(path: str | Path) -> dict:
    """A record written by :func:`write`; a clear error naming the file otherwise."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise DataError(path, f"not a readable tracking record ({exc})") from exc
    if not isinstance(data, dict):
        raise DataError(path, f"not a tracking record (a JSON object expected, got {type(data).__name__})")
    missing = [k for k in ("stage", "metrics", "params", "artifacts", "nested", "seconds") if k not in data]
    if missing:
        raise DataError(path, f"not a tracking record (missing {', '.join(missing)})")
    return data


def present(folder: str | Path = RECORDS) -> list[Path]:
    """The records in ``folder``, in name order."""
    folder = Path(folder)
    return sorted(folder.glob("*.json")) if folder.is_dir() else []
