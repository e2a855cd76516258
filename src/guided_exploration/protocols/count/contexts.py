"""Stage contexts of the count kind: per repetition, every predicate's reliability weights
on the explored objects (leave one object out) and the test objects' mean predictions.
No classifier depends on which behaviors are chosen, so every G_{p,c} of a repetition is
fit once (:func:`run_tables`) and each (estimator, N) is a lookup."""

from __future__ import annotations

import numpy as np
import pandas as pd
from joblib import Parallel, delayed

from guided_exploration.common import kappa
from guided_exploration.common.progress import progress
from guided_exploration.method.classifiers import ClassifierSpec, KernelCache
from guided_exploration.method.reliability import label_vector, loo_counts_many
from guided_exploration.protocols.count.setup import Setup


def _run_task(cubes: dict[str, np.ndarray], labels: dict[str, np.ndarray], n_explored: int, spec: ClassifierSpec):
    """All classifiers of one run. ``cubes``: per context [object, trial, dim] with the
    explored objects first; ``labels`` per predicate over the same objects."""
    predicates = list(labels)
    n_contexts = len(cubes)
    weights = np.zeros((len(predicates), n_contexts))
    test_kappa = np.zeros((len(predicates), n_contexts))
    n_test = next(iter(cubes.values())).shape[0] - n_explored
    means = np.zeros((len(predicates), n_contexts, n_test))
    explored_labels = np.stack([labels[p][:n_explored] for p in predicates])
    for ci, cube in enumerate(cubes.values()):
        n_objects, n_trials, _ = cube.shape
        explored_cache = KernelCache(spec, cube[:n_explored].reshape(n_explored * n_trials, -1))
        cache = KernelCache(spec, cube.reshape(n_objects * n_trials, -1))
        # One kernel per training subset serves every predicate (classifiers.Fold).
        fold = cache.fold(np.arange(n_explored * n_trials), np.arange(n_explored * n_trials, n_objects * n_trials))
        loo = loo_counts_many(explored_cache, explored_labels, n_trials)
        for pi, p in enumerate(predicates):
            y = labels[p]
            weights[pi, ci] = float(kappa.weight_counts(*(int(x) for x in loo[pi])))
            predicted = cache.predict(fold, np.repeat(y[:n_explored], n_trials))
            means[pi, ci] = predicted.reshape(n_test, n_trials).mean(axis=1)
            truth = np.repeat(y[n_explored:], n_trials)
            test_kappa[pi, ci] = max(0.0, float(kappa.cohen_kappa_counts(*kappa.confusion_counts(truth, predicted))))
    return weights, test_kappa, means


def run_tables(setup: Setup, spec: ClassifierSpec, jobs: int = 1) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Per run: the reliability weights of every predicate on the explored objects
    (``objects`` = explored) and its kappa on the unexplored ones (``objects`` = test,
    the oracle's values), and the mean prediction G_{p,c}(o) for every test object."""
    contexts = list(setup.context_behavior.index)
    tasks = []
    for repetition in range(setup.repetitions):
        explored, test = setup.split(repetition)
        order = np.concatenate([explored, test])
        cubes = {c: setup.ds.observations[c].cube(order) for c in contexts}
        labels = {p: label_vector(setup.ds, p, order) for p in setup.predicates}
        tasks.append((repetition, test, cubes, labels))
    results = Parallel(n_jobs=jobs, return_as="generator")(
        delayed(_run_task)(cubes, labels, setup.n_explored, spec) for _, _, cubes, labels in tasks
    )
    weight_rows, mean_rows = [], []
    for (repetition, test, _, _), (weights, test_kappa, means) in zip(
        tasks, progress(results, total=len(tasks), desc="exp1 runs")
    ):
        for name, table in (("explored", weights), ("test", test_kappa)):
            frame = pd.DataFrame(table, index=setup.predicates, columns=contexts).rename_axis("predicate").reset_index()
            weight_rows.append(
                frame.melt(id_vars="predicate", var_name="context", value_name="weight").assign(
                    repetition=repetition, objects=name
                )
            )
        p, c, o = np.meshgrid(
            np.arange(len(setup.predicates)), np.arange(len(contexts)), np.arange(len(test)), indexing="ij"
        )
        mean_rows.append(
            pd.DataFrame(
                {
                    "repetition": repetition,
                    "predicate": np.array(setup.predicates)[p.ravel()],
                    "context": np.array(contexts)[c.ravel()],
                    "object": test[o.ravel()],
                    "mean": means.ravel(),
                }
            )
        )
    return pd.concat(weight_rows, ignore_index=True), pd.concat(mean_rows, ignore_index=True)


def run(protocol, jobs: int) -> dict[str, pd.DataFrame]:
    """The contexts stage's tables of a count protocol: ``reliability`` and ``test_means``."""
    weights, means = run_tables(protocol.setup, protocol.spec, jobs)
    return {"reliability": weights, "test_means": means}


def known_weights(tables: dict[str, pd.DataFrame]) -> pd.DataFrame:
    """Figure 1b's weights: each predicate's mean over the repetitions of its weights on the explored objects."""
    explored = tables["reliability"][tables["reliability"]["objects"] == "explored"]
    return explored.pivot_table(index="predicate", columns="context", values="weight", aggfunc="mean")
