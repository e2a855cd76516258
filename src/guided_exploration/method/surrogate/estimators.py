"""The surrogate estimators, one small class each, registered by name: the paper's
(uniform, lex, ba, ba+lex, oracle, oracle_upper, random) and those that need no behavior
annotator (prior, lex_all, norms, text, text+lex)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from guided_exploration.common.floats import matmul
from guided_exploration.embedding.similarity import top_k_neighbours
from guided_exploration.method.surrogate.base import (
    SurrogateEstimator,
    SurrogateInputs,
    _check_weights,
    register,
)


@register("uniform")
class Uniform(SurrogateEstimator):
    """w_{q,c} = 1/|C|."""

    def context_weights(self, q, rng=None):
        return self._uniform(q)


@register("lex")
class Lex(SurrogateEstimator):
    """Eq. 3: w_{q,c} = (1/|P_q|) sum_{p in P_q} poscos(p,q) w_{p,c}, P_q the top-k known
    neighbours of q (ties included, q excluded); uniform when q has no neighbour (no
    vector), see :meth:`falls_back`."""

    needs = frozenset({"similarity"})
    parameters = ("k", "ties")

    def __init__(self, k: int = 3, ties: str = "exact"):
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
            raise ValueError(f"k must be an integer >= 1, got {k!r}")
        self.k = int(k)
        self.ties = ties

    def _check(self, inputs):
        if inputs.known_weights is None or inputs.similarity is None:
            raise ValueError(f"estimator '{self.name}' needs known_weights and similarity")
        _check_weights(inputs.known_weights, inputs.context_behavior, "known_weights")
        missing = inputs.known_weights.index.difference(inputs.similarity.columns)
        if len(missing):
            raise ValueError(f"similarity has no column for known predicates {list(missing)}")

    def neighbours(self, q: str) -> pd.Series:
        """P_q: neighbour -> poscos(p, q)."""
        inputs = self._inputs
        return top_k_neighbours(inputs.similarity, q, list(inputs.known_weights.index), self.k, self.ties)

    def falls_back(self, q):
        return self.neighbours(q).empty

    def context_weights(self, q, rng=None):
        neighbours = self.neighbours(q)
        if neighbours.empty:
            return self._uniform(q)
        known = self._inputs.known_weights.loc[neighbours.index, self._inputs.context_behavior.index]
        return self._series(q, matmul(neighbours.to_numpy(), known.to_numpy()) / len(neighbours))


def _check_annotations(estimator: SurrogateEstimator, inputs: SurrogateInputs) -> None:
    if inputs.annotations is None:
        raise ValueError(f"estimator '{estimator.name}' needs behavior annotations A(p,b) and this dataset has none")
    missing = set(inputs.context_behavior) - set(inputs.annotations.columns)
    if missing:
        raise ValueError(f"annotations have no column for behaviors {sorted(missing)}")
    scores = inputs.annotations[list(dict.fromkeys(inputs.context_behavior))]
    if not ((scores >= 0) & (scores <= 1)).all().all():
        raise ValueError("annotation scores A(p,b) must lie in [0, 1]")


def _annotation_weights(estimator: SurrogateEstimator, q: str, share: bool) -> pd.Series:
    """Eq. 5: A(q, b_c) / |C_b|; A(q, b_c) when not ``share`` (the authors' code)."""
    inputs = estimator._inputs
    if q not in inputs.annotations.index:
        raise ValueError(f"no behavior annotation for predicate '{q}'")
    behavior = inputs.context_behavior
    n_contexts = behavior.map(behavior.value_counts()) if share else 1
    return estimator._series(q, behavior.map(inputs.annotations.loc[q]) / n_contexts)


@register("ba")
class BehaviorAnnotations(SurrogateEstimator):
    """Eq. 5: w_{q,c} = A(q, b_c) / |C_b| (``share=False``: A(q, b_c), the authors' code)."""

    needs = frozenset({"annotations"})
    parameters = ("share",)

    def __init__(self, share: bool = True):
        self.share = bool(share)

    def _check(self, inputs):
        _check_annotations(self, inputs)

    def context_weights(self, q, rng=None):
        return _annotation_weights(self, q, self.share)


class _LexTimes(Lex):
    """Eq. 6's form: lex times a per-behavior score spread over the behavior's contexts
    (``share``: divided by |C_b| as Eq. 5)."""

    parameters = ("k", "ties", "share")

    def __init__(self, k: int = 3, ties: str = "exact", share: bool = True):
        super().__init__(k, ties)
        self.share = bool(share)


@register("ba+lex")
class BehaviorAnnotationsLex(_LexTimes):
    """Eq. 6: the product of Eq. 5 and Eq. 3 (Eq. 3 uniform when q has no vector)."""

    needs = frozenset({"similarity", "annotations"})

    def _check(self, inputs):
        super()._check(inputs)
        _check_annotations(self, inputs)

    def context_weights(self, q, rng=None):
        return _annotation_weights(self, q, self.share) * super().context_weights(q)


# Estimators that need no behavior annotators -------------------------------------------
@register("prior")
class Prior(SurrogateEstimator):
    """The authors' ``prior_kappa``: w_{q,c} = the mean of w_{p,c} over every known
    predicate (q left out by the caller), whatever the word."""

    def _check(self, inputs):
        if inputs.known_weights is None or inputs.known_weights.empty:
            raise ValueError(f"estimator '{self.name}' needs known_weights")
        _check_weights(inputs.known_weights, inputs.context_behavior, "known_weights")

    def context_weights(self, q, rng=None):
        known = self._inputs.known_weights.drop(index=q, errors="ignore")[self._inputs.context_behavior.index]
        return self._series(q, known.to_numpy(dtype=float).mean(axis=0))


@register("lex_all")
class LexAll(Lex):
    """The authors' ``cos_avg_kappa``: the poscos-weighted mean over every known predicate,
    w_{q,c} = sum_p poscos(p,q) w_{p,c} / sum_p poscos(p,q) (q excluded); uniform when q
    has no vector (or, in the authors' mode, similarity 0 to every known predicate)."""

    parameters = ()

    def __init__(self):
        super().__init__(k=1)

    def neighbours(self, q: str) -> pd.Series:
        """Every known predicate with a poscos to q: predicate -> poscos(p, q)."""
        inputs = self._inputs
        if q not in inputs.similarity.index:
            return pd.Series(dtype=float, name=q)
        others = [p for p in inputs.known_weights.index if p != q]
        row = inputs.similarity.loc[q].reindex(others).dropna().astype(float)
        return row if row.sum() > 0 else row.iloc[:0]

    def context_weights(self, q, rng=None):
        neighbours = self.neighbours(q)
        if neighbours.empty:
            return self._uniform(q)
        known = self._inputs.known_weights.loc[neighbours.index, self._inputs.context_behavior.index]
        return self._series(q, matmul(neighbours.to_numpy(), known.to_numpy()) / neighbours.sum())


def norms_row(norms: pd.DataFrame, word: str) -> pd.Series | None:
    """The modality norms of ``word`` as written, else lowercased; None when absent."""
    for form in dict.fromkeys((word, word.lower())):
        if form in norms.index:
            return norms.loc[form]
    return None


@register("norms")
class ModalityNorms(SurrogateEstimator):
    """Lynott & Connell's modality norms of the word (ingested as ``modality_norms``, mapped
    to the dataset's modalities and normalised per word at ingest): w_{q,c} = the
    strength of c's modality, normalised over the contexts. A modality no norm maps to
    (e.g. grasp/finger) gets 0. Uniform when the word is not in the norms or none of its
    modalities has a context (:meth:`falls_back`). Its behavior weights are always the
    sums of its context weights (``behavior_from_contexts``)."""

    needs = frozenset({"norms"})
    behavior_from_contexts = True

    def _check(self, inputs):
        if inputs.norms is None:
            raise ValueError(f"estimator '{self.name}' needs modality norms and this dataset has none")
        if inputs.context_modality is None:
            raise ValueError(f"estimator '{self.name}' needs the contexts' modalities (context_modality)")
        missing = inputs.context_behavior.index.difference(inputs.context_modality.index)
        if len(missing):
            raise ValueError(f"context_modality has no modality for contexts {list(missing)}")
        values = inputs.norms.to_numpy(dtype=float)
        if not (np.isfinite(values) & (values >= 0)).all():
            raise ValueError("modality norms must be finite and >= 0")

    def _strengths(self, q: str) -> pd.Series | None:
        inputs = self._inputs
        row = norms_row(inputs.norms, q)
        if row is None:
            return None
        modality = inputs.context_modality[inputs.context_behavior.index]
        strengths = modality.map(row).fillna(0.0).astype(float)
        return strengths if strengths.sum() > 0 else None

    def falls_back(self, q):
        return self._strengths(q) is None

    def context_weights(self, q, rng=None):
        strengths = self._strengths(q)
        if strengths is None:
            return self._uniform(q)
        return self._series(q, (strengths / strengths.sum()).to_numpy())


def text_scores(similarity: pd.DataFrame, q: str, behaviors: list[str]) -> pd.Series | None:
    """A_text(q,b) = max(0, cos(v_q, v_desc(b))): the cosine between the word and each
    behavior's description clipped at 0 (a description the word points away from gets
    nothing, as a behavior no annotator marked). None when q has no vector, or no
    positive cosine."""
    if q not in similarity.index:
        return None
    row = similarity.loc[q].reindex(behaviors).astype(float)
    if row.isna().any():
        return None
    scores = row.clip(lower=0.0)
    return scores if scores.sum() > 0 else None


def _text_weights(estimator: SurrogateEstimator, q: str, share: bool) -> pd.Series | None:
    """Eq. 5 with A_text for A: A_text(q, b_c) / |C_b| (``share``), or None to fall back."""
    inputs = estimator._inputs
    behavior = inputs.context_behavior
    scores = text_scores(inputs.behavior_similarity, q, list(pd.unique(behavior)))
    if scores is None:
        return None
    n_contexts = behavior.map(behavior.value_counts()) if share else 1
    return estimator._series(q, behavior.map(scores) / n_contexts)


def _check_descriptions(estimator: SurrogateEstimator, inputs: SurrogateInputs) -> None:
    if inputs.behavior_similarity is None:
        raise ValueError(f"estimator '{estimator.name}' needs behavior descriptions and this dataset has none")
    missing = set(inputs.context_behavior) - set(inputs.behavior_similarity.columns)
    if missing:
        raise ValueError(f"behavior_similarity has no column for behaviors {sorted(missing)}")


@register("text")
class TextDescriptions(SurrogateEstimator):
    """Eq. 5 with the similarity of the word to a one-sentence description of each
    behavior in place of the annotators' A(q,b): w_{q,c} = A_text(q, b_c) / |C_b|
    (:func:`text_scores`; ``share=False``: A_text(q, b_c)). Uniform when the word has no
    vector or no positive cosine (:meth:`falls_back`)."""

    needs = frozenset({"descriptions"})
    parameters = ("share",)

    def __init__(self, share: bool = True):
        self.share = bool(share)

    def _check(self, inputs):
        _check_descriptions(self, inputs)

    def falls_back(self, q):
        return _text_weights(self, q, self.share) is None

    def context_weights(self, q, rng=None):
        weights = _text_weights(self, q, self.share)
        return self._uniform(q) if weights is None else weights


@register("text+lex")
class TextDescriptionsLex(_LexTimes):
    """Eq. 6 with A_text for A: the product of ``text``'s and ``lex``'s weights; either
    part uniform when it falls back (then the other alone decides), and
    :meth:`falls_back` when either part did."""

    needs = frozenset({"similarity", "descriptions"})

    def _check(self, inputs):
        super()._check(inputs)
        _check_descriptions(self, inputs)

    def falls_back(self, q):
        return super().falls_back(q) or _text_weights(self, q, self.share) is None

    def context_weights(self, q, rng=None):
        text = _text_weights(self, q, self.share)
        text = self._uniform(q) if text is None else text
        return text * super().context_weights(q)


@register("oracle")
class Oracle(SurrogateEstimator):
    """q's own weights measured on its training objects: for held-out object o,
    leave-one-object-out over O_U - {o} with every observation (the nested estimate the
    evaluator re-estimates, with full exploration). Not available in practice (it reads
    q's labels), but it never sees the object it decides."""

    per_object = True
    measured = True
    needs = frozenset({"labels"})

    def _check(self, inputs):
        if inputs.heldout_weights is None:
            raise ValueError(f"estimator '{self.name}' needs heldout_weights")
        _check_weights(inputs.heldout_weights, inputs.context_behavior, "heldout_weights")

    def objects(self, q: str) -> list[int]:
        table = self._inputs.heldout_weights
        if q not in table.index.get_level_values(0):
            raise ValueError(f"no held-out weights for predicate '{q}'")
        return [int(o) for o in table.loc[q].index]

    def context_weights(self, q, rng=None, obj=None):
        table = self._inputs.heldout_weights
        if obj is None or (q, obj) not in table.index:
            raise ValueError(f"estimator '{self.name}' needs a held-out object of '{q}', got {obj!r}")
        return self._series(q, table.loc[(q, obj), self._inputs.context_behavior.index])


@register("oracle_upper")
class OracleUpper(SurrogateEstimator):
    """Upper bound: q's own weights measured on all of O_U, the held-out object
    included (it sees the object it decides), so not a method."""

    measured = True
    needs = frozenset({"labels"})

    def _check(self, inputs):
        if inputs.oracle_weights is None:
            raise ValueError(f"estimator '{self.name}' needs oracle_weights")
        _check_weights(inputs.oracle_weights, inputs.context_behavior, "oracle_weights")

    def context_weights(self, q, rng=None):
        if q not in self._inputs.oracle_weights.index:
            raise ValueError(f"no oracle weights for predicate '{q}'")
        return self._series(q, self._inputs.oracle_weights.loc[q, self._inputs.context_behavior.index])


@register("random")
class Random(SurrogateEstimator):
    """Uniform random weights, a fresh draw from ``rng`` at each call: with the budget
    and the cap this is the random policy."""

    stochastic = True

    def context_weights(self, q, rng=None):
        if rng is None:
            raise ValueError("estimator 'random' needs an rng (numpy Generator)")
        return self._series(q, rng.random(len(self._inputs.context_behavior)))
