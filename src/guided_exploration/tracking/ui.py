"""The MLflow UI on the store (`make ui`): the experiments' ids, the pages it opens on (the
list of experiments, one per protocol; an experiment's runs; the chart view comparing
the paper's estimators) and the command that serves it."""

from __future__ import annotations

import os
import sys
import urllib.parse
from pathlib import Path

from guided_exploration.tracking.results import PAPER_FILTER, VIEW
from guided_exploration.tracking.store import EXPERIMENT, _quiet_store_logs, tracking_uri


def experiment_id(uri: str | None = None, name: str = EXPERIMENT) -> str | None:
    """The id of the experiment ``name`` in the store (default: the stage runs'), None when
    it is not tracked yet."""
    uri = uri or tracking_uri()
    if uri.startswith("sqlite:///") and not Path(uri.removeprefix("sqlite:///")).is_file():
        return None
    try:
        from mlflow import MlflowClient

        _quiet_store_logs()
        experiment = MlflowClient(tracking_uri=uri).get_experiment_by_name(name)
    except Exception:  # noqa: BLE001 - only a link to print
        return None
    return experiment.experiment_id if experiment else None


def runs_page(experiment_id: str) -> str:
    """The UI's page of an experiment's runs: MLflow 3 opens on its GenAI (traces) pages
    unless told the workflow is model training."""
    return f"#/experiments/{experiment_id}/runs?workflowType=machine_learning"


EXPERIMENTS_PAGE = "#/experiments"  # the list of experiments: the stage runs' and one per protocol


def view_page(experiment_id: str) -> str:
    """A results experiment's chart view as the track stage saved it (``results.VIEW_STATE``):
    the paper's estimators, one line per run against the budget, the kappa charts first."""
    return f"{runs_page(experiment_id)}&compareRunsMode=CHART&viewStateShareKey={VIEW}"


def chart_page(experiment_id: str, search_filter: str | None = PAPER_FILTER) -> str:
    """The chart view of an experiment's runs (one line per run of each metric against the
    step, the budget), on the runs ``search_filter`` selects (default: the paper's
    estimators, whatever their DVC experiment; their summary run ``results@<protocol>`` left out)."""
    query = {"compareRunsMode": "CHART", "orderByKey": "attributes.start_time", "orderByAsc": "false"}
    if search_filter:
        query["searchFilter"] = search_filter
    return f"{runs_page(experiment_id)}&{urllib.parse.urlencode(query, quote_via=urllib.parse.quote)}"


def ui_command(uri: str | None = None, port: int = 5000) -> tuple[list[str], dict[str, str]]:
    """The `mlflow ui` command line on 127.0.0.1 for the store, and its environment: one
    worker and no job runner (this UI only browses runs; each extra process re-imports
    MLflow, which takes seconds)."""
    mlflow = Path(sys.executable).with_name("mlflow")
    command = [
        str(mlflow) if mlflow.is_file() else "mlflow",
        "ui",
        "--backend-store-uri",
        uri or tracking_uri(),
        "--host",
        "127.0.0.1",
        "--port",
        str(port),
        "--workers",
        "1",
    ]
    env = {**os.environ, "MLFLOW_DISABLE_TELEMETRY": "true", "MLFLOW_SERVER_ENABLE_JOB_EXECUTION": "false"}
    return command, env
