"""Stage policies: the behaviors each trial explores with (Exp 2: one policy per
estimator, budget, predicate, repetition and held-out object; Exp 1: N distinct
behaviors per method, run, predicate and N)."""

import argparse

from _common import params, run

from guided_exploration import experiments
from guided_exploration.tracking import Tracked
from guided_exploration.exp2 import check_protocol
from guided_exploration.io import write_parquet


def main() -> Tracked:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("experiment")
    config = params()
    name = parser.parse_args().experiment
    if config["protocol"].get(name, {}).get("kind") == "budget":
        p = config["protocol"][name]
        check_protocol(p["budgets"], p["repetitions"], p["n_walks"])
    experiment = experiments.load(name, config)
    policies = experiment.policies(experiments.read_tables(experiment.out / "surrogate"), experiment.jobs)
    write_parquet(policies, experiment.out / "policies.parquet")
    print(f"{experiment.name}: {len(policies)} policies")
    record = Tracked(f"policies@{experiment.name}", experiment.dataset_name, {"n_policies": len(policies)})
    if "seconds" in policies:
        empty = policies.groupby("budget")["seconds"].apply(lambda s: int((s == 0).sum()))
        used = policies.groupby("budget")["seconds"].mean()
        print("  mean seconds used: " + ", ".join(f"{b:g} s budget: {s:.1f}" for b, s in used.items())
              + "; empty policies (budget below every behavior): " + ", ".join(f"{b:g}: {n}" for b, n in empty.items()))
        record.metrics["empty_policies"] = {f"{b:g}": int(n) for b, n in empty.items()}
    return record


if __name__ == "__main__":
    run(main)
