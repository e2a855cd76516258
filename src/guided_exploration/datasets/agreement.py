"""Annotator agreement: Cohen's kappa (common.kappa) between annotators, for labels and behavior marks."""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd

from guided_exploration.common.kappa import cohen_kappa as _kappa  # both unanimous alike: 1.0


def label_agreement(votes: pd.DataFrame) -> float:
    """Mean pairwise Cohen's kappa between annotators who labeled the same objects.

    ``votes`` has columns annotator, object, predicate, vote. Each pair of annotators is
    compared over the (object, predicate) items both labeled; pairs sharing no object
    (different annotator groups) are not compared."""
    table = votes.pivot_table(index=["object", "predicate"], columns="annotator", values="vote", aggfunc="first")
    kappas = []
    for a, b in itertools.combinations(table.columns, 2):
        both = table[[a, b]].dropna()
        if len(both):
            kappas.append(_kappa(both[a].to_numpy(bool), both[b].to_numpy(bool)))
    return float(np.mean(kappas)) if kappas else float("nan")


def behavior_annotators(marks: pd.DataFrame, min_mean_kappa: float) -> pd.DataFrame:
    """Per annotator, the mean pairwise kappa with every other annotator and whether it
    is kept (mean >= ``min_mean_kappa``), as the paper filtered its behavior annotations.

    ``marks`` has columns annotator, predicate, behavior, marked (one row per item)."""
    table = marks.pivot_table(index=["predicate", "behavior"], columns="annotator", values="marked", aggfunc="first")
    table = table.fillna(False).astype(bool)
    names = list(table.columns)
    matrix = np.eye(len(names))
    for i, j in itertools.combinations(range(len(names)), 2):
        matrix[i, j] = matrix[j, i] = _kappa(table.iloc[:, i].to_numpy(), table.iloc[:, j].to_numpy())
    others = len(names) - 1
    mean = (matrix.sum(axis=1) - 1.0) / others if others else np.ones(len(names))
    return pd.DataFrame({"annotator": names, "mean_kappa": mean, "kept": mean >= min_mean_kappa})


def mean_pairwise_kappa(marks: pd.DataFrame, annotators: list) -> float:
    """Mean pairwise Cohen's kappa among ``annotators`` over their behavior marks."""
    subset = marks[marks["annotator"].isin(annotators)]
    table = subset.pivot_table(index=["predicate", "behavior"], columns="annotator", values="marked", aggfunc="first")
    table = table.fillna(False).astype(bool)
    kappas = [_kappa(table[a].to_numpy(), table[b].to_numpy()) for a, b in itertools.combinations(table.columns, 2)]
    return float(np.mean(kappas)) if kappas else float("nan")
