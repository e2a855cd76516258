"""A synthetic Exp 2 dataset at the feature level, of any size: the tables ingest makes
(objects, labels, observations of ispy32's 8 behaviors x modalities, the behavior times
and state graph, behavior marks) and the word vectors embed makes, in memory, seeded
(``make bench-scale`` measures the cost curve on it; recordings.py makes raw recordings).

Each object has ``n_factors`` hidden properties; each context senses a few of them
through a random linear map plus noise per observation; each predicate is one
property above a threshold, so a context's classifier learns it when the context senses
that property. A predicate's word vector lies near its property's centroid (its lexical
neighbours share what makes them true), and behavior annotators mostly mark the
behaviors whose contexts sense it."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from guided_exploration.common import floats
from guided_exploration.datasets import EXPLORED, UNEXPLORED, Dataset, Observations, context_name
from guided_exploration.embedding.similarity import poscos_matrix

if TYPE_CHECKING:
    from gensim.models import KeyedVectors  # gensim is imported where it is used: it takes a second

# ispy32's behaviors: t(b) in seconds (action_costs.txt, the column the dataset uses),
# from state, to state (Figure 7), and the modalities each senses; grasp/finger is off.
BEHAVIORS = {
    "look": (0.8, "table", "table", ("color", "fpfh", "fc7")),
    "grasp": (22.0, "table", "grasped", ("audio", "haptics", "finger")),
    "lift": (11.1, "grasped", "lifted", ("audio", "haptics")),
    "hold": (5.7, "lifted", "lifted", ("audio", "haptics")),
    "lower": (10.6, "lifted", "grasped", ("audio", "haptics")),
    "drop": (9.8, "grasped", "table", ("audio", "haptics")),
    "push": (20.3, "table", "table", ("audio", "haptics")),
    "press": (21.6, "table", "table", ("audio", "haptics")),
}
EXCLUDED = ["grasp__finger"]
VECTOR_SIZE = 50


def _contexts() -> list[tuple[str, str]]:
    return [(b, m) for b, (*_, modalities) in BEHAVIORS.items() for m in modalities]


def generate(
    n_objects: int,
    n_predicates: int,
    seed: int = 0,
    trials: int = 5,
    dimension: int = 8,
    n_factors: int = 8,
    noise: float = 1.0,
    n_annotators: int = 6,
    name: str = "scale",
) -> tuple[Dataset, pd.DataFrame]:
    """(dataset, poscos similarity of its predicates, Eq. 2). Objects alternate between
    O_E and O_U; each predicate's positive share is drawn in [0.3, 0.7]. The same
    arguments give identical tables."""
    ds, vectors = generate_with_vectors(
        n_objects, n_predicates, seed, trials, dimension, n_factors, noise, n_annotators, name
    )
    return ds, poscos_matrix(vectors, list(vectors.index_to_key))


def generate_with_vectors(
    n_objects: int,
    n_predicates: int,
    seed: int = 0,
    trials: int = 5,
    dimension: int = 8,
    n_factors: int = 8,
    noise: float = 1.0,
    n_annotators: int = 6,
    name: str = "scale",
) -> tuple[Dataset, KeyedVectors]:
    """:func:`generate` with the word vectors themselves, for callers that add words of
    their own (controls.py) and compute poscos over all of them."""
    from gensim.models import KeyedVectors

    if n_objects < 8 or n_predicates < 1:
        raise ValueError(f"need n_objects >= 8 and n_predicates >= 1, got {n_objects} and {n_predicates}")
    rng = np.random.default_rng([seed, n_objects, n_predicates])
    hidden = rng.normal(size=(n_objects, n_factors))
    ids = np.arange(n_objects)
    objects = pd.DataFrame(
        {
            "object": ids,
            "name": [f"object_{i:03d}" for i in ids],
            "split": np.where(ids % 2 == 0, EXPLORED, UNEXPLORED),
        }
    )
    # Each context senses one to three properties.
    senses = {}
    observations = {}
    for behavior, modality in _contexts():
        sensed = rng.choice(n_factors, size=rng.integers(1, 4), replace=False)
        senses[context_name(behavior, modality)] = set(sensed.tolist())
        mixing = rng.normal(size=(len(sensed), dimension))
        signal = floats.matmul(hidden[:, sensed], mixing)  # [object, dimension]
        features = np.repeat(signal, trials, axis=0) + noise * rng.normal(size=(n_objects * trials, dimension))
        obs = Observations(
            behavior, modality, np.repeat(ids, trials), np.tile(np.arange(1, trials + 1), n_objects), features
        )
        observations[obs.context] = obs
    predicates = [f"p{i:04d}" for i in range(n_predicates)]
    factor = np.arange(n_predicates) % n_factors
    sign = rng.choice([-1.0, 1.0], n_predicates)
    share = rng.uniform(0.3, 0.7, n_predicates)
    scores = hidden[:, factor] * sign  # [object, predicate]
    ranks = scores.argsort(axis=0).argsort(axis=0)  # 0 = lowest score
    positive = ranks >= np.rint((1.0 - share) * n_objects)
    labels = pd.DataFrame(
        {
            "predicate": np.repeat(predicates, n_objects),
            "object": np.tile(ids, n_predicates),
            "label": np.where(positive.T.reshape(-1), 1, -1).astype(np.int8),
            "n_votes": 1,
            "n_positive_votes": positive.T.reshape(-1).astype(int),
        }
    )
    centroids = rng.normal(size=(n_factors, VECTOR_SIZE))
    vectors = KeyedVectors(VECTOR_SIZE)
    vectors.add_vectors(predicates, centroids[factor] + 0.6 * rng.normal(size=(n_predicates, VECTOR_SIZE)))
    behaviors = list(BEHAVIORS)
    relevant = np.array(
        [
            [
                any(f in senses[context_name(b, m)] for m in BEHAVIORS[b][3] if context_name(b, m) not in EXCLUDED)
                for b in behaviors
            ]
            for f in factor
        ]
    )  # [predicate, behavior]
    # The annotators mostly mark the relevant behaviors; the last marks at random (the
    # kappa filter drops it).
    careful = np.where(relevant, 0.85, 0.1)
    marks = [
        pd.DataFrame(
            {
                "annotator": f"a{a + 1}",
                "predicate": np.repeat(predicates, len(behaviors)),
                "behavior": np.tile(behaviors, n_predicates),
                "marked": (rng.random(relevant.shape) < (0.4 if a == n_annotators - 1 else careful)).reshape(-1),
            }
        )
        for a in range(n_annotators)
    ]
    dataset = Dataset(
        name=name,
        objects=objects,
        observations=observations,
        behaviors=pd.DataFrame(
            {"behavior": behaviors, "seconds": [BEHAVIORS[b][0] for b in behaviors], "paper_name": behaviors}
        ),
        transitions=pd.DataFrame(
            [{"behavior": b, "from_state": f, "to_state": t} for b, (_, f, t, _) in BEHAVIORS.items()]
        ),
        labels=labels,
        predicate_types={p: f"property_{f}" for p, f in zip(predicates, factor)},
        behavior_marks=pd.concat(marks, ignore_index=True),
        initial_state="table",
        max_uses=5,
        excluded_contexts=list(EXCLUDED),
        notes={
            "generator": "synthetic_features",
            "seed": seed,
            "n_factors": n_factors,
            "trials": trials,
            "dimension": dimension,
        },
    )
    return dataset, vectors
