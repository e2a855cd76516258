"""Scores of held-out decisions, whatever the protocol: one confusion matrix per trial
(Cohen's kappa, the authors' formula, accuracy, F1), then per predicate, then the
metrics averaged over predicates as the paper did."""

from __future__ import annotations

import numpy as np
import pandas as pd

from . import kappa


def scores(decided: pd.DataFrame, trial: list[str]) -> pd.DataFrame:
    """Per trial (the ``trial`` columns, e.g. estimator, budget, predicate, repetition):
    the confusion matrix over the held-out objects and its scores."""
    positive, said = decided["label"] > 0, decided["decision"] > 0
    frame = decided[trial].assign(tp=positive & said, fp=~positive & said, fn=positive & ~said, tn=~positive & ~said)
    table = frame.groupby(trial, observed=True, sort=False).sum().reset_index()
    tp, fp, fn, tn = (table[c].to_numpy() for c in ("tp", "fp", "fn", "tn"))
    table["kappa"] = kappa.cohen_kappa_counts(tp, fp, fn, tn)
    table["kappa_reference"] = kappa.reference_kappa_counts(tp, fp, fn, tn)
    table["accuracy"] = (tp + tn) / (tp + fp + fn + tn)
    with np.errstate(invalid="ignore", divide="ignore"):
        table["f1"] = np.where(2 * tp + fp + fn > 0, 2 * tp / (2 * tp + fp + fn), 0.0)
    return table


def per_predicate(per_trial: pd.DataFrame, group: list[str], repetition: str) -> pd.DataFrame:
    """Per ``group`` (e.g. estimator, budget, predicate): means over the repetitions and the std of kappa."""
    return (
        per_trial.groupby(group, observed=True, sort=False)
        .agg(
            kappa=("kappa", "mean"),
            kappa_std=("kappa", "std"),
            kappa_reference=("kappa_reference", "mean"),
            accuracy=("accuracy", "mean"),
            f1=("f1", "mean"),
            repetitions=(repetition, "nunique"),
        )
        .reset_index()
    )


def cell(predicates: pd.DataFrame) -> dict:
    """One metrics cell from per-predicate rows: means over predicates; kappa_spread is the
    per-predicate std averaged."""
    return {
        "kappa": round(float(predicates["kappa"].mean()), 6),
        "kappa_spread": round(float(predicates["kappa_std"].fillna(0).mean()), 6),
        "kappa_reference": round(float(predicates["kappa_reference"].mean()), 6),
        "accuracy": round(float(predicates["accuracy"].mean()), 6),
        "f1": round(float(predicates["f1"].mean()), 6),
        "n_predicates": int(len(predicates)),
        "repetitions": int(predicates["repetitions"].max()),
    }
