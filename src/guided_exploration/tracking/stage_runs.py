"""The stage runs in the MLflow store (stage track): every stage writes its tracking record
(guided_exploration.common.records, data/processed/records/<stage>.json, a DVC output of
the stage), and the track stage logs each record present as the stage's run, with its
children and artifacts, under the DVC stage and experiment the stage ran in. Logged once: a
digest of the record (which holds the stage's seconds, so one per execution) tags the run,
and a record whose digest is in the store already is left alone, whether DVC ran or
skipped its stage this time."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable, Mapping
from pathlib import Path

from guided_exploration.common import records
from guided_exploration.common.errors import DataError
from guided_exploration.common.records import Nested, Tracked
from guided_exploration.tracking.store import (
    EXPERIMENT,
    _check_sqlite,
    _one_line,
    _quiet_store_logs,
    _store_logs_silenced,
    _warn,
    enabled,
    log,
    tracking_uri,
)

RECORD_DIGEST_TAG = "record.digest"


def record_digest(record: Mapping) -> str:
    """What identifies a stage execution in the store: its whole record."""
    return hashlib.sha256(json.dumps(record, sort_keys=True).encode()).hexdigest()


def _logged_digests(uri: str) -> set[str]:
    from mlflow import MlflowClient

    _quiet_store_logs()
    client = MlflowClient(tracking_uri=uri)
    experiment = client.get_experiment_by_name(EXPERIMENT)
    if experiment is None:
        return set()
    found, token = set(), None
    while True:
        page = client.search_runs(
            [experiment.experiment_id],
            filter_string=f"tags.`{RECORD_DIGEST_TAG}` LIKE '%'",
            max_results=1000,
            page_token=token,
        )
        found.update(run.data.tags[RECORD_DIGEST_TAG] for run in page)
        token = page.token
        if not token:
            return found


def log_record(record: Mapping, root: str | Path | None = None, digest: str | None = None) -> str | None:
    """Log one record (:func:`guided_exploration.common.records.read`) as its stage's run:
    its metrics and its seconds (``wall_seconds``, ``cpu_seconds``), its params, artifacts
    and children; returns the run id (None when not tracked)."""
    seconds = record.get("seconds") or {}
    metrics = {
        **(record.get("metrics") or {}),
        "wall_seconds": seconds.get("wall"),
        "cpu_seconds": seconds.get("cpu"),
    }
    tracked = Tracked(
        record["stage"],
        record.get("dataset"),
        metrics,
        list(record.get("artifacts") or []),
        [Nested(*child) for child in record.get("nested") or []],
        record.get("params") or {},
    )
    context = {**(record.get("dvc") or {}), "tags": {RECORD_DIGEST_TAG: digest or record_digest(record)}}
    return log(tracked, root=root, context=context)


def log_records(paths: Iterable[str | Path], root: str | Path | None = None) -> dict[str, int]:
    """Log every record of ``paths`` not in the store yet; returns how many were "logged",
    "present" (logged before) and "not tracked" (tracking off, or the store failed: one warning)."""
    paths = list(paths)
    counts = {"logged": 0, "present": 0, "not tracked": 0}
    if not paths:
        return counts
    if not enabled():
        counts["not tracked"] = len(paths)
        return counts
    uri = tracking_uri(root)
    try:
        with _store_logs_silenced():
            _check_sqlite(uri)
            logged = _logged_digests(uri)
    except Exception as exc:  # noqa: BLE001
        _warn(f"cannot read the store, stage runs not tracked ({_one_line(exc)}); store {uri}")
        counts["not tracked"] = len(paths)
        return counts
    for path in paths:
        try:
            record = records.read(path)
        except DataError as exc:  # a record that cannot be read is not logged; the others are
            _warn(str(exc))
            counts["not tracked"] += 1
            continue
        digest = record_digest(record)
        if digest in logged:
            counts["present"] += 1
            continue
        outcome = "logged" if log_record(record, root, digest) else "not tracked"
        counts[outcome] += 1
        if outcome == "not tracked":  # the store failed (one warning): the rest is not tracked either
            counts["not tracked"] += len(paths) - sum(counts.values())
            return counts
        logged.add(digest)
    return counts
