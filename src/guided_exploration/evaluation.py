"""The Exp 2 protocol (METHOD.md): leave one predicate out, leave one object out over
O_U, train G_{q,c} on the other objects with the observations the policy yields,
re-estimate w_{q,c} by nested leave-one-object-out, decide the held-out object (Eq. 1).

Nothing here depends on the sampled policy except which (context, number of
observations) each decision reads, so :func:`fold_tables` fits every classifier once per
(predicate, context, n, training objects): a fit on O_U minus {o, i} serves the nested
fold i of outer fold o and the nested fold o of outer fold i. Every trial is then a
lookup (:func:`decisions`). :func:`reference_decisions` is the straightforward per-trial
evaluator, kept as the correctness reference."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import numpy as np

from .classifiers import ClassifierSpec, KernelCache, fit_predict
from .combine import combine_decide
from .kappa import cohen_kappa_counts, confusion_counts
from .reliability import observation_rows


@dataclass(frozen=True)
class FoldTables:
    """One test predicate on O_U; arrays indexed [context, n, held-out object], n = 0..N
    (n = 0: the context was not explored, weight and mean 0)."""

    contexts: tuple[str, ...]
    outer_mean: np.ndarray  # G_{q,c}(o): mean +-1 prediction over o's first n observations
    nested_kappa: np.ndarray  # w_{q,c} re-estimated by nested leave-one-object-out on O_U \ {o}
    oracle: np.ndarray  # [context] kappa of leave-one-object-out over O_U with all observations

    @property
    def n_trials(self) -> int:
        return self.outer_mean.shape[1] - 1


def _context_tables(cube: np.ndarray, labels: np.ndarray, spec: ClassifierSpec):
    n_objects, n_trials, _ = cube.shape
    cache = KernelCache(spec, cube.reshape(n_objects * n_trials, -1))
    outer = np.zeros((n_trials + 1, n_objects))
    nested = np.zeros((n_trials + 1, n_objects))
    oracle_predictions = None
    others = ~np.eye(n_objects, dtype=bool)
    for n in range(1, n_trials + 1):
        rows = observation_rows((n_objects, n_trials), n)
        predictions = []
        for o in range(n_objects):
            keep = others[o]
            predicted = cache.fit_predict(rows[keep].ravel(), np.repeat(labels[keep], n), rows[o])
            outer[n, o] = predicted.mean()
            predictions.append(predicted)
        if n == n_trials:
            oracle_predictions = np.concatenate(predictions)
        # pair[o, i]: predictions of i's observations by G trained on O_U \ {o, i}
        pair = np.zeros((n_objects, n_objects, n), dtype=np.int8)
        for o in range(n_objects):
            for i in range(o + 1, n_objects):
                keep = others[o] & others[i]
                predicted = cache.fit_predict(
                    rows[keep].ravel(), np.repeat(labels[keep], n), np.concatenate([rows[o], rows[i]])
                )
                pair[i, o], pair[o, i] = predicted[:n], predicted[n:]
        # Nested fold of outer fold o: every i != o, each of its n observations.
        positive = (labels > 0)[None, :, None]
        said = pair > 0
        inside = others[:, :, None]
        tp = (positive & said & inside).sum(axis=(1, 2))
        fp = (~positive & said & inside).sum(axis=(1, 2))
        fn = (positive & ~said & inside).sum(axis=(1, 2))
        tn = (~positive & ~said & inside).sum(axis=(1, 2))
        nested[n] = np.maximum(0.0, cohen_kappa_counts(tp, fp, fn, tn))
    truth = np.repeat(labels, n_trials)
    oracle = max(0.0, float(cohen_kappa_counts(*confusion_counts(truth, oracle_predictions))))
    return outer, nested, oracle


def fold_tables(cubes: dict[str, np.ndarray], labels: np.ndarray, spec: ClassifierSpec) -> FoldTables:
    """Every classifier the protocol can need for one test predicate; ``cubes`` holds per
    context the O_U observations [object, trial, dimension], ``labels`` L(q, o) in +-1."""
    parts = [_context_tables(cube, labels, spec) for cube in cubes.values()]
    return FoldTables(
        contexts=tuple(cubes),
        outer_mean=np.stack([p[0] for p in parts]),
        nested_kappa=np.stack([p[1] for p in parts]),
        oracle=np.array([p[2] for p in parts]),
    )


def decisions(
    tables: FoldTables, counts: np.ndarray, context_behavior: np.ndarray, combine: str = "eq1", combine_param: float | None = None
) -> np.ndarray:
    """Decisions for many trials at once: ``counts`` [..., object, behavior] holds how often
    each policy used each behavior; ``context_behavior`` [context] the behavior index of
    each context; ``combine`` (Eq. 1 by default) as in :mod:`guided_exploration.combine`.
    Returns decisions shaped [..., object]."""
    n = np.minimum(counts[..., context_behavior], tables.n_trials)  # [..., object, context]
    n_objects = counts.shape[-2]
    c = np.arange(len(tables.contexts))
    o = np.arange(n_objects)[:, None]
    weights = tables.nested_kappa[c, n, o]
    means = tables.outer_mean[c, n, o]
    return combine_decide(weights, means, combine, combine_param)


def reference_decisions(
    cubes: dict[str, np.ndarray],
    labels: np.ndarray,
    context_behavior: dict[str, str],
    policies: list[tuple[str, ...]],
    spec: ClassifierSpec,
) -> np.ndarray:
    """The per-trial evaluator: for each held-out object o and its policy, fit every
    classifier from raw features, as the protocol reads."""
    n_objects = len(labels)
    out = np.empty(n_objects, dtype=np.int8)
    for o, policy in enumerate(policies):
        uses = Counter(policy)
        weights, means = np.zeros(len(cubes)), np.zeros(len(cubes))
        train = [j for j in range(n_objects) if j != o]
        for ci, (context, cube) in enumerate(cubes.items()):
            n = min(uses[context_behavior[context]], cube.shape[1])
            if n == 0:
                continue
            d = cube.shape[2]
            means[ci] = fit_predict(spec, cube[train, :n].reshape(-1, d), np.repeat(labels[train], n), cube[o, :n]).mean()
            truth, predicted = [], []
            for i in train:
                inner = [j for j in train if j != i]
                predicted.append(fit_predict(spec, cube[inner, :n].reshape(-1, d), np.repeat(labels[inner], n), cube[i, :n]))
                truth.append(np.full(n, labels[i]))
            counts = confusion_counts(np.concatenate(truth), np.concatenate(predicted))
            weights[ci] = max(0.0, float(cohen_kappa_counts(*counts)))
        out[o] = combine_decide(weights[None], means[None], spec.combine, spec.combine_param)[0]
    return out
