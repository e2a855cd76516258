"""Stage evaluate of the count kind: Eq. 1 over the contexts of the chosen behaviors on
every test object, the no-skill majority beside, and the scores."""

from __future__ import annotations

import numpy as np
import pandas as pd

from guided_exploration.common.progress import progress
from guided_exploration.method.decision import sign, vote
from guided_exploration.method.reliability import label_vector
from guided_exploration.protocols.base import TRIAL
from guided_exploration.protocols.count.setup import Setup
from guided_exploration.results import scoring


def evaluate(setup: Setup, weights: pd.DataFrame, means: pd.DataFrame, policies: pd.DataFrame) -> pd.DataFrame:
    """Decisions on every test object of every (estimator, repetition, q, N): Eq. 1 over the
    contexts of the chosen behaviors, with q's weights re-estimated on the explored objects;
    ``margin`` the vote each decision is the sign of (float32; NaN for the majority)."""
    contexts = list(setup.context_behavior.index)
    behavior_of = setup.context_behavior.to_numpy()
    explored = (
        weights[weights["objects"] == "explored"]
        .set_index(["repetition", "predicate", "context"])["weight"]
        .sort_index()
    )
    table = means.set_index(["repetition", "predicate", "context", "object"])["mean"].sort_index()
    frames = []
    groups = policies.groupby(["repetition", "predicate"], sort=False)
    for (repetition, q), part in progress(groups, total=groups.ngroups, desc="exp1 decisions"):
        w = explored.loc[(repetition, q)].reindex(contexts).to_numpy()
        g = table.loc[(repetition, q)].unstack("object").reindex(contexts)
        objects = g.columns.to_numpy()
        chosen = np.array([np.isin(behavior_of, b.split(",")) for b in part["behaviors"]])  # [policy, context]
        margin = vote((w * chosen)[:, None, :], g.to_numpy().T[None, :, :])  # [policy, object]
        truth = label_vector(setup.ds, q, objects)
        frames.append(
            pd.DataFrame(
                {
                    "estimator": np.repeat(part["estimator"].to_numpy(), len(objects)),
                    "repetition": repetition,
                    "predicate": q,
                    "budget": np.repeat(part["budget"].to_numpy(), len(objects)),
                    "object": np.tile(objects, len(part)),
                    "decision": sign(margin).ravel(),
                    "margin": margin.ravel().astype(np.float32),
                    "label": np.tile(truth, len(part)),
                }
            )
        )
        frames.append(
            _majority(
                setup,
                setup.split(int(repetition))[0],
                int(repetition),
                q,
                objects,
                truth,
                sorted(part["budget"].unique()),
            )
        )
    return pd.concat(frames, ignore_index=True)


def _majority(
    setup: Setup,
    explored: np.ndarray,
    repetition: int,
    q: str,
    objects: np.ndarray,
    truth: np.ndarray,
    counts: list[int],
) -> pd.DataFrame:
    """``majority`` rows: every test object gets the majority label of the run's explored
    objects (a tie is negative), the same at every N; it casts no vote (``margin`` NaN)."""
    labels = label_vector(setup.ds, q, explored)
    decided = scoring.majority_decisions(labels, np.ones((1, len(labels)), dtype=bool))[0]
    n = len(objects)
    return pd.DataFrame(
        {
            "estimator": "majority",
            "repetition": repetition,
            "predicate": q,
            "budget": np.repeat(np.asarray(counts, dtype=int), n),
            "object": np.tile(objects, len(counts)),
            "decision": np.int8(decided),
            "margin": np.float32(np.nan),
            "label": np.tile(truth, len(counts)),
        }
    )


def run(protocol, tables: dict[str, pd.DataFrame], policies: pd.DataFrame, jobs: int) -> dict[str, pd.DataFrame]:
    """Every table the evaluate stage writes: ``decisions``, ``scores`` (per trial) and
    ``per_predicate`` (with each predicate's type)."""
    decided = evaluate(protocol.setup, tables["reliability"], tables["test_means"], policies)
    trials = scoring.scores(decided, TRIAL)
    table = scoring.per_predicate(trials, TRIAL[:3], "repetition")
    return {
        "decisions": decided,
        "scores": trials,
        "per_predicate": table.assign(type=table["predicate"].map(protocol.ds.predicate_types)),
    }
