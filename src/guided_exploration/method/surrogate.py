"""Surrogate reliability weights w_{q,c} for a novel predicate q (Eq. 3, 5, 6) and the
behavior values v(b) they give (Eq. 4).

Each estimator is one small class registered by name (``make_estimator("lex", k=3)``);
``fit`` takes the :class:`SurrogateInputs` and ``context_weights(q)`` gives w_{q,c}.
The behavior level follows the authors' code: the weights of a behavior's contexts are
summed and normalised over behaviors (:func:`behavior_weights`), then Eq. 4 adds
epsilon, optionally per second (:func:`behavior_values`). Fidelity ``paper``
(fidelity.py) runs the same estimators on behavior-level kappas instead, behaviors
standing for contexts (exp2.surrogate_values), but for those ``behavior_from_contexts``
(norms), whose behavior weights are always the sums of their context weights.

Beside the paper's estimators, some that need no behavior annotator: ``prior`` and
``lex_all`` (the authors' ``prior_kappa`` and ``cos_avg_kappa``), ``norms`` (modality
norms of the word), ``text`` and ``text+lex`` (the word's similarity to a description of
each behavior in place of A(q,b)); priors.py scores their agreement with A(p,b)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pandas as pd
from sklearn.exceptions import NotFittedError

from guided_exploration.common.errors import DataError
from guided_exploration.common.registry import registering
from guided_exploration.embedding.similarity import top_k_neighbours

VALUES = ("paper", "per_second")


@dataclass(frozen=True)
class SurrogateInputs:
    """What the estimators know before exploring with q.

    ``context_behavior``: context -> behavior, the contexts C (enabled only) in order.
    ``known_weights``: known predicate x context, w_{p,c} (kappa clipped at 0).
    ``similarity``: square poscos frame over predicates (Eq. 2), NaN for no vector.
    ``annotations``: A(p,b), predicate x behavior, or None when the dataset has none.
    ``oracle_weights``: predicate x context, q's own weights measured on all of O_U.
    ``heldout_weights``: (predicate, object) x context, q's own weights measured on O_U
    without that held-out object.
    ``context_modality``: context -> modality, the same contexts (for ``norms``).
    ``norms``: word x modality, the dataset's modality norms normalised per word (the
    ``modality_norms`` table, words as index), or None.
    ``behavior_similarity``: predicate x behavior, the cosine between the word and the
    behavior's description (the embed stage's ``behavior_similarity.parquet``), or None.

    The same inputs with behaviors for contexts (``context_behavior`` the identity, the
    weights behavior-level kappas) give the behavior weights of fidelity ``paper``."""

    context_behavior: pd.Series
    known_weights: pd.DataFrame | None = None
    similarity: pd.DataFrame | None = None
    annotations: pd.DataFrame | None = None
    oracle_weights: pd.DataFrame | None = None
    heldout_weights: pd.DataFrame | None = None
    context_modality: pd.Series | None = None
    norms: pd.DataFrame | None = None
    behavior_similarity: pd.DataFrame | None = None

    @classmethod
    def from_tables(
        cls, contexts: pd.DataFrame, behavior_annotations: pd.DataFrame | None = None, **frames
    ) -> SurrogateInputs:
        """From the dataset's ``contexts`` table (enabled rows kept; its ``modality``
        column, when present, gives ``context_modality``) and its long
        ``behavior_annotations`` table [predicate, behavior, score]."""
        enabled = contexts[contexts["enabled"].astype(bool)]
        annotations = None
        if behavior_annotations is not None:
            annotations = behavior_annotations.pivot(index="predicate", columns="behavior", values="score")
        if "modality" in enabled.columns:
            frames.setdefault("context_modality", enabled.set_index("context")["modality"])
        return cls(enabled.set_index("context")["behavior"], annotations=annotations, **frames)


ESTIMATORS: dict[str, type[SurrogateEstimator]] = {}


# Class decorator: ``@register("<name>")`` makes an estimator selectable by name in the config.
register = registering(ESTIMATORS, "name", "estimator")


def make_estimator(name: str, **params) -> SurrogateEstimator:
    if name not in ESTIMATORS:
        raise ValueError(f"unknown estimator '{name}'; known: {', '.join(ESTIMATORS)}")
    return ESTIMATORS[name](**params)


def build(name: str, settings: dict) -> SurrogateEstimator:
    """The estimator ``name`` with the parameters it declares, read from ``settings``
    (the ``estimator`` config with the fidelity mode's ``ties`` and ``share``)."""
    cls = ESTIMATORS[name]
    return cls(**{p: settings[p] for p in cls.parameters if p in settings})


def needing(requirement: str) -> list[str]:
    """The registered estimators that need ``requirement`` (e.g. ``annotations``)."""
    return [name for name, cls in ESTIMATORS.items() if requirement in cls.needs]


def check_estimators(names: list[str], k, epsilon, value) -> None:
    """The estimator config, checked before any work: errors name the parameter."""
    unknown = [n for n in names if n not in ESTIMATORS]
    if unknown:
        raise DataError("params.yaml", f"estimator.names: unknown estimator {unknown[0]!r}; known: {', '.join(ESTIMATORS)}")
    if not names:
        raise DataError("params.yaml", "estimator.names is empty")
    if isinstance(k, bool) or not isinstance(k, int) or k < 1:
        raise DataError("params.yaml", f"estimator.k must be an integer >= 1, got {k!r}")
    if not isinstance(epsilon, (int, float)) or epsilon < 0:
        raise DataError("params.yaml", f"estimator.epsilon must be a number >= 0, got {epsilon!r}")
    if value not in VALUES:
        raise DataError("params.yaml", f"estimator.value must be one of {', '.join(VALUES)}, got {value!r}")


class SurrogateEstimator:
    """Base class: ``fit(inputs)`` then ``context_weights(q)``.

    ``stochastic`` estimators draw their weights from the ``rng`` given at each call;
    the others ignore it, so their values can be computed once per predicate.
    ``per_object`` estimators give one set of weights per held-out object
    (``context_weights(q, rng, obj)``, objects from ``objects(q)``); ``measured`` ones
    read q's own labels on objects, which a novel word lacks."""

    name: ClassVar[str]
    stochastic: ClassVar[bool] = False
    per_object: ClassVar[bool] = False
    measured: ClassVar[bool] = False
    # What the estimator reads beyond the known predicates' weights: ``similarity`` (a
    # word embedding), ``annotations`` (A(p,b)), ``labels`` (q's own labels on objects),
    # ``norms`` (modality norms of words), ``descriptions`` (the similarity of words and
    # behavior descriptions). A protocol runs an estimator of ``estimator.names`` only
    # when its dataset has them.
    needs: ClassVar[frozenset[str]] = frozenset()
    # Its behavior weights are always the sum of its context weights (behavior_weights),
    # also where fidelity ``paper`` carries behavior-level kappas: it reads no known
    # predicate's weights, and its context weights need the contexts' modalities.
    behavior_from_contexts: ClassVar[bool] = False
    # Its constructor parameters, taken from the ``estimator`` config (and fidelity mode).
    parameters: ClassVar[tuple[str, ...]] = ()

    def fit(self, inputs: SurrogateInputs) -> SurrogateEstimator:
        contexts = inputs.context_behavior
        if contexts.empty or contexts.index.has_duplicates or contexts.isna().any():
            raise ValueError("context_behavior must map each context once to a behavior")
        self._check(inputs)
        self.inputs_ = inputs
        return self

    def _check(self, inputs: SurrogateInputs) -> None:
        """Raise ValueError when ``inputs`` lack what this estimator needs."""

    def context_weights(self, q: str, rng: np.random.Generator | None = None) -> pd.Series:
        """w_{q,c} over the contexts C."""
        raise NotImplementedError

    def falls_back(self, q: str) -> bool:
        """Whether the estimate for ``q`` fell back to uniform weights."""
        return False

    @property
    def _inputs(self) -> SurrogateInputs:
        if not hasattr(self, "inputs_"):
            raise NotFittedError(f"estimator '{self.name}' is not fitted: call fit(inputs) first")
        return self.inputs_

    def _series(self, q: str, values) -> pd.Series:
        return pd.Series(values, index=self._inputs.context_behavior.index, dtype=float, name=q)

    def _uniform(self, q: str) -> pd.Series:
        return self._series(q, 1.0 / len(self._inputs.context_behavior))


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
        return self._series(q, neighbours.to_numpy() @ known.to_numpy() / len(neighbours))


def _check_annotations(estimator: SurrogateEstimator, inputs: SurrogateInputs) -> None:
    if inputs.annotations is None:
        raise ValueError(
            f"estimator '{estimator.name}' needs behavior annotations A(p,b) and this dataset has none"
        )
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
        return self._series(q, neighbours.to_numpy() @ known.to_numpy() / neighbours.sum())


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


def _check_weights(weights: pd.DataFrame, context_behavior: pd.Series, name: str) -> None:
    missing = context_behavior.index.difference(weights.columns)
    if len(missing):
        raise ValueError(f"{name} has no column for contexts {list(missing)}")
    values = weights[context_behavior.index].to_numpy(dtype=float)
    if not (np.isfinite(values) & (values >= 0)).all():
        raise ValueError(f"{name} must be finite and >= 0 (clip kappa at 0)")


def behavior_weights(context_weights: pd.Series, context_behavior: pd.Series) -> pd.Series:
    """w_{q,b}: the sum of the weights of b's contexts, normalised to sum 1 over the
    behaviors (the authors' code); uniform when every weight is 0."""
    missing = context_behavior.index.difference(context_weights.index)
    if len(missing):
        raise ValueError(f"no weight for contexts {list(missing)}")
    weights = context_weights[context_behavior.index].astype(float)
    if not (np.isfinite(weights) & (weights >= 0)).all():
        raise ValueError("context weights must be finite and >= 0")
    behaviors = pd.Index(pd.unique(context_behavior), name="behavior")
    sums = weights.groupby(context_behavior.to_numpy()).sum().reindex(behaviors)
    total = sums.sum()
    out = sums / total if total > 0 else pd.Series(1.0 / len(behaviors), index=behaviors)
    return out.rename(context_weights.name)


def behavior_values(
    behavior_weights: pd.Series, seconds: pd.Series, epsilon: float = 0.001, value: str = "paper"
) -> pd.Series:
    """v(b) (Eq. 4): ``paper`` w_{q,b} + epsilon; ``per_second`` (w_{q,b} + epsilon) / t(b),
    as the authors' code did."""
    if value not in VALUES:
        raise ValueError(f"unknown value '{value}'; known: {', '.join(VALUES)}")
    if not epsilon >= 0:
        raise ValueError(f"epsilon must be >= 0, got {epsilon}")
    values = behavior_weights.astype(float) + epsilon
    if value == "paper":
        return values
    missing = behavior_weights.index.difference(seconds.index)
    if len(missing):
        raise ValueError(f"no time in seconds for behaviors {list(missing)}")
    t = seconds[behavior_weights.index].astype(float)
    if not (t > 0).all():
        raise ValueError("behavior times must be > 0")
    return values / t


def long_table(cases: list[tuple[tuple, pd.Index, dict]], keys: tuple[str, ...], label: str) -> pd.DataFrame:
    """The surrogate stage's long tables, built once from arrays instead of one small
    frame per case: ``cases`` are (key values, labels, {column: values}); the columns are
    ``keys`` (each case's key repeated over its labels; text as Python strings, numbers
    and flags as numpy gives them), ``label`` (the labels), then the value columns."""
    sizes = [len(labels) for _, labels, _ in cases]
    columns = {}
    for name, values in zip(keys, zip(*(key for key, _, _ in cases)), strict=True):
        array = np.array(values)
        columns[name] = np.repeat(array.astype(object) if array.dtype.kind == "U" else array, sizes)
    columns[label] = np.concatenate([labels.to_numpy(dtype=object) for _, labels, _ in cases])
    for column in cases[0][2]:
        columns[column] = np.concatenate([values[column] for _, _, values in cases])
    return pd.DataFrame(columns)
