"""Stage policies: the behaviors each trial explores with, per estimator, budget,
predicate and repetition (kind budget: one policy per held-out object within the time
budget; kind count: N distinct behaviors)."""

import argparse

from _common import params, run

from guided_exploration import protocols
from guided_exploration.common.io import write_parquet
from guided_exploration.common.records import Tracked
from guided_exploration.protocols.budget import policies as budget
from guided_exploration.protocols.count import policies as count

STEP = {"budget": budget, "count": count}


def main() -> Tracked:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("protocol")
    protocol = protocols.load(parser.parse_args().protocol, params())
    step = STEP[protocol.kind]
    policies = step.run(protocol, protocols.read_tables(protocol.out / "surrogate"), protocol.jobs)
    write_parquet(policies, protocol.out / "policies.parquet")
    text, metrics = step.describe(policies)
    print(f"{protocol.name}: {len(policies)} policies{text}")
    return Tracked(f"policies@{protocol.name}", protocol.dataset_name, {"n_policies": len(policies), **metrics})


if __name__ == "__main__":
    run(main)
