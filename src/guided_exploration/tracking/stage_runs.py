"""The stage runs in the MLflow store (stage track): every stage writes its tracking record
(guided_exploration.common.records, data/processed/records/<stage>.json, a DVC output of
the stage) and its seconds beside the store, and the track stage logs each record present
as the stage's run, with its children and artifacts, its seconds, and the DVC stage and
experiment the stage ran in (the track stage's own when the record has no seconds here,
e.g. restored by DVC). Logged once: a digest of the record and its seconds (one per
execution) tags the run, and one already in the store is left alone, whether DVC ran or
skipped the stage this time."""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from pathlib import Path

from guided_exploration.common import records
from guided_exploration.common.errors import DataError
from guided_exploration.common.records import Nested, Tracked
from guided_exploration.tracking.store import (
    EXPERIMENT,
    _one_line,
    _store_logs_silenced,
    _warn,
    client_for,
    enabled,
    log,
    reusing,
    tracking_uri,
)

RECORD_DIGEST_TAG = "record.digest"


def record_digest(record: Mapping, seconds: Mapping | None = None) -> str:
    """What identifies a stage execution in the store: its record and, when known, its seconds."""
    recorded = records.digest(record)
    return recorded if seconds is None else records.digest({"record": recorded, "seconds": seconds})


def _logged_digests(uri: str) -> set[str]:
    client = client_for(uri)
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


def log_record(
    record: Mapping,
    root: str | Path | None = None,
    seconds: Mapping | None = None,
    digest: str | None = None,
    stage: str | None = None,
    params: Mapping | None = None,
) -> str | None:
    """Log one record (:func:`guided_exploration.common.records.read`) as its stage's run:
    its metrics and, given its ``seconds`` (:func:`~guided_exploration.common.records.read_seconds`),
    ``wall_seconds`` and ``cpu_seconds`` under the DVC context it ran in; its params,
    artifacts and children; ``stage``: the DVC stage that wrote it (its file's name);
    ``params``: those logged when the record names none (the track stage's params.yaml).
    Returns the run id (None when not tracked)."""
    metrics = dict(record.get("metrics") or {})
    if seconds is not None:
        metrics |= {"wall_seconds": seconds.get("wall"), "cpu_seconds": seconds.get("cpu")}
    tracked = Tracked(
        record["stage"],
        record.get("dataset"),
        metrics,
        list(record.get("artifacts") or []),
        [Nested(*child) for child in record.get("nested") or []],
        record["params"] if record.get("params") is not None else dict(params or {}),
    )
    tag = {RECORD_DIGEST_TAG: digest or record_digest(record, seconds)}
    if seconds is not None:
        context = {**(seconds.get("dvc") or {}), "tags": tag}
    else:  # no seconds kept (a record DVC restored): the DVC experiment logging it
        context = {
            "stage": stage,
            "exp_name": os.environ.get("DVC_EXP_NAME"),
            "baseline_rev": os.environ.get("DVC_EXP_BASELINE_REV"),
            "tags": tag,
        }
    return log(tracked, root=root, context=context)


def log_records(
    paths: Iterable[str | Path], params: Mapping | None = None, root: str | Path | None = None
) -> dict[str, int]:
    """Log every record of ``paths`` not in the store yet (``params``: those of a record
    that names none, see :func:`log_record`); returns how many were "logged",
    "present" (logged before) and "not tracked" (tracking off, or the store failed: one warning)."""
    paths = list(paths)
    counts = {"logged": 0, "present": 0, "not tracked": 0}
    if not paths:
        return counts
    if not enabled():
        counts["not tracked"] = len(paths)
        return counts
    uri = tracking_uri(root)
    with reusing(uri):  # one client for every record
        try:
            with _store_logs_silenced():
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
            seconds = records.read_seconds(Path(path).stem, records.digest(record), root)
            digest = record_digest(record, seconds)
            if digest in logged:
                counts["present"] += 1
                continue
            logged_now = log_record(record, root, seconds, digest, Path(path).stem, params)
            if not logged_now:  # the store failed (one warning): the rest is not tracked either
                counts["not tracked"] += len(paths) - sum(counts.values())
                return counts
            counts["logged"] += 1
            logged.add(digest)
    return counts
