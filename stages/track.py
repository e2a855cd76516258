"""Stage track: the MLflow store filled from what the pipeline produced. First the stages'
runs, from the tracking record each stage wrote (data/processed/records/<stage>.json, an
output of that stage); then every protocol's results, shaped for comparison: one MLflow
experiment per protocol (`guided-exploration/<protocol>`) with one run per estimator whose
metrics are logged with the budget as the step (seconds for kind budget, N behaviors for
kind count), from reports/<protocol>/metrics.json; exp2's test-time policies
(reports/exp2/adaptive.json) as `guided-exploration/exp2.adaptive`, one run per policy ·
estimator. It always runs (DVC may have skipped the stages that made the records and the
results: their outputs matched the lock), and logs nothing twice: a record already in the
store is left as it is, and so are results already in the store under the same DVC experiment."""

import json
import os
from pathlib import Path

from _common import params, run

from guided_exploration import protocols, tracking
from guided_exploration.common import records
from guided_exploration.method.classifiers import ClassifierSpec


def described(name: str, config: dict) -> dict:
    """The tags (and params) a protocol's runs are grouped and filtered by in the UI."""
    protocol = protocols.protocol_config(name, config)
    return {
        "kind": protocol.get("kind"),
        "fidelity": protocol.get("fidelity") or "paper",
        "classifier": ClassifierSpec.from_params(protocol.get("classifier") or {}).label(),
    }


def main() -> None:
    config = params()
    stage_runs = tracking.log_records(records.present(), config)
    print("stage runs: " + ", ".join(f"{n} {k}" for k, n in stage_runs.items()))
    compared = set((config.get("estimator") or {}).get("names") or [])
    counts = {"logged": 0, "present": 0, "not tracked": 0}
    experiment = f" for experiment {os.environ['DVC_EXP_NAME']}" if os.environ.get("DVC_EXP_NAME") else ""
    for name in config.get("protocol") or {}:
        path = Path("reports") / name / "metrics.json"
        if not path.is_file():
            print(f"{name}: no {path} (run `dvc repro {records.stage_address('report', name)}`)")
            continue
        metrics = json.loads(path.read_text())
        protocol = protocols.protocol_config(name, config)
        figures = sorted((Path("reports") / name / "figures").glob("*.png"))
        outcome = tracking.log_results(
            name,
            protocol.get("dataset"),
            metrics,
            params={
                "protocol": {name: protocol},
                "estimator": config.get("estimator"),
                "embedding": config.get("embedding"),
                "seed": config.get("seed"),
                "profile": config.get("profile"),
            },
            tags=described(name, config),
            run_tags={e: {"estimator": e, tracking.PAPER_TAG: str(e in compared).lower()} for e in metrics},
            artifacts=[path, Path("reports") / name / "summary.md", *figures],
        )
        counts[outcome] += 1
        print(f"{name}: {outcome} ({len(metrics)} runs, one per estimator){experiment}")
    # Beyond the paper (stage beyond): the test-time policies, a run per policy · estimator.
    for name in config.get("beyond") or {}:
        path = Path("reports") / name / "adaptive.json"
        if not path.is_file():
            print(f"{name}: no {path} (run `dvc repro {records.stage_address('beyond', name)}`)")
            continue
        adaptive = json.loads(path.read_text())
        labels = {f"{policy} · {estimator}": (policy, estimator) for policy, by in adaptive.items() for estimator in by}
        outcome = tracking.log_results(
            f"{name}.adaptive",
            protocols.protocol_config(name, config).get("dataset"),
            {label: adaptive[policy][estimator] for label, (policy, estimator) in labels.items()},
            params={
                "beyond": {name: config["beyond"][name]},
                "seed": config.get("seed"),
                "profile": config.get("profile"),
            },
            tags=described(name, config),
            run_tags={
                label: {"policy": policy, "estimator": estimator} for label, (policy, estimator) in labels.items()
            },
            artifacts=[
                path,
                Path("reports") / name / "beyond.md",
                Path("reports/figures") / f"{name}_kappa_vs_seconds.png",
            ],
        )
        counts[outcome] += 1
        print(f"{name}.adaptive: {outcome} ({len(labels)} runs, one per policy · estimator){experiment}")
    print("results runs: " + ", ".join(f"{n} {k}" for k, n in counts.items()))


if __name__ == "__main__":
    run(main)
