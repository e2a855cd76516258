"""Reliability weights w_{p,c}: Cohen's kappa of the context classifier G_{p,c} (or the
authors' formula, fidelity ``authors``), estimated by leave-one-object-out at the
observation level and clipped at 0; and the behavior-level kappas built on them."""

from __future__ import annotations

import numpy as np
import pandas as pd
from joblib import Parallel, delayed

from guided_exploration.common.kappa import confusion_counts, weight_counts
from guided_exploration.common.progress import progress
from guided_exploration.datasets import Dataset
from guided_exploration.method.classifiers import ClassifierSpec, KernelCache


def observation_rows(cube_shape: tuple[int, int], n: int) -> np.ndarray:
    """Row indices [object, trial] of the first ``n`` trials in a flattened (object, trial) cube."""
    n_objects, n_trials = cube_shape
    return (np.arange(n_objects)[:, None] * n_trials + np.arange(n)[None, :]).astype(np.intp)


def loo_counts(cache: KernelCache, labels: np.ndarray, n_trials: int, n: int | None = None) -> tuple[int, ...]:
    """(tp, fp, fn, tn) of leave-one-object-out over the objects of ``cache`` (rows
    object-major, ``n_trials`` per object), each observation of the held-out object
    predicted separately, using each object's first ``n`` observations."""
    return tuple(int(x) for x in loo_counts_many(cache, labels[None, :], n_trials, n)[0])


def loo_counts_many(cache: KernelCache, labels: np.ndarray, n_trials: int, n: int | None = None) -> np.ndarray:
    """:func:`loo_counts` of every row of ``labels`` [predicate, object], as [predicate,
    (tp, fp, fn, tn)]: a held-out object's training kernel (its classifiers.Fold) does not
    depend on the labels, so it is built once for every predicate."""
    n_predicates, n_objects = labels.shape
    n = n_trials if n is None else n
    rows = observation_rows((n_objects, n_trials), n)
    predicted = np.empty((n_predicates, n_objects, n), dtype=np.int8)
    for o in range(n_objects):
        predicted[:, o] = cache.predict_each(
            np.delete(rows, o, axis=0).ravel(), rows[o], np.delete(labels, o, axis=1), n
        )
    return np.stack(confusion_counts(np.repeat(labels, n, axis=1), predicted.reshape(n_predicates, -1)), axis=1)


def loo_kappa(
    cache: KernelCache, labels: np.ndarray, n_trials: int, n: int | None = None, metric: str = "cohen"
) -> float:
    """The weight of :func:`loo_counts`: kappa (``metric``, kappa.weight_counts) clipped at 0."""
    return float(weight_counts(*loo_counts(cache, labels, n_trials, n), metric=metric))


COUNTS = ["tp", "fp", "fn", "tn"]


def _predicate_counts(
    cubes: dict[str, np.ndarray], labels: np.ndarray, spec: ClassifierSpec
) -> dict[str, tuple[int, ...]]:
    counts = {}
    for context, cube in cubes.items():
        cache = KernelCache(spec, cube.reshape(-1, cube.shape[2]))
        counts[context] = loo_counts(cache, labels, cube.shape[1])
    return counts


def label_vector(ds: Dataset, predicate: str, objects: np.ndarray) -> np.ndarray:
    labels = ds.labels[ds.labels["predicate"] == predicate].set_index("object")["label"]
    return labels.reindex(objects).to_numpy(np.int8)


def reliability_counts(
    ds: Dataset, predicates: list[str], objects: np.ndarray, spec: ClassifierSpec, n_jobs: int = 1
) -> pd.DataFrame:
    """Long table [predicate, context, tp, fp, fn, tn]: the confusion counts of
    leave-one-object-out over ``objects`` with all their observations, every predicate
    and enabled context."""
    contexts = list(ds.contexts.loc[ds.contexts["enabled"], "context"])
    cubes = {c: ds.observations[c].cube(objects) for c in contexts}
    jobs = (delayed(_predicate_counts)(cubes, label_vector(ds, p, objects), spec) for p in predicates)
    rows = Parallel(n_jobs=n_jobs, return_as="generator")(jobs)
    frames = [
        pd.DataFrame([(p, c, *counts[c]) for c in contexts], columns=["predicate", "context", *COUNTS])
        for p, counts in zip(predicates, progress(rows, total=len(predicates), desc="reliability weights"))
    ]
    return pd.concat(frames, ignore_index=True)


def with_weights(counts: pd.DataFrame, metric: str = "cohen") -> pd.DataFrame:
    """``counts`` with a ``weight`` column: kappa.weight_counts of each row."""
    return counts.assign(weight=weight_counts(*(counts[c].to_numpy() for c in COUNTS), metric=metric))


def reliability_weights(
    ds: Dataset,
    predicates: list[str],
    objects: np.ndarray,
    spec: ClassifierSpec,
    n_jobs: int = 1,
    metric: str = "cohen",
) -> pd.DataFrame:
    """w_{p,c} for every predicate (rows) and enabled context (columns), leave-one-object-
    out over ``objects`` with all their observations."""
    long = with_weights(reliability_counts(ds, predicates, objects, spec, n_jobs), metric)
    table = long.pivot(index="predicate", columns="context", values="weight").loc[predicates]
    return table[list(dict.fromkeys(long["context"]))]


def behavior_kappas(table: pd.DataFrame, context_behavior: pd.Series, keys: list[str]) -> pd.DataFrame:
    """Behavior-level kappas (fidelity ``paper``), as the authors' --use_behavior_decisions
    path builds them (leave_one_out_predicate_exp.py, ``behavior_kappas``/``pbk``): per
    ``keys`` group (e.g. predicate) and behavior b, the confusion matrix
    sum_{c in b} w_{p,c} * CM_{p,c} of b's contexts, weighted by their reliability
    weights, then its Cohen's kappa clipped at 0 (0 when every weight of b is 0).
    ``table`` holds ``keys``, context, weight and the counts; CM_{p,c} counts
    observations (leave-one-object-out, each observation predicted separately).

    Returns ``keys`` x behavior in a wide frame (index ``keys``)."""
    frame = table[table["context"].isin(context_behavior.index)]
    frame = frame.assign(behavior=frame["context"].map(context_behavior))
    weighted = frame[COUNTS].mul(frame["weight"], axis=0).astype(float)
    sums = weighted.groupby([frame[k] for k in keys] + [frame["behavior"]], sort=False).sum()
    total = sums.sum(axis=1).to_numpy()
    value = weight_counts(*(np.where(total > 0, sums[c], 1.0 if c == "tp" else 0.0) for c in COUNTS))
    kappas = pd.Series(np.where(total > 0, value, 0.0), index=sums.index, name="weight")
    wide = kappas.unstack("behavior")
    return wide[list(dict.fromkeys(context_behavior))]
