"""Stage report: reports/<experiment>/metrics.json (a DVC metric), summary.json, the CSV
series for DVC plots, the figures and a markdown summary, from the per-predicate scores."""

import argparse
from pathlib import Path

import pandas as pd
from _common import params, run

from guided_exploration import experiments
from guided_exploration.tracking import Tracked
from guided_exploration.io import atomic_file, write_json, write_text


def main() -> Tracked:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("experiment")
    experiment = experiments.load(parser.parse_args().experiment, params())
    metrics, extra, summary = experiment.report(pd.read_parquet(experiment.out / "results" / "per_predicate.parquet"))
    write_json(metrics, experiment.reports / "metrics.json")
    write_json({k: v for k, v in extra.items() if isinstance(v, dict | list)}, experiment.reports / "summary.json")
    with atomic_file(experiment.reports / "series.csv") as handle:
        extra["series"].to_csv(handle, index=False)
    write_text(summary, experiment.reports / "summary.md")
    print(summary)
    figures = sorted(experiment.figures.glob("*.png"))
    return Tracked(
        f"report@{experiment.name}",
        experiment.dataset_name,
        metrics,
        [experiment.reports / "metrics.json", experiment.reports / "summary.md", *figures],
    )


if __name__ == "__main__":
    run(main)
