"""Reliability weights w_{p,c}: Cohen's kappa of the context classifier G_{p,c},
estimated by leave-one-object-out at the observation level and clipped at 0."""

from __future__ import annotations

import numpy as np
import pandas as pd
from joblib import Parallel, delayed

from .classifiers import ClassifierSpec, KernelCache
from .datasets import Dataset
from .kappa import cohen_kappa_counts, confusion_counts
from .progress import progress


def observation_rows(cube_shape: tuple[int, int], n: int) -> np.ndarray:
    """Row indices [object, trial] of the first ``n`` trials in a flattened (object, trial) cube."""
    n_objects, n_trials = cube_shape
    return (np.arange(n_objects)[:, None] * n_trials + np.arange(n)[None, :]).astype(np.intp)


def loo_kappa(cache: KernelCache, labels: np.ndarray, n_trials: int, n: int | None = None) -> float:
    """Leave-one-object-out kappa over the objects of ``cache`` (rows object-major,
    ``n_trials`` per object), using each object's first ``n`` observations; clipped at 0."""
    n_objects = len(labels)
    n = n_trials if n is None else n
    rows = observation_rows((n_objects, n_trials), n)
    truth, predicted = [], []
    for o in range(n_objects):
        train = np.delete(rows, o, axis=0).ravel()
        y_train = np.repeat(np.delete(labels, o), n)
        predicted.append(cache.fit_predict(train, y_train, rows[o]))
        truth.append(np.full(n, labels[o]))
    counts = confusion_counts(np.concatenate(truth), np.concatenate(predicted))
    return max(0.0, float(cohen_kappa_counts(*counts)))


def _predicate_weights(cubes: dict[str, np.ndarray], labels: np.ndarray, spec: ClassifierSpec) -> dict[str, float]:
    weights = {}
    for context, cube in cubes.items():
        cache = KernelCache(spec, cube.reshape(-1, cube.shape[2]))
        weights[context] = loo_kappa(cache, labels, cube.shape[1])
    return weights


def label_vector(ds: Dataset, predicate: str, objects: np.ndarray) -> np.ndarray:
    labels = ds.labels[ds.labels["predicate"] == predicate].set_index("object")["label"]
    return labels.reindex(objects).to_numpy(np.int8)


def reliability_weights(
    ds: Dataset, predicates: list[str], objects: np.ndarray, spec: ClassifierSpec, n_jobs: int = 1
) -> pd.DataFrame:
    """w_{p,c} for every predicate (rows) and enabled context (columns), leave-one-object-
    out over ``objects`` with all their observations."""
    contexts = list(ds.contexts.loc[ds.contexts["enabled"], "context"])
    cubes = {c: ds.observations[c].cube(objects) for c in contexts}
    jobs = (delayed(_predicate_weights)(cubes, label_vector(ds, p, objects), spec) for p in predicates)
    rows = Parallel(n_jobs=n_jobs, return_as="generator")(jobs)
    table = pd.DataFrame(list(progress(rows, total=len(predicates), desc="reliability weights")), index=predicates)
    table.index.name = "predicate"
    return table[contexts]
