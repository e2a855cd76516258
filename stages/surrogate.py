"""Stage surrogate: per method and novel predicate, the surrogate context weights
w_{q,c} (Eq. 3, 5, 6), behavior weights w_{q,b} and behavior values v(b) (Eq. 4)."""

import argparse

from _common import params, run

from guided_exploration import experiments
from guided_exploration.tracking import Tracked
from guided_exploration.exp2 import check_estimators
from guided_exploration.io import atomic_dir, write_parquet


def main() -> Tracked:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("experiment")
    config = params()
    e = config["estimator"]
    check_estimators(e["names"], e["k"], e["epsilon"], e["value"])
    experiment = experiments.load(parser.parse_args().experiment, config)
    tables = experiment.surrogate(experiments.read_tables(experiment.out / "contexts"))
    with atomic_dir(experiment.out / "surrogate") as out:
        for name, table in tables.items():
            write_parquet(table, out / f"{name}.parquet")
    values = tables["behavior_values"]
    method = "estimator" if "estimator" in values else "method"
    per_method = values.drop_duplicates([method, "predicate"])
    fallbacks = int(per_method["fallback"].sum()) if "fallback" in per_method else 0
    print(f"{experiment.name}: {values['predicate'].nunique()} predicates x {values[method].nunique()} {method}s; "
          f"lexical fallbacks to uniform weights: {fallbacks}")
    return Tracked(f"surrogate@{experiment.name}", experiment.dataset_name, {"lexical_fallbacks": fallbacks})

if __name__ == "__main__":
    run(main)
