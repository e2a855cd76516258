"""MLflow tracking of the pipeline: :mod:`.store` (one run per stage execution, the store's
place and its failures turned into warnings), :mod:`.results` (every protocol's results,
logged once) and :mod:`.ui` (the page and command of `make ui`)."""

from guided_exploration.tracking.results import DIGEST_TAG, log_results, results_digest
from guided_exploration.tracking.store import (
    ARTIFACTS,
    EXPERIMENT,
    GIT_COMMIT_TAG,
    PARENT_TAG,
    STORE,
    SWITCH,
    Nested,
    StageRun,
    Tracked,
    TrackingWarning,
    enabled,
    flatten,
    log,
    metric_values,
    param_values,
    stage_run,
    tracking_uri,
)
from guided_exploration.tracking.ui import experiment_id, runs_page, ui_command

__all__ = [
    "ARTIFACTS",
    "DIGEST_TAG",
    "EXPERIMENT",
    "GIT_COMMIT_TAG",
    "PARENT_TAG",
    "STORE",
    "SWITCH",
    "Nested",
    "StageRun",
    "Tracked",
    "TrackingWarning",
    "enabled",
    "experiment_id",
    "flatten",
    "log",
    "log_results",
    "metric_values",
    "param_values",
    "results_digest",
    "runs_page",
    "stage_run",
    "tracking_uri",
    "ui_command",
]
