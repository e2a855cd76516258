"""Shared structure of two predicate spaces (Figure 1): Spearman correlation of their
distance matrices with a Mantel permutation p-value."""

from __future__ import annotations

import numpy as np
import pandas as pd

from guided_exploration.embedding import projection

# Fewer labels leave at most 3 distances: too few to rank, and 3! = 6 permutations.
MIN_LABELS = 4


def mantel(a: pd.DataFrame, b: pd.DataFrame, permutations: int = 999, seed: int = 0) -> dict:
    """Spearman's rho between the upper triangles of distance frames ``a`` and ``b`` over
    their common labels, and the one-sided permutation p-value (labels of ``b`` shuffled).
    With fewer than :data:`MIN_LABELS` labels the test is not run: ``skipped`` says why."""
    from scipy.spatial.distance import squareform
    from scipy.stats import spearmanr

    common = [p for p in a.index if p in b.index]
    # A predicate with no word vector has no distances: it is left out of both.
    labels = [p for p in common if a.loc[p, common].drop(p).notna().any()]
    if len(labels) < MIN_LABELS:
        return {
            "skipped": f"a Mantel test needs at least {MIN_LABELS} known predicates with a word vector, "
            f"this dataset has {len(labels)}",
            "n_predicates": len(labels),
        }
    da = a.loc[labels, labels].to_numpy(float)
    db = b.loc[labels, labels].to_numpy(float)
    x = squareform((da + da.T) / 2, checks=False)
    rho = float(spearmanr(x, squareform((db + db.T) / 2, checks=False)).statistic)
    rng = np.random.default_rng(seed)
    hits = 0
    for _ in range(permutations):
        order = rng.permutation(len(labels))
        shuffled = db[np.ix_(order, order)]
        hits += spearmanr(x, squareform((shuffled + shuffled.T) / 2, checks=False)).statistic >= rho
    return {
        "spearman": rho,
        "mantel_p": (hits + 1) / (permutations + 1),
        "n_predicates": len(labels),
        "permutations": permutations,
    }


def figure1(known: pd.DataFrame, similarity: pd.DataFrame, path, title: str, types: dict | None, seed: int = 0) -> dict:
    """Figure 1b: MDS of the predicates' vectors of context kappas (``known``, predicate x
    context; Euclidean) drawn to ``path``, and the structure it shares with the word
    embedding (``similarity``, poscos): Spearman and Mantel p (:func:`mantel`)."""
    from scipy.spatial.distance import pdist, squareform

    distances = pd.DataFrame(squareform(pdist(known.to_numpy())), index=known.index, columns=known.index)
    coords = projection.mds(distances, seed=seed)
    projection.plot(coords, path, title, types)
    return mantel(1.0 - similarity, distances, permutations=999, seed=seed)
