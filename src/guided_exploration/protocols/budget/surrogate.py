"""Stage surrogate of the budget kind: per estimator and test predicate, the surrogate
context weights, behavior weights and values (method.surrogate.values), on the fixed split
or on each seeded one."""

from __future__ import annotations

import pandas as pd

from guided_exploration.method.surrogate.values import surrogate_values


def run(protocol, tables: dict[str, pd.DataFrame]) -> dict[str, pd.DataFrame]:
    """``context_weights`` and ``behavior_values`` from the contexts stage's ``tables``."""
    e = protocol.estimator
    similarity, behavior_similarity = protocol.similarity(), protocol.behavior_similarity()

    def step(setup, variants, seed, tables):
        context_weights, values = surrogate_values(
            setup,
            tables["reliability"],
            similarity,
            protocol.estimators,
            e["k"],
            e["epsilon"],
            e["value"],
            protocol.config["repetitions"],
            seed,
            tables.get("heldout"),
            behavior_similarity,
        )
        return {"context_weights": context_weights, "behavior_values": values}

    return protocol.each_split(step, tables)
