"""The MLflow UI on the store (`make ui`): the experiment's id, the page of its runs and
the command that serves it."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from guided_exploration.tracking.store import EXPERIMENT, _quiet_store_logs, tracking_uri


def experiment_id(uri: str | None = None) -> str | None:
    """The id of the pipeline's experiment in the store, None when nothing is tracked yet."""
    uri = uri or tracking_uri()
    if uri.startswith("sqlite:///") and not Path(uri.removeprefix("sqlite:///")).is_file():
        return None
    try:
        from mlflow import MlflowClient

        _quiet_store_logs()
        experiment = MlflowClient(tracking_uri=uri).get_experiment_by_name(EXPERIMENT)
    except Exception:  # noqa: BLE001 - only a link to print
        return None
    return experiment.experiment_id if experiment else None


def runs_page(experiment_id: str) -> str:
    """The UI's page of an experiment's runs: MLflow 3 opens on its GenAI (traces) pages
    unless told the workflow is model training."""
    return f"#/experiments/{experiment_id}/runs?workflowType=machine_learning"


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
