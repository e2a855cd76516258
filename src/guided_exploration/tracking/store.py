"""MLflow tracking of the pipeline: one run per stage execution (params, metrics,
artifacts, tags) and nested runs per estimator x budget (or method x N), all in one
SQLite store at the repository root, so that `make ui` compares them side by side.

The store is ``<root>/mlflow.db`` and the artifacts go to ``<root>/mlruns/``, where root
is ``DVC_ROOT`` when DVC runs the stage (a queued or ``--temp`` experiment runs in a
temporary copy, and DVC points ``DVC_ROOT`` back at the repository) and otherwise the
nearest folder above the working directory that holds ``dvc.yaml``. ``MLFLOW_TRACKING_URI``
overrides the store; ``GUIDED_EXPLORATION_TRACKING=0`` turns tracking off.

Tracking is a by-product: any failure of the store (locked, unwritable, corrupt)
becomes one :class:`TrackingWarning` and the stage goes on. It never raises into the
stage and never touches the stage's outputs."""

from __future__ import annotations

import contextlib
import json
import logging
import math
import os
import re
import sqlite3
import subprocess
import time
from collections.abc import Iterator, Mapping
from pathlib import Path

from guided_exploration.common.records import Nested, Tracked, repository_root  # noqa: F401 - names it has had
from guided_exploration.common.records import dvc_stage as running_stage
from guided_exploration.tracking.failures import (  # noqa: F401 - the names tracking.store has always had
    TrackingWarning,
    _one_line,
    _quiet_store_logs,
    _store_logs_silenced,
    _warn,
)

# Telemetry off, for this process and what it starts (`mlflow ui`, whose server also
# turns the UI's own telemetry off when it sees this).
os.environ["MLFLOW_DISABLE_TELEMETRY"] = "true"

SWITCH = "GUIDED_EXPLORATION_TRACKING"
EXPERIMENT = "guided-exploration"
STORE = "mlflow.db"
ARTIFACTS = "mlruns"
# Tags read by MLflow's UI (the git commit column) and ours.
GIT_COMMIT_TAG = "mlflow.source.git.commit"
PARENT_TAG = "mlflow.parentRunId"
# Metric and param names MLflow accepts; anything else (the '+' of ba+lex) becomes '_'.
_NOT_A_NAME = re.compile(r"[^\w.\- :/]")
MAX_PARAM_LENGTH = 6000
# A stage run with more metric keys than this (the report stage: every estimator x budget
# cell flattened) keeps its top-level ones only; its cells are the results experiments'
# runs (stage track), one per estimator, and its artifacts.
MAX_RUN_METRICS = 50
OMITTED_TAG = "metrics.omitted"
# MLflow's limits of one log_batch call.
_BATCH_METRICS, _BATCH_PARAMS = 1000, 100
SQLITE_TIMEOUT = 5.0  # seconds a writer waits for another one (queued experiments in parallel)

logger = logging.getLogger(__name__)


def enabled() -> bool:
    return os.environ.get(SWITCH, "1").strip().lower() not in ("0", "false", "no", "off", "")


def tracking_uri(root: str | Path | None = None) -> str:
    """``sqlite:///<root>/mlflow.db`` (MLflow 3 has no plain file store any more);
    MLFLOW_TRACKING_URI wins when no ``root`` is given."""
    if root is None and os.environ.get("MLFLOW_TRACKING_URI"):
        return os.environ["MLFLOW_TRACKING_URI"]
    root = Path(root).resolve() if root is not None else repository_root()
    return f"sqlite:///{root / STORE}"


def artifact_location(root: str | Path | None = None) -> str:
    root = Path(root).resolve() if root is not None else repository_root()
    return (root / ARTIFACTS).as_uri()


def flatten(tree: Mapping, separator: str = ".") -> dict:
    """{"a": {"b": 1}} -> {"a.b": 1}; keys made valid MLflow names."""
    out: dict = {}

    def walk(node: Mapping, prefix: str) -> None:
        for key, value in node.items():
            name = f"{prefix}{separator}{key}" if prefix else str(key)
            if isinstance(value, Mapping) and value:
                walk(value, name)
            else:
                out[_NOT_A_NAME.sub("_", name)] = value

    walk(tree, "")
    return out


def param_values(params: Mapping) -> dict[str, str]:
    """Flattened params as MLflow strings: lists and null as JSON, cut to the length
    MLflow takes."""
    return {
        key: (value if isinstance(value, str) else json.dumps(value))[:MAX_PARAM_LENGTH]
        for key, value in flatten(params).items()
    }


def metric_values(metrics: Mapping) -> dict[str, float]:
    """Flattened metrics ('/' between levels), numbers only (bools as 0/1)."""
    return {
        key: float(value)
        for key, value in flatten(metrics, "/").items()
        if isinstance(value, (int, float)) and not math.isinf(value)
    }


def git_commit(root: Path) -> str | None:
    """The experiment's baseline commit under `dvc exp run`, else HEAD of ``root``."""
    if os.environ.get("DVC_EXP_BASELINE_REV"):
        return os.environ["DVC_EXP_BASELINE_REV"]
    try:
        result = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return (result.stdout.strip() or None) if result.returncode == 0 else None


class StageRun:
    """The open run of one stage execution. Every method logs or does nothing: after
    the first failure of the store it warns once and the rest of the run is skipped."""

    def __init__(
        self,
        client=None,
        run_id: str | None = None,
        experiment_id: str | None = None,
        uri: str = "",
        tags: Mapping | None = None,
    ):
        self._client, self.run_id, self._experiment_id, self.uri = client, run_id, experiment_id, uri
        self._tags = dict(tags or {})  # the stage's tags, given to its children too

    @property
    def active(self) -> bool:
        return self._client is not None and self.run_id is not None

    def _call(self, what: str, method: str, *args, **kwargs):
        """``client.<method>(*args, **kwargs)``, or None once the store has failed."""
        if not self.active:
            return None
        try:
            with _store_logs_silenced():
                return getattr(self._client, method)(*args, **kwargs)
        except Exception as exc:  # noqa: BLE001 - whatever the store does, the stage goes on
            _warn(f"{what} failed, the rest of this run is not tracked ({_one_line(exc)}); store {self.uri}")
            with contextlib.suppress(Exception):
                self._client.set_terminated(self.run_id, "FAILED")
            self._client = None
            return None

    def _batch(
        self,
        run_id: str,
        params: Mapping | None = None,
        metrics: Mapping | None = None,
        tags: Mapping | None = None,
        steps: Mapping[int, Mapping] | None = None,
    ) -> None:
        """Params, tags and ``metrics`` (at step 0) of a run, and ``steps``: {step: metrics}
        logged as each metric's history, in as many calls as MLflow's batch limits ask."""
        from mlflow.entities import Metric, Param, RunTag

        now = int(time.time() * 1000)
        history = [(0, metrics or {}), *(steps or {}).items()]
        points = [Metric(k, v, now, int(step)) for step, values in history for k, v in metric_values(values).items()]
        params_ = [Param(k, v) for k, v in param_values(params or {}).items()]
        tags_ = [RunTag(k, str(v)) for k, v in (tags or {}).items() if v is not None]
        first = True
        while first or points or params_:
            batch = {"params": params_[:_BATCH_PARAMS], "metrics": points[:_BATCH_METRICS], "tags": tags_}
            params_, points, tags_, first = params_[_BATCH_PARAMS:], points[_BATCH_METRICS:], [], False
            if any(batch.values()):
                self._call("logging", "log_batch", run_id, **batch)

    def log_metrics(self, metrics: Mapping) -> None:
        self._batch(self.run_id, metrics=metrics)

    def log_artifact(self, path: str | Path) -> None:
        """A file or a whole folder, kept at its place under the working directory
        (reports/exp2/metrics.json stays reports/exp2/metrics.json); a path that does not
        exist is skipped with a log line."""
        path = Path(path)
        if not path.exists():
            logger.info("tracking: no artifact %s (not written by this run)", path)
            return
        method = "log_artifacts" if path.is_dir() else "log_artifact"
        self._call(f"logging artifact {path}", method, self.run_id, str(path), _artifact_path(path))

    def nested(self, name: str, params: Mapping, metrics: Mapping) -> str | None:
        """A child run, listed under this one in the UI, with ``params`` also set as
        tags; returns its id."""
        return self.sibling(name, params, metrics, {PARENT_TAG: self.run_id, **{k: str(v) for k, v in params.items()}})

    def sibling(
        self,
        name: str,
        params: Mapping,
        metrics: Mapping | None = None,
        tags: Mapping | None = None,
        steps: Mapping[int, Mapping] | None = None,
    ) -> str | None:
        """Another run in this run's experiment, with this run's tags and ``tags``,
        ``params``, ``metrics`` and metric histories ``steps`` ({step: metrics}); returns its id."""
        tags = {**self._tags, **{k: str(v) for k, v in (tags or {}).items() if v is not None}}
        run = self._call(f"starting run {name!r}", "create_run", self._experiment_id, tags=tags, run_name=name)
        if run is None:
            return None
        self._batch(run.info.run_id, params=params, metrics=metrics, steps=steps)
        self._call(f"ending run {name!r}", "set_terminated", run.info.run_id, "FINISHED")
        return run.info.run_id if self.active else None


def _artifact_path(path: Path) -> str | None:
    try:
        relative = path.resolve().relative_to(Path.cwd().resolve())
    except ValueError:
        relative = Path(path.name)
    folder = relative if path.is_dir() else relative.parent
    return None if folder == Path(".") else folder.as_posix()


def _check_sqlite(uri: str) -> None:
    """Open the store and take its write lock, waiting as long as SQLite does by default:
    on a store that cannot be written (or stays locked) MLflow itself would retry for
    minutes before giving up."""
    if not uri.startswith("sqlite:///"):
        return
    path = Path(uri.removeprefix("sqlite:///"))
    path.parent.mkdir(parents=True, exist_ok=True)
    connection = sqlite3.connect(path, timeout=SQLITE_TIMEOUT)
    try:
        connection.execute("BEGIN IMMEDIATE")
        connection.rollback()
    finally:
        connection.close()


def _experiment(client, name: str, root: Path):
    experiment = client.get_experiment_by_name(name)
    if experiment is None:
        try:
            client.create_experiment(name, artifact_location=artifact_location(root))
        except Exception:
            if client.get_experiment_by_name(name) is None:  # else another process created it first
                raise
        experiment = client.get_experiment_by_name(name)
    return experiment


# What :func:`reusing` shares, by store: {uri: {"client": ..., "experiments": {name: ...}, "commit": ...}},
# each filled when first needed.
_SHARED: dict[str, dict] = {}


@contextlib.contextmanager
def reusing(uri: str) -> Iterator[None]:
    """Inside it, the runs opened on ``uri`` share one client: the store is checked
    (:func:`_check_sqlite`), each experiment looked up and the git commit read once, not
    at each run (the track stage logs dozens, each a few queries fewer)."""
    if uri in _SHARED:  # already shared by an outer one
        yield
        return
    _SHARED[uri] = {}
    try:
        yield
    finally:
        del _SHARED[uri]


def client_for(uri: str):
    """An MlflowClient of ``uri`` whose store is writable (:func:`_check_sqlite`); inside
    :func:`reusing`, the one it shares."""
    shared = _SHARED.get(uri, {})
    if "client" in shared:
        return shared["client"]
    _check_sqlite(uri)
    from mlflow import MlflowClient

    _quiet_store_logs()
    client = MlflowClient(tracking_uri=uri)
    if uri in _SHARED:
        shared["client"] = client
    return client


def _open(
    stage: str,
    dataset: str | None,
    uri: str,
    root: Path,
    fixed_name: bool = False,
    experiment_name: str = EXPERIMENT,
    context: Mapping | None = None,
) -> StageRun:
    client = client_for(uri)
    shared = _SHARED.get(uri, {})  # outside reusing(), this run's own
    experiments = shared.setdefault("experiments", {})
    if experiment_name not in experiments:
        experiments[experiment_name] = _experiment(client, experiment_name, root)
    experiment = experiments[experiment_name]
    if context is None:  # this process's own DVC context
        dvc_stage, exp_name = running_stage(), os.environ.get("DVC_EXP_NAME")
    else:  # the one a stage ran in (its seconds): the stage, its DVC experiment, its baseline commit
        dvc_stage, exp_name = context.get("stage"), context.get("exp_name")
    commit = (context or {}).get("baseline_rev")
    if not commit:
        if "commit" not in shared:
            shared["commit"] = git_commit(root)
        commit = shared["commit"]
    run_name = stage if fixed_name else dvc_stage or (f"{stage}@{dataset}" if dataset else stage)
    if exp_name:
        run_name = f"{run_name} ({exp_name})"
    tags = {
        "stage": stage,
        "dataset": dataset,
        "dvc.stage": dvc_stage,
        "dvc.exp_name": exp_name,
        GIT_COMMIT_TAG: commit,
        **((context or {}).get("tags") or {}),
    }
    tags = {k: str(v) for k, v in tags.items() if v is not None}
    run = client.create_run(experiment.experiment_id, run_name=run_name, tags=tags)
    return StageRun(client, run.info.run_id, experiment.experiment_id, uri, tags)


@contextlib.contextmanager
def stage_run(
    stage: str,
    params: Mapping | None = None,
    dataset: str | None = None,
    root: str | Path | None = None,
    fixed_name: bool = False,
    experiment: str = EXPERIMENT,
    context: Mapping | None = None,
    metrics: Mapping | None = None,
    tags: Mapping | None = None,
) -> Iterator[StageRun]:
    """An MLflow run for one execution of ``stage`` in the MLflow experiment ``experiment``
    (the stage runs' own by default), with ``params`` flattened, ``metrics`` and ``tags``
    (logged in one batch); the body's own exceptions pass through (the run is then marked
    FAILED). The run is named after the DVC stage running it, unless ``fixed_name`` (then
    ``stage``), plus the DVC experiment's name; ``context`` ({stage, exp_name, baseline_rev,
    tags}) names the DVC context of another process (a stage's record) in place of this one's."""
    if not enabled():
        yield StageRun()
        return
    root_path = Path(root).resolve() if root is not None else repository_root()
    uri = tracking_uri(root)
    try:
        with _store_logs_silenced():
            run = _open(stage, dataset, uri, root_path, fixed_name, experiment, context)
    except Exception as exc:  # noqa: BLE001
        _warn(f"cannot open the store, this run is not tracked ({_one_line(exc)}); store {uri}")
        run = StageRun(uri=uri)
    if params or metrics or tags:
        run._batch(run.run_id, params=params, metrics=metrics, tags=tags)
    try:
        yield run
    except BaseException:
        run._call("ending the run", "set_terminated", run.run_id, "FAILED")
        raise
    run._call("ending the run", "set_terminated", run.run_id, "FINISHED")


def log(
    record: Tracked, params: Mapping | None = None, root: str | Path | None = None, context: Mapping | None = None
) -> str | None:
    """Log a stage's :class:`Tracked` record as one run with its children; returns the
    run id (None when not tracked). A record with more than :data:`MAX_RUN_METRICS` metric
    keys logs its top-level ones only, and how many it left out as the tag ``metrics.omitted``.
    ``context``: the DVC context the stage ran in (see :func:`stage_run`), when another process logs it."""
    metrics = metric_values(record.metrics)
    omitted = 0
    if len(metrics) > MAX_RUN_METRICS:
        kept = {k: v for k, v in metrics.items() if "/" not in k}
        metrics, omitted = kept, len(metrics) - len(kept)
    given = record.params if record.params is not None else params
    tags = None
    if omitted:
        tags = {OMITTED_TAG: f"{omitted} (see the artifacts, and the results experiments of stage track)"}
    with stage_run(record.stage, given, record.dataset, root, context=context, metrics=metrics, tags=tags) as run:
        for path in record.artifacts:
            run.log_artifact(path)
        for child in record.nested:
            run.nested(*child)
        return run.run_id if run.active else None
