"""Stage contexts of the budget kind: the reliability weights w_{p,c} of the known
predicates on O_E, the test predicates' on O_U (for oracle_upper) and, for the oracle,
per held-out object on the rest of O_U."""

from __future__ import annotations

import numpy as np
import pandas as pd

from guided_exploration.datasets import EXPLORED, UNEXPLORED
from guided_exploration.method.classifiers import ClassifierSpec
from guided_exploration.method.fits import SideFits, nested_counts
from guided_exploration.method.reliability import COUNTS, reliability_counts, with_weights
from guided_exploration.protocols.budget import fits
from guided_exploration.protocols.budget.setup import Setup


# contexts ------------------------------------------------------------------------------
def context_weights(setup: Setup, spec: ClassifierSpec, jobs: int = 1) -> pd.DataFrame:
    """Long table [predicate, context, tp, fp, fn, tn, weight, objects]: w_{p,c} of the
    known predicates on O_E and, for oracle_upper, the test predicates' on all of O_U,
    with the leave-one-object-out confusion counts they come from (the weight metric of
    the setup's fidelity mode)."""
    parts = []
    for name, predicates, objects in (
        (EXPLORED, setup.known, setup.explored),
        (UNEXPLORED, setup.test, setup.unexplored),
    ):
        counts = reliability_counts(setup.ds, predicates, objects, spec, n_jobs=jobs)
        parts.append(with_weights(counts, setup.fidelity.weight_metric).assign(objects=name))
    return pd.concat(parts, ignore_index=True)


def heldout_weights(setup: Setup, spec: ClassifierSpec, jobs: int = 1) -> pd.DataFrame:
    """Long table [predicate, object, context, tp, fp, fn, tn, weight]: for each test
    predicate q and held-out object o of O_U, q's weights by leave-one-object-out over
    O_U - {o} with every observation (the oracle's; object o never seen)."""
    contexts = list(setup.context_behavior.index)
    counts = nested_counts(setup.ds, spec, list(setup.test), setup.unexplored, contexts, jobs)
    return _heldout_table(setup, contexts, counts)


def _heldout_table(setup: Setup, contexts: list[str], counts: np.ndarray) -> pd.DataFrame:
    """:func:`heldout_weights`'s table from the counts [test predicate, context, object, 4]."""
    n_objects = len(setup.unexplored)
    frames = []
    for p, q in enumerate(setup.test):
        frame = pd.DataFrame(
            {
                "predicate": q,
                "object": np.tile(setup.unexplored, len(contexts)),
                "context": np.repeat(contexts, n_objects),
            }
        )
        for i, column in enumerate(COUNTS):
            frame[column] = counts[p, ..., i].reshape(-1)
        frames.append(frame)
    return with_weights(pd.concat(frames, ignore_index=True), setup.fidelity.weight_metric)


def shared_context_weights(setup: Setup, sides: dict[str, SideFits]) -> pd.DataFrame:
    """:func:`context_weights` from a fit set's sides (protocols.fits), the same table."""
    parts = []
    for name, side in ((EXPLORED, sides[fits.EXPLORED_SIDE]), (UNEXPLORED, sides[fits.UNEXPLORED_SIDE])):
        counts = side.loo_counts()  # [predicate, context, 4]
        n_predicates, n_contexts = counts.shape[:2]
        frame = pd.DataFrame(
            {"predicate": np.repeat(np.array(side.predicates, dtype=object), n_contexts)}
            | {"context": np.tile(np.array(side.contexts, dtype=object), n_predicates)}
            | {column: counts[..., i].reshape(-1) for i, column in enumerate(COUNTS)}
        )
        parts.append(with_weights(frame, setup.fidelity.weight_metric).assign(objects=name))
    return pd.concat(parts, ignore_index=True)


def shared_heldout_weights(setup: Setup, side: SideFits) -> pd.DataFrame:
    """:func:`heldout_weights` from a fit set's O_U side: its nested counts with every observation."""
    counts = np.stack([side.nested[side.index(q), :, -1] for q in setup.test])  # [p, context, object, 4]
    return _heldout_table(setup, list(side.contexts), counts)


def run(protocol, jobs: int) -> dict[str, pd.DataFrame]:
    """The contexts stage's tables of a budget protocol: ``reliability`` (:func:`context_weights`)
    and ``heldout`` (:func:`heldout_weights`), on the fixed split or on each seeded one;
    read from the protocol's fit set when it has one that is its own (protocols.fits)."""
    sides = None if protocol.splits else fits.for_setup(protocol.fits, protocol.setup, protocol.spec, protocol.name)
    if sides is not None:
        return {
            "reliability": shared_context_weights(protocol.setup, sides),
            "heldout": shared_heldout_weights(protocol.setup, sides[fits.UNEXPLORED_SIDE]),
        }

    def step(setup, variants, seed):
        return {
            "reliability": context_weights(setup, protocol.spec, jobs),
            "heldout": heldout_weights(setup, protocol.spec, jobs),
        }

    return protocol.each_split(step)


def known_weights(tables: dict[str, pd.DataFrame]) -> pd.DataFrame:
    """Figure 1b's weights: O_E's; with splits, each known predicate's mean over the splits it is known on."""
    part = tables["reliability"]
    part = part[part["objects"] == EXPLORED]
    return part.pivot_table(index="predicate", columns="context", values="weight", aggfunc="mean")
