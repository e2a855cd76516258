"""The surrogate estimators' interface (Eq. 3-6): their inputs, the base class and its
registry, the check of the ``estimator`` settings, and the behavior level: w_{q,b} from
w_{q,c} and the values v(b) of Eq. 4."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pandas as pd

from guided_exploration.common.errors import DataError
from guided_exploration.common.registry import registering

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
        raise DataError(
            "params.yaml", f"estimator.names: unknown estimator {unknown[0]!r}; known: {', '.join(ESTIMATORS)}"
        )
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
            from sklearn.exceptions import NotFittedError

            raise NotFittedError(f"estimator '{self.name}' is not fitted: call fit(inputs) first")
        return self.inputs_

    def _series(self, q: str, values) -> pd.Series:
        return pd.Series(values, index=self._inputs.context_behavior.index, dtype=float, name=q)

    def _uniform(self, q: str) -> pd.Series:
        return self._series(q, 1.0 / len(self._inputs.context_behavior))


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
    table, behaviors = behavior_weight_rows(aligned(context_weights, context_behavior)[None, :], context_behavior)
    return pd.Series(table[0], index=behaviors, name=context_weights.name)


def behavior_weight_rows(weights: np.ndarray, context_behavior: pd.Series) -> tuple[np.ndarray, pd.Index]:
    """:func:`behavior_weights` of many sets of context weights at once: ``weights``
    [set, context] in the order of ``context_behavior``'s index; returns [set, behavior]
    and the behaviors (in order of first appearance). The floats are those of one set at
    a time: pandas' grouped sum (compensated, context by context) per set, then the sum
    over the behaviors of each set as numpy sums one row."""
    weights = np.asarray(weights, dtype=float)
    if weights.ndim != 2 or weights.shape[1] != len(context_behavior):
        raise ValueError(f"weights must be [set, context] with {len(context_behavior)} contexts, got {weights.shape}")
    if not (np.isfinite(weights) & (weights >= 0)).all():
        raise ValueError("context weights must be finite and >= 0")
    behaviors = pd.Index(pd.unique(context_behavior), name="behavior")
    # One column per set: the grouped sum runs down each column on its own.
    sums = pd.DataFrame(weights.T).groupby(context_behavior.to_numpy()).sum().reindex(behaviors)
    sums = np.ascontiguousarray(sums.to_numpy().T)
    total = sums.sum(axis=1)
    positive = total > 0
    out = np.full(sums.shape, 1.0 / len(behaviors))
    out[positive] = sums[positive] / total[positive, None]
    return out, behaviors


def behavior_values(
    behavior_weights: pd.Series, seconds: pd.Series, epsilon: float = 0.001, value: str = "paper"
) -> pd.Series:
    """v(b) (Eq. 4): ``paper`` w_{q,b} + epsilon; ``per_second`` (w_{q,b} + epsilon) / t(b),
    as the authors' code did."""
    table = behavior_value_rows(
        behavior_weights.to_numpy(dtype=float)[None, :], behavior_weights.index, seconds, epsilon, value
    )
    return pd.Series(table[0], index=behavior_weights.index, name=behavior_weights.name)


def behavior_value_rows(
    weights: np.ndarray, behaviors: pd.Index, seconds: pd.Series, epsilon: float = 0.001, value: str = "paper"
) -> np.ndarray:
    """:func:`behavior_values` of many sets of behavior weights at once: ``weights``
    [set, behavior], the columns ``behaviors``; returns v [set, behavior]."""
    if value not in VALUES:
        raise ValueError(f"unknown value '{value}'; known: {', '.join(VALUES)}")
    if not epsilon >= 0:
        raise ValueError(f"epsilon must be >= 0, got {epsilon}")
    values = np.asarray(weights, dtype=float) + epsilon
    if value == "paper":
        return values
    missing = behaviors.difference(seconds.index)
    if len(missing):
        raise ValueError(f"no time in seconds for behaviors {list(missing)}")
    t = seconds[behaviors].to_numpy(dtype=float)
    if not (t > 0).all():
        raise ValueError("behavior times must be > 0")
    return values / t


def aligned(context_weights: pd.Series, context_behavior: pd.Series) -> np.ndarray:
    """``context_weights`` as floats in the order of ``context_behavior``'s index (a row of
    :func:`behavior_weight_rows`); an error naming the contexts it has no weight for."""
    if context_weights.index.equals(context_behavior.index):
        return context_weights.to_numpy(dtype=float)
    missing = context_behavior.index.difference(context_weights.index)
    if len(missing):
        raise ValueError(f"no weight for contexts {list(missing)}")
    return context_weights[context_behavior.index].to_numpy(dtype=float)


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
