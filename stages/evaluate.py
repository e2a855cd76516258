"""Stage evaluate: every trial's decisions on its held-out objects, and the per-trial
and per-predicate scores (Cohen's kappa, the authors' formula, accuracy, F1)."""

import argparse

import pandas as pd
from _common import params, run

from guided_exploration import experiments
from guided_exploration.tracking import Tracked
from guided_exploration.io import atomic_dir, write_parquet


def main() -> Tracked:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("experiment")
    experiment = experiments.load(parser.parse_args().experiment, params())
    tables = experiments.read_tables(experiment.out / "contexts")
    decided = experiment.evaluate(tables, pd.read_parquet(experiment.out / "policies.parquet"), experiment.jobs)
    scores = experiment.scores(decided)
    with atomic_dir(experiment.out / "results") as out:
        write_parquet(decided, out / "decisions.parquet")
        write_parquet(scores, out / "scores.parquet")
        write_parquet(experiment.per_predicate(scores), out / "per_predicate.parquet")
    print(f"{experiment.name}: {len(decided)} decisions in {len(scores)} trials")
    return Tracked(f"evaluate@{experiment.name}", experiment.dataset_name, {"n_decisions": len(decided), "n_trials": len(scores)})


if __name__ == "__main__":
    run(main)
