"""The Exp 2 protocol (docs/method.md): leave one predicate out, leave one object out over
O_U, train G_{q,c} on the other objects with the observations the policy yields,
re-estimate w_{q,c} by nested leave-one-object-out, decide the held-out object (Eq. 1).

Nothing here depends on the sampled policy except which (context, number of
observations) each decision reads, so :func:`fold_tables` fits every classifier once per
(predicate, context, n, training objects): a fit on O_U minus {o, i} serves the nested
fold i of outer fold o and the nested fold o of outer fold i. Every trial is then a
lookup (:func:`votes`, :func:`decisions`). :func:`reference_votes` is the straightforward
per-trial evaluator, kept as the correctness reference.

Each decision comes with its margin, the Eq. 1 vote sum_c w_c G_c(o) whose sign it is
(decision.vote; a tie negative), for the AUC beside kappa (scoring.py)."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import numpy as np

from guided_exploration.common.kappa import confusion_counts, weight_counts
from guided_exploration.method.classifiers import ClassifierSpec, KernelCache, fit_predict
from guided_exploration.method.decision import combine_vote, sign
from guided_exploration.method.reliability import observation_rows


@dataclass(frozen=True)
class FoldTables:
    """One test predicate on O_U; arrays indexed [context, n, held-out object], n = 0..N
    (n = 0: the context was not explored, weight and mean 0)."""

    contexts: tuple[str, ...]
    outer_mean: np.ndarray  # G_{q,c}(o): mean +-1 prediction over o's first n observations
    nested_kappa: np.ndarray  # w_{q,c} re-estimated by nested leave-one-object-out on O_U - {o}
    # [context, n, held-out object, k]: the +-1 prediction of o's k-th observation (k < n)
    # by the classifier trained on n observations per object (adaptive.py reads them one by one).
    outer_predictions: np.ndarray | None = None

    @property
    def n_trials(self) -> int:
        return self.outer_mean.shape[1] - 1


def _nested_counts(cache: KernelCache, labels: np.ndarray, n_trials: int, n: int) -> np.ndarray:
    """[4, object]: (tp, fp, fn, tn) of the nested leave-one-object-out of each outer fold
    o (over O_U - {o}, each observation of the first ``n`` predicted separately).

    pair[o, i]: predictions of i's observations by G trained on O_U - {o, i}, one fit
    for both (o, i) and (i, o)."""
    n_objects = len(labels)
    rows = observation_rows((n_objects, n_trials), n)
    others = ~np.eye(n_objects, dtype=bool)
    pair = np.zeros((n_objects, n_objects, n), dtype=np.int8)
    for o in range(n_objects):
        for i in range(o + 1, n_objects):
            keep = others[o] & others[i]
            predicted = cache.fit_predict(
                rows[keep].ravel(), np.repeat(labels[keep], n), np.concatenate([rows[o], rows[i]])
            )
            pair[i, o], pair[o, i] = predicted[:n], predicted[n:]
    positive = (labels > 0)[None, :, None]
    said = pair > 0
    inside = others[:, :, None]
    return np.stack(
        [
            (positive & said & inside).sum(axis=(1, 2)),
            (~positive & said & inside).sum(axis=(1, 2)),
            (positive & ~said & inside).sum(axis=(1, 2)),
            (~positive & ~said & inside).sum(axis=(1, 2)),
        ]
    )


def _context_tables(cube: np.ndarray, labels: np.ndarray, spec: ClassifierSpec, metric: str):
    n_objects, n_trials, _ = cube.shape
    cache = KernelCache(spec, cube.reshape(n_objects * n_trials, -1))
    outer = np.zeros((n_trials + 1, n_objects))
    nested = np.zeros((n_trials + 1, n_objects))
    predictions = np.zeros((n_trials + 1, n_objects, n_trials), dtype=np.int8)
    others = ~np.eye(n_objects, dtype=bool)
    for n in range(1, n_trials + 1):
        rows = observation_rows((n_objects, n_trials), n)
        for o in range(n_objects):
            keep = others[o]
            predicted = cache.fit_predict(rows[keep].ravel(), np.repeat(labels[keep], n), rows[o])
            outer[n, o] = predicted.mean()
            predictions[n, o, :n] = predicted
        nested[n] = weight_counts(*_nested_counts(cache, labels, n_trials, n), metric=metric)
    return outer, nested, predictions


def fold_tables(
    cubes: dict[str, np.ndarray], labels: np.ndarray, spec: ClassifierSpec, metric: str = "cohen"
) -> FoldTables:
    """Every classifier the protocol can need for one test predicate; ``cubes`` holds per
    context the O_U observations [object, trial, dimension], ``labels`` L(q, o) in +-1;
    ``metric`` the reliability weight (kappa.weight_counts: cohen or reference). The
    reference for method.fits (SideFits.fold_tables), which the evaluate stage reads."""
    parts = [_context_tables(cube, labels, spec, metric) for cube in cubes.values()]
    return FoldTables(
        contexts=tuple(cubes),
        outer_mean=np.stack([p[0] for p in parts]),
        nested_kappa=np.stack([p[1] for p in parts]),
        outer_predictions=np.stack([p[2] for p in parts]),
    )


def heldout_counts(cubes: dict[str, np.ndarray], labels: np.ndarray, spec: ClassifierSpec) -> np.ndarray:
    """[context, 4, object]: per held-out object o, the confusion counts of q's
    leave-one-object-out over O_U - {o} with all observations: what the oracle may know
    of q without seeing o (its weights equal FoldTables.nested_kappa[:, N, o]). The
    reference for method.fits.nested_counts, which the contexts stage calls."""
    out = []
    for cube in cubes.values():
        n_objects, n_trials, _ = cube.shape
        cache = KernelCache(spec, cube.reshape(n_objects * n_trials, -1))
        out.append(_nested_counts(cache, labels, n_trials, n_trials))
    return np.stack(out)


def votes(
    tables: FoldTables,
    counts: np.ndarray,
    context_behavior: np.ndarray,
    combine: str = "eq1",
    combine_param: float | None = None,
) -> np.ndarray:
    """The Eq. 1 votes (margins) for many trials at once: ``counts`` [..., object, behavior]
    holds how often each policy used each behavior; ``context_behavior`` [context] the
    behavior index of each context; ``combine`` (Eq. 1 by default) as in
    :mod:`guided_exploration.method.decision`. Returns votes shaped [..., object]; their sign
    (decision.sign) is the decision."""
    n = np.minimum(counts[..., context_behavior], tables.n_trials)  # [..., object, context]
    n_objects = counts.shape[-2]
    c = np.arange(len(tables.contexts))
    o = np.arange(n_objects)[:, None]
    weights = tables.nested_kappa[c, n, o]
    means = tables.outer_mean[c, n, o]
    return combine_vote(weights, means, combine, combine_param)


def decisions(
    tables: FoldTables,
    counts: np.ndarray,
    context_behavior: np.ndarray,
    combine: str = "eq1",
    combine_param: float | None = None,
) -> np.ndarray:
    """Decisions (+1/-1) shaped [..., object]: the sign of :func:`votes`."""
    return sign(votes(tables, counts, context_behavior, combine, combine_param))


def reference_votes(
    cubes: dict[str, np.ndarray],
    labels: np.ndarray,
    context_behavior: dict[str, str],
    policies: list[tuple[str, ...]],
    spec: ClassifierSpec,
    metric: str = "cohen",
) -> np.ndarray:
    """The per-trial evaluator: for each held-out object o and its policy, fit every
    classifier from raw features, as the protocol reads, and return o's Eq. 1 vote
    (its sign is the decision: :func:`reference_decisions`); ``metric`` as in fold_tables."""
    n_objects = len(labels)
    out = np.empty(n_objects)
    for o, policy in enumerate(policies):
        uses = Counter(policy)
        weights, means = np.zeros(len(cubes)), np.zeros(len(cubes))
        train = [j for j in range(n_objects) if j != o]
        for ci, (context, cube) in enumerate(cubes.items()):
            n = min(uses[context_behavior[context]], cube.shape[1])
            if n == 0:
                continue
            d = cube.shape[2]
            means[ci] = fit_predict(
                spec, cube[train, :n].reshape(-1, d), np.repeat(labels[train], n), cube[o, :n]
            ).mean()
            truth, predicted = [], []
            for i in train:
                inner = [j for j in train if j != i]
                predicted.append(
                    fit_predict(spec, cube[inner, :n].reshape(-1, d), np.repeat(labels[inner], n), cube[i, :n])
                )
                truth.append(np.full(n, labels[i]))
            counts = confusion_counts(np.concatenate(truth), np.concatenate(predicted))
            weights[ci] = float(weight_counts(*counts, metric=metric))
        out[o] = combine_vote(weights[None], means[None], spec.combine, spec.combine_param)[0]
    return out


def reference_decisions(
    cubes: dict[str, np.ndarray],
    labels: np.ndarray,
    context_behavior: dict[str, str],
    policies: list[tuple[str, ...]],
    spec: ClassifierSpec,
    metric: str = "cohen",
) -> np.ndarray:
    """The per-trial evaluator's decisions (+1/-1): the sign of :func:`reference_votes`."""
    return sign(reference_votes(cubes, labels, context_behavior, policies, spec, metric))
