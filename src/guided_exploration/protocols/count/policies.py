"""Stage policies of the count kind: N distinct behaviors per (estimator, repetition,
predicate, N), drawn with probability proportional to v(b)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from guided_exploration.common.errors import DataError
from guided_exploration.common.seeding import task_rng
from guided_exploration.protocols.count.setup import Setup


def sample_behaviors(setup: Setup, values: pd.DataFrame, counts: list[int]) -> pd.DataFrame:
    """N distinct behaviors per (estimator, repetition, q, N), drawn one after the other with
    probability proportional to v(b) among those not yet drawn (numpy's choice without
    replacement), each from the Generator of its task key."""
    behaviors = setup.behaviors
    if any(not 1 <= n <= len(behaviors) for n in counts):
        raise DataError("params.yaml", f"behavior_counts must lie in 1..{len(behaviors)}, got {counts}")
    keys = ["estimator", "repetition", "predicate"]
    # One row of v(b) per (estimator, repetition, q), in the order the groups first appear.
    table = values.set_index([*keys, "behavior"])["value"].unstack("behavior")
    order = values[keys].drop_duplicates()
    table = table.reindex(pd.MultiIndex.from_frame(order))[behaviors].to_numpy(float)
    rows = []
    for (estimator, repetition, predicate), v in zip(order.itertuples(index=False, name=None), table):
        v = np.ascontiguousarray(v)
        for n in counts:
            rng = task_rng(setup.seed, "exp1-policy", estimator, int(repetition), predicate, int(n))
            chosen = rng.choice(len(behaviors), size=n, replace=False, p=v / v.sum())
            rows.append(
                {
                    "estimator": estimator,
                    "repetition": int(repetition),
                    "predicate": predicate,
                    "budget": int(n),
                    "behaviors": ",".join(behaviors[i] for i in chosen),
                }
            )
    return pd.DataFrame(rows)


def run(protocol, surrogate: dict[str, pd.DataFrame], jobs: int) -> pd.DataFrame:
    """The policy table of a count protocol (one process: the draws are cheap)."""
    return sample_behaviors(protocol.setup, surrogate["behavior_values"], protocol.counts)


def describe(policies: pd.DataFrame) -> tuple[str, dict]:
    """Nothing to add to the stage's log line."""
    return "", {}
