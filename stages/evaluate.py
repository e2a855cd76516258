"""Stage evaluate: every trial's decisions on its held-out objects, and the per-trial
and per-predicate scores (Cohen's kappa, the authors' formula, accuracy, F1)."""

import argparse

from _common import params, run

from guided_exploration import protocols
from guided_exploration.common.io import atomic_dir, write_parquet
from guided_exploration.common.records import Tracked
from guided_exploration.protocols.budget import evaluate as budget
from guided_exploration.protocols.count import evaluate as count

STEP = {"budget": budget, "count": count}


def main() -> Tracked:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("protocol")
    protocol = protocols.load(parser.parse_args().protocol, params())
    tables = protocols.read_tables(protocol.out / "contexts")
    results = STEP[protocol.kind].run(
        protocol, tables, protocol.read_policies(protocol.out / "policies.parquet"), protocol.jobs
    )
    with atomic_dir(protocol.out / "results") as out:
        for name, table in results.items():
            write_parquet(table, out / f"{name}.parquet")
    n_decisions, n_trials = len(results["decisions"]), len(results["scores"])
    print(f"{protocol.name}: {n_decisions} decisions in {n_trials} trials")
    return Tracked(
        f"evaluate@{protocol.name}", protocol.dataset_name, {"n_decisions": n_decisions, "n_trials": n_trials}
    )


if __name__ == "__main__":
    run(main)
