"""Stage evaluate: every trial's decisions on its held-out objects, and the per-trial
and per-predicate scores (Cohen's kappa, the authors' formula, accuracy, F1)."""

import argparse

from _common import params, run

from guided_exploration import protocols
from guided_exploration.common.io import atomic_dir, write_parquet
from guided_exploration.tracking import Tracked


def main() -> Tracked:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("protocol")
    protocol = protocols.load(parser.parse_args().protocol, params())
    tables = protocols.read_tables(protocol.out / "contexts")
    results = protocol.evaluate_tables(tables, protocol.read_policies(protocol.out / "policies.parquet"), protocol.jobs)
    decided = results["decisions"]
    scores = protocol.scores(decided)
    with atomic_dir(protocol.out / "results") as out:
        for name, table in (results | protocol.side_tables(results)).items():
            write_parquet(table, out / f"{name}.parquet")
        write_parquet(scores, out / "scores.parquet")
        write_parquet(protocol.per_predicate(scores), out / "per_predicate.parquet")
    print(f"{protocol.name}: {len(decided)} decisions in {len(scores)} trials")
    return Tracked(f"evaluate@{protocol.name}", protocol.dataset_name, {"n_decisions": len(decided), "n_trials": len(scores)})


if __name__ == "__main__":
    run(main)
