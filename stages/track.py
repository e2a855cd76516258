"""Stage track: every protocol's results in the MLflow store, one `results@<protocol>`
run with a nested run per estimator x budget (seconds for kind budget, N behaviors for
kind count), from reports/<protocol>/metrics.json. It always runs (DVC may have skipped
the stages that made the results: their outputs matched the lock), and logs nothing
twice: results already in the store under the same experiment are left as they are."""

import json
import os
from pathlib import Path

from _common import params, run

from guided_exploration import protocols, tracking


def main() -> None:
    config = params()
    counts = {"logged": 0, "present": 0, "not tracked": 0}
    for name in config["protocol"]:
        path = Path("reports") / name / "metrics.json"
        if not path.is_file():
            print(f"{name}: no {path} (run `dvc repro report@{name}`)")
            continue
        metrics = json.loads(path.read_text())
        protocol = protocols.protocol_config(name, config)
        figures = sorted((Path("reports") / name / "figures").glob("*.png"))
        outcome = tracking.log_results(
            name,
            protocol.get("dataset"),
            metrics,
            ("estimator", "budget"),
            protocols.kind_of(name, config).cell_label(),
            params={
                "protocol": {name: protocol},
                "estimator": config.get("estimator"),
                "embedding": config.get("embedding"),
                "seed": config.get("seed"),
                "profile": config.get("profile"),
            },
            artifacts=[path, Path("reports") / name / "summary.md", *figures],
        )
        counts[outcome] += 1
        cells = sum(len(v) for v in metrics.values())
        print(
            f"{name}: {outcome} ({cells} nested "
            f"runs){' for experiment ' + os.environ['DVC_EXP_NAME'] if os.environ.get('DVC_EXP_NAME') else ''}"
        )
    # Beyond the paper (stage beyond): the test-time policies as `results@<protocol>.adaptive`,
    # a nested run per policy · estimator x budget.
    for name in config.get("beyond") or {}:
        path = Path("reports") / name / "adaptive.json"
        if not path.is_file():
            print(f"{name}: no {path} (run `dvc repro beyond@{name}`)")
            continue
        adaptive = json.loads(path.read_text())
        metrics = {
            f"{policy} · {estimator}": cells for policy, by in adaptive.items() for estimator, cells in by.items()
        }
        outcome = tracking.log_results(
            f"{name}.adaptive",
            protocols.protocol_config(name, config).get("dataset"),
            metrics,
            ("estimator", "budget"),
            protocols.kind_of(name, config).cell_label(),
            params={
                "beyond": {name: config["beyond"][name]},
                "seed": config.get("seed"),
                "profile": config.get("profile"),
            },
            artifacts=[
                path,
                Path("reports") / name / "beyond.md",
                Path("reports/figures") / f"{name}_kappa_vs_seconds.png",
            ],
        )
        counts[outcome] += 1
        print(f"{name}.adaptive: {outcome} ({sum(len(v) for v in metrics.values())} nested runs)")
    print("results runs: " + ", ".join(f"{n} {k}" for k, n in counts.items()))


if __name__ == "__main__":
    run(main)
