"""The results of every protocol in the MLflow store (stage track), shaped for comparison:
one MLflow experiment per protocol (``guided-exploration/<protocol>``) holding one run per
estimator, whose metrics (kappa, its interval's ends, AUC, the authors' kappa, ...) are
logged with the budget as the step, so that MLflow's line charts draw them against the
budget with one line per estimator; and a ``results@<protocol>`` run with the protocol's
artifacts (metrics JSON, summary, figures). Logged once: a digest of the metrics tags
every run, and results already in the store under the same DVC experiment are left alone.

The step is an integer: a budget in seconds rounded to the nearest second (kind budget),
N itself (kind count); a budget that is not a whole number of seconds also logs its exact
value as the metric ``budget`` at that step."""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from pathlib import Path

from guided_exploration.tracking.store import (
    EXPERIMENT,
    _one_line,
    _store_logs_silenced,
    _warn,
    client_for,
    enabled,
    stage_run,
    tracking_uri,
)

DIGEST_TAG = "results.digest"
# The DVC experiment a run belongs to: its name under `dvc exp run`, else WORKSPACE.
DVC_EXPERIMENT_TAG = "dvc.experiment"
WORKSPACE = "workspace"
# "true" on the runs of the estimators params.yaml compares (estimator.names), else "false".
PAPER_TAG = "paper"
PAPER_FILTER = f"tags.{PAPER_TAG} = 'true'"
# A view of each results experiment the UI opens by its key (MLflow's shared views, an
# experiment tag): the paper's estimators, every run drawn, the kappa charts first.
VIEW = "paper"
VIEW_TAG = f"mlflow.sharedViewState.{VIEW}"
VIEW_STATE = {
    "searchFilter": PAPER_FILTER,
    "orderByKey": "attributes.start_time",
    "orderByAsc": False,
    "runsHiddenMode": "SHOW_ALL",
    "chartsSearchFilter": "kappa",
}


def results_experiment(name: str) -> str:
    """The MLflow experiment of a protocol's results: ``guided-exploration/<protocol>``."""
    return f"{EXPERIMENT}/{name}"


def budget_step(budget: str | float) -> int:
    """The MLflow step of a budget (seconds, or N): the nearest integer."""
    return int(round(float(budget)))


def results_digest(name: str, metrics: Mapping) -> str:
    """What identifies a protocol's results in the store: its name, the DVC experiment
    (if any) and the metrics themselves."""
    import hashlib

    text = json.dumps(
        {"protocol": name, "experiment": os.environ.get("DVC_EXP_NAME"), "metrics": metrics}, sort_keys=True
    )
    return hashlib.sha256(text.encode()).hexdigest()


def steps(cells: Mapping) -> dict[int, dict]:
    """{budget: metrics} as {step: metrics} (see the module's note on steps)."""
    out: dict[int, dict] = {}
    for budget, values in cells.items():
        step = budget_step(budget)
        if step in out:
            _warn(f"budgets {budget} and another round to the same step {step}; the later one is logged at it")
        exact = float(budget)
        out[step] = dict(values) if exact == step else {**values, "budget": exact}
    return out


def _present(uri: str, experiment_name: str, digest: str) -> bool:
    client = client_for(uri)
    experiment = client.get_experiment_by_name(experiment_name)
    if experiment is None:
        return False
    found = client.search_runs(
        [experiment.experiment_id], filter_string=f"tags.`{DIGEST_TAG}` = '{digest}'", max_results=1
    )
    return bool(found)


def log_results(
    name: str,
    dataset: str | None,
    metrics: Mapping,
    params: Mapping | None = None,
    tags: Mapping | None = None,
    run_tags: Mapping[str, Mapping] | None = None,
    artifacts: list[str | Path] = (),
    root: str | Path | None = None,
) -> str:
    """The results of protocol ``name``, ``metrics`` = {run: {budget: {metric: value}}}
    (a run per estimator, or per policy · estimator), in the experiment
    :func:`results_experiment`: one run per key of ``metrics``, named after it, with
    ``params``, the tags ``tags`` and ``run_tags[run]`` (default: estimator = the run's
    name) as params and tags, and its cells as metric histories over the budget
    (:func:`steps`); plus a ``results@<name>`` run with ``params`` and ``artifacts``.
    Logged whether or not DVC ran the stages that made them, unless runs with the same
    results (:func:`results_digest`) are already in the store. Returns "logged",
    "present" or "not tracked"."""
    if not enabled():
        return "not tracked"
    digest = results_digest(name, metrics)
    uri = tracking_uri(root)
    experiment = results_experiment(name)
    try:
        with _store_logs_silenced():
            if _present(uri, experiment, digest):
                return "present"
    except Exception as exc:  # noqa: BLE001
        _warn(f"cannot read the store, results of {name} not tracked ({_one_line(exc)}); store {uri}")
        return "not tracked"
    exp_name = os.environ.get("DVC_EXP_NAME")
    shared = {
        **(tags or {}),
        "protocol": name,
        "dataset": dataset,
        DVC_EXPERIMENT_TAG: exp_name or WORKSPACE,
        DIGEST_TAG: digest,
    }
    shared = {k: str(v) for k, v in shared.items() if v is not None}
    with stage_run(
        f"results@{name}",
        params,
        dataset,
        root,
        fixed_name=True,
        experiment=experiment,
        tags={**shared, "results.runs": len(metrics)},
    ) as run:
        run._call("setting the view", "set_experiment_tag", run._experiment_id, VIEW_TAG, json.dumps(VIEW_STATE))
        for path in artifacts:
            run.log_artifact(path)
        # Created last first: the runs table (newest first) lists them in the order given.
        for label in reversed(list(metrics)):
            own = {"estimator": label} if run_tags is None or label not in run_tags else dict(run_tags[label])
            own = {k: str(v) for k, v in own.items()}
            run_name = f"{label} ({exp_name})" if exp_name else label
            described = {k: v for k, v in shared.items() if k not in (DIGEST_TAG, DVC_EXPERIMENT_TAG)}
            run.sibling(
                run_name, {**(params or {}), **described, **own}, tags={**shared, **own}, steps=steps(metrics[label])
            )
        return "logged" if run.active else "not tracked"
