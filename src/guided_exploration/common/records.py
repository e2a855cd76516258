"""A stage's tracking record: what a stage's ``main()`` returns (:class:`Tracked`) and the
small JSON file it becomes, ``data/processed/records/<dvc stage>.json``, a DVC output of
the stage (``cache: false``, committed as the reports are: a fresh clone holds every
stage's record). The stage `track` logs every record present into the MLflow store
(guided_exploration.tracking), so that no other stage opens the store or imports MLflow,
and a stage DVC skipped is in the store all the same.

A record holds the stage's name and dataset, its metrics, the params it names (else none:
the track stage logs the whole params.yaml), the paths of its artifacts and its nested
runs: what the stage's inputs determine, so that a rerun writes the same bytes and the
committed record and dvc.lock stay the same. What differs from run to run, the stage's
wall and CPU seconds and the DVC context it ran in (stage, experiment, baseline commit),
goes beside the MLflow store, in ``<root>/.stage_seconds/<stage>.<record digest>.json``
(root: see :func:`repository_root`), a by-product like the store itself (not an output,
not committed)."""

from __future__ import annotations

import hashlib
import json
import logging
import math
import os
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

from guided_exploration.common.errors import DataError
from guided_exploration.common.io import atomic_file

RECORDS = Path("data/processed/records")
SECONDS = ".stage_seconds"
VERSION = 1
# The stages of dvc.yaml itself; every other kind is a foreach in pipelines/<kind>/dvc.yaml
# (tests/test_stage_deps.py holds the files to it).
SINGLE_STAGES = ("check", "claims", "controls", "track")

logger = logging.getLogger(__name__)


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
    figures; missing ones are skipped), ``nested`` child runs, and ``params`` (None: the
    track stage logs the whole params.yaml with the record). Params are flattened with '.'."""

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


def stage_address(kind: str, key: str | None = None) -> str:
    """How ``dvc repro`` names a stage, or every stage of a kind, from the project's folder:
    a stage of many (a ``foreach``) is in pipelines/<kind>/dvc.yaml, one dvc.yaml and
    dvc.lock per kind (docs/protocols.md, "The stage graph"); a single stage is in dvc.yaml."""
    if key is None:
        return f"pipelines/{kind}/dvc.yaml" if kind not in SINGLE_STAGES else kind
    return f"pipelines/{kind}/dvc.yaml:{kind}@{key}"


def dvc_stage() -> str | None:
    """The stage DVC runs this process as (DVC_STAGE), by its name: DVC sets the address,
    ``pipelines/<kind>/dvc.yaml:<kind>@<key>`` for a stage outside dvc.yaml."""
    return os.environ.get("DVC_STAGE", "").rsplit(":", 1)[-1] or None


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


def repository_root() -> Path:
    """DVC_ROOT when DVC runs the stage (a queued or ``--temp`` experiment runs in a
    temporary copy, and DVC points DVC_ROOT back at the repository), else the nearest
    folder holding dvc.yaml, else the working directory."""
    if os.environ.get("DVC_ROOT"):
        return Path(os.environ["DVC_ROOT"]).resolve()
    here = Path.cwd().resolve()
    return next((p for p in (here, *here.parents) if (p / "dvc.yaml").is_file()), here)


def to_json(record: Tracked) -> dict:
    """The record as written (``params``: null unless the record names them)."""
    return {
        "version": VERSION,
        "stage": record.stage,
        "dataset": record.dataset,
        "metrics": _plain(record.metrics),
        "params": None if record.params is None else _plain(record.params),
        "artifacts": [Path(p).as_posix() for p in record.artifacts],
        "nested": [_plain(list(child)) for child in record.nested],
    }


# Words that name a clock reading in a key: a record is a committed output a rerun writes
# byte for byte again, so no stage's seconds may reach it (they go to .stage_seconds/).
CLOCK_WORDS = ("second", "time", "duration", "elapsed")


def clock_keys(value: Any, path: str = "") -> list[str]:
    """The keys of a record (its metrics, params and nested runs, at any depth) that name
    a clock reading (:data:`CLOCK_WORDS`), as '/'-joined paths."""
    found = []
    if isinstance(value, Mapping):
        for key, inner in value.items():
            where = f"{path}/{key}" if path else str(key)
            if any(word in str(key).lower() for word in CLOCK_WORDS):
                found.append(where)
            found += clock_keys(inner, where)
    elif isinstance(value, (list, tuple)):
        for i, inner in enumerate(value):
            found += clock_keys(inner, f"{path}[{i}]")
    return found


def digest(data: Mapping) -> str:
    """The SHA-256 of a record's (or its seconds') JSON, keys sorted."""
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def _write_json(data: Mapping, path: Path) -> None:
    with atomic_file(path) as handle:
        json.dump(data, handle, indent=1, sort_keys=True)
        handle.write("\n")


def seconds_path(stage: str, record_digest: str, root: str | Path | None = None) -> Path:
    root = Path(root) if root is not None else repository_root()
    return root / SECONDS / f"{stage}.{record_digest[:16]}.json"


def write(
    record: Tracked,
    path: str | Path,
    wall_seconds: float | None = None,
    cpu_seconds: float | None = None,
) -> Path:
    """Write ``record`` to ``path`` (atomically) and, given ``wall_seconds``, the stage's
    seconds and DVC context beside the store (:func:`seconds_path`; a failure to write
    them only logs a line: they are a by-product). A record whose keys name a clock
    reading (:func:`clock_keys`) is refused with a ValueError, nothing written."""
    path = Path(path)
    data = to_json(record)
    timed = clock_keys({k: data[k] for k in ("metrics", "nested")})
    if timed:
        raise ValueError(
            f"{path}: the record of {record.stage} holds clock readings ({', '.join(timed)}); a record is "
            "a committed output that a rerun must write byte for byte again: the stage's seconds go to "
            f"{SECONDS}/ (pass them as wall_seconds)"
        )
    _write_json(data, path)
    if wall_seconds is not None:
        stage = path.stem  # the DVC stage (see stage_name), as dvc.yaml names its record
        seconds = {
            "wall": round(wall_seconds, 3),
            "cpu": None if cpu_seconds is None else round(cpu_seconds, 3),
            "dvc": {
                "stage": dvc_stage() or stage,
                "exp_name": os.environ.get("DVC_EXP_NAME"),
                "baseline_rev": os.environ.get("DVC_EXP_BASELINE_REV"),
            },
        }
        try:
            _write_json(seconds, seconds_path(stage, digest(data)))
        except OSError as exc:
            logger.info("tracking: the seconds of %s not kept (%s)", stage, exc)
    return path


def read_seconds(stage: str, record_digest: str, root: str | Path | None = None) -> dict | None:
    """The seconds and DVC context of the last run of ``stage`` that wrote the record of
    digest ``record_digest``, when kept here (None: e.g. a record restored by DVC)."""
    try:
        data = json.loads(seconds_path(stage, record_digest, root).read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def read(path: str | Path) -> dict:
    """A record written by :func:`write`; a clear error naming the file otherwise."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise DataError(path, f"not a readable tracking record ({exc})") from exc
    if not isinstance(data, dict):
        raise DataError(path, f"not a tracking record (a JSON object expected, got {type(data).__name__})")
    missing = [k for k in ("stage", "metrics", "params", "artifacts", "nested") if k not in data]
    if missing:
        raise DataError(path, f"not a tracking record (missing {', '.join(missing)})")
    return data


def present(folder: str | Path = RECORDS) -> list[Path]:
    """The records in ``folder``, in name order."""
    folder = Path(folder)
    return sorted(folder.glob("*.json")) if folder.is_dir() else []
