"""Stage policies: one exploration policy per (estimator, budget, test predicate,
repetition, held-out object), sampled as METHOD.md describes."""

from pathlib import Path

import pandas as pd
from _common import params, run

from guided_exploration import datasets, exp2
from guided_exploration.io import write_parquet


def main() -> None:
    config = params()
    protocol = config["protocol"]["exp2"]
    exp2.check_protocol(protocol["budgets"], protocol["repetitions"], protocol["n_walks"])
    setup = exp2.Setup.of(datasets.load(Path("data/processed") / protocol["dataset"]), protocol["predicates"])
    values = pd.read_parquet("data/processed/exp2/surrogate/behavior_values.parquet")
    policies = exp2.sample_policies(
        setup, values, protocol["budgets"], protocol["repetitions"], protocol["n_walks"], config["seed"], exp2.n_jobs()
    )
    write_parquet(policies, Path("data/processed/exp2/policies.parquet"))
    empty = policies.groupby("budget")["seconds"].apply(lambda s: int((s == 0).sum()))
    print(f"{len(policies)} policies; mean seconds used per budget: "
          + ", ".join(f"{b:g}: {s:.1f}" for b, s in policies.groupby("budget")["seconds"].mean().items())
          + f"; empty policies: {dict(empty)}")


if __name__ == "__main__":
    run(main)
