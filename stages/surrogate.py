"""Stage surrogate: per estimator and test predicate, the surrogate context weights
w_{q,c} (Eq. 3, 5, 6), behavior weights w_{q,b} and behavior values v(b) (Eq. 4)."""

from pathlib import Path

import pandas as pd
from _common import params, run

from guided_exploration import datasets, exp2
from guided_exploration.io import atomic_dir, write_parquet
from guided_exploration.similarity import read_similarity


def main() -> None:
    config = params()
    protocol, estimator = config["protocol"]["exp2"], config["estimator"]
    exp2.check_estimators(estimator["names"], estimator["k"], estimator["epsilon"], estimator["value"])
    name = protocol["dataset"]
    setup = exp2.Setup.of(datasets.load(Path("data/processed") / name), protocol["predicates"])
    contexts, behaviors = exp2.surrogate_values(
        setup,
        pd.read_parquet("data/processed/exp2/reliability.parquet"),
        read_similarity(Path("data/processed/embedding") / name / "similarity.parquet"),
        estimator["names"],
        estimator["k"],
        estimator["epsilon"],
        estimator["value"],
        protocol["repetitions"],
        config["seed"],
    )
    with atomic_dir(Path("data/processed/exp2/surrogate")) as out:
        write_parquet(contexts, out / "context_weights.parquet")
        write_parquet(behaviors, out / "behavior_values.parquet")
    fallbacks = behaviors.groupby("estimator")["fallback"].any()
    lex = behaviors[behaviors["estimator"].isin(["lex", "ba+lex"])].drop_duplicates(["estimator", "predicate"])
    print(f"{len(setup.test)} test predicates x {len(estimator['names'])} estimators; "
          f"lexical fallbacks to uniform: {int(lex['fallback'].sum())} ({', '.join(fallbacks[fallbacks].index) or 'none'})")


if __name__ == "__main__":
    run(main)
