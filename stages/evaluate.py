"""Stage evaluate: the Exp 2 protocol over every sampled policy; decisions and the
per-repetition scores (Cohen's kappa, the authors' formula, accuracy, F1) as Parquet."""

from pathlib import Path

import pandas as pd
from _common import params, run

from guided_exploration import datasets, exp2
from guided_exploration.classifiers import ClassifierSpec
from guided_exploration.io import atomic_dir, write_parquet


def main() -> None:
    config = params()
    protocol = config["protocol"]["exp2"]
    setup = exp2.Setup.of(datasets.load(Path("data/processed") / protocol["dataset"]), protocol["predicates"])
    policies = pd.read_parquet("data/processed/exp2/policies.parquet")
    decided = exp2.evaluate(setup, policies, ClassifierSpec.from_params(config["classifier"]), exp2.n_jobs())
    scores = exp2.scores(decided)
    with atomic_dir(Path("data/processed/exp2/results")) as out:
        write_parquet(decided, out / "decisions.parquet")
        write_parquet(scores, out / "scores.parquet")
        write_parquet(exp2.per_predicate(scores), out / "per_predicate.parquet")
    print(f"{len(decided)} decisions, {len(scores)} (estimator, budget, predicate, repetition) scores")


if __name__ == "__main__":
    run(main)
