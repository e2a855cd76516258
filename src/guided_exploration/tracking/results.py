"""The results of every protocol in the MLflow store (stage track): one parent run per
protocol with a nested run per estimator x budget, logged once: a digest of the metrics
tags the parent, and results already in the store under the same experiment are left alone."""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from pathlib import Path

from guided_exploration.tracking.store import (
    EXPERIMENT,
    Nested,
    Tracked,
    _check_sqlite,
    _one_line,
    _quiet_store_logs,
    _store_logs_silenced,
    _warn,
    enabled,
    stage_run,
    tracking_uri,
)

DIGEST_TAG = "results.digest"


def results_digest(name: str, metrics: Mapping) -> str:
    """What identifies a protocol's results in the store: its name, the DVC experiment
    (if any) and the metrics themselves."""
    import hashlib

    text = json.dumps(
        {"protocol": name, "experiment": os.environ.get("DVC_EXP_NAME"), "metrics": metrics}, sort_keys=True
    )
    return hashlib.sha256(text.encode()).hexdigest()


def log_results(
    name: str,
    dataset: str | None,
    metrics: Mapping,
    keys: tuple[str, ...],
    label: str,
    params: Mapping | None = None,
    artifacts: list[str | Path] = (),
    root: str | Path | None = None,
) -> str:
    """One ``results@<protocol>`` run with a nested run per cell of ``metrics`` (estimator
    x budget, method x N), whether or not DVC ran the stages that made them: logged
    unless a run with the same results (:func:`results_digest`) is already in the store.
    Returns "logged", "present" or "not tracked"."""
    if not enabled():
        return "not tracked"
    digest = results_digest(name, metrics)
    uri = tracking_uri(root)
    try:
        with _store_logs_silenced():
            _check_sqlite(uri)
            from mlflow import MlflowClient

            _quiet_store_logs()
            experiment = MlflowClient(tracking_uri=uri).get_experiment_by_name(EXPERIMENT)
            if experiment is not None:
                found = MlflowClient(tracking_uri=uri).search_runs(
                    [experiment.experiment_id], filter_string=f"tags.`{DIGEST_TAG}` = '{digest}'", max_results=1
                )
                if found:
                    return "present"
    except Exception as exc:  # noqa: BLE001
        _warn(f"cannot read the store, results of {name} not tracked ({_one_line(exc)}); store {uri}")
        return "not tracked"
    record = Tracked(f"results@{name}", None, dict(metrics), list(artifacts), Nested.grid(metrics, keys, label), params)
    with stage_run(record.stage, record.params, None, root, fixed_name=True) as run:
        run.set_tags({DIGEST_TAG: digest, "protocol": name, "dataset": dataset})
        run.log_metrics(record.metrics)
        for path in record.artifacts:
            run.log_artifact(path)
        for child in record.nested:
            run.nested(*child)
        return "logged" if run.active else "not tracked"
