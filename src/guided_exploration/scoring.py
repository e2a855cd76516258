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
            kappa_reference_std=("kappa_reference", "std"),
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
        "kappa_reference_spread": round(float(predicates["kappa_reference_std"].fillna(0).mean()), 6),
        "accuracy": round(float(predicates["accuracy"].mean()), 6),
        "f1": round(float(predicates["f1"].mean()), 6),
        "n_predicates": int(len(predicates)),
        "repetitions": int(predicates["repetitions"].max()),
    }


METRIC_NAMES = {"kappa": "Cohen's kappa", "kappa_reference": "the authors' formula"}


def summary(per_predicate: pd.DataFrame, keys: list[str], seed: int = 0, primary: str = "kappa") -> dict:
    """metrics.json cells {method: {level: cell}} for the per-predicate table grouped by
    ``keys`` (method, level): :func:`cell`, the 95% bootstrap interval of the mean of
    the ``primary`` metric over predicates, and the paired comparisons against the
    baselines (``vs_uniform``, ``vs_random``, where those rows exist)."""
    from . import stats

    if primary not in METRIC_NAMES:
        raise ValueError(f"primary metric must be one of {sorted(METRIC_NAMES)}, got {primary!r}")
    method, level = keys
    statistics = stats.table(per_predicate, method, level, primary, seed)
    metrics: dict = {}
    for (name, lvl), group in per_predicate.groupby(keys, observed=True, sort=False):
        label = stats.level(lvl)
        entry = cell(group)
        st = statistics[str(name)][label]
        entry.update(primary=primary, ci_low=st["ci_low"], ci_high=st["ci_high"])
        entry.update({k: v for k, v in st.items() if k.startswith("vs_")})
        metrics.setdefault(str(name), {})[label] = stats.rounded(entry)
    return metrics


def comparison_markdown(metrics: dict, method: str, levels: list[str], unit: str = "") -> list[str]:
    """Markdown lines: each method against each baseline per level: the mean difference
    [its 95% interval], the Holm-adjusted Wilcoxon p and wins/ties/losses; "n.s." marks
    a Holm p above 0.05."""
    from . import stats

    baselines = [b for b in stats.BASELINES if any(f"vs_{b}" in c for cells in metrics.values() for c in cells.values())]
    lines = []
    for base in baselines:
        lines += [
            f"Paired against `{base}` over the same predicates: difference [95% interval], Holm p, wins/ties/losses"
            " (n.s.: Holm p > 0.05, Wilcoxon signed-rank):",
            "",
            f"| {method} | " + " | ".join(f"{lvl}{unit}" for lvl in levels) + " |",
            "|---|" + "---|" * len(levels),
        ]
        for name, cells in metrics.items():
            if name == base:
                continue
            row = []
            for lvl in levels:
                c = cells.get(lvl, {}).get(f"vs_{base}")
                if c is None:
                    row.append("-")
                    continue
                mark = " n.s." if c["p_holm"] > stats.ALPHA else ""
                row.append(f"{c['diff']:+.3f} [{c['ci_low']:+.3f}, {c['ci_high']:+.3f}] p={c['p_holm']:.3g}{mark} {c['wins']}/{c['ties']}/{c['losses']}")
            lines.append(f"| {name} | " + " | ".join(row) + " |")
        lines.append("")
    return lines


def majority_decisions(labels: np.ndarray, folds: np.ndarray) -> np.ndarray:
    """The no-skill baseline: each held-out object gets the majority label of its fold's
    training objects (``folds`` [object, training object] bool); a tie is negative, as
    Eq. 1's."""
    positive = (np.asarray(labels) > 0).astype(int)
    folds = np.asarray(folds, dtype=bool)
    n_positive = folds @ positive
    n_negative = folds.sum(axis=1) - n_positive
    return np.where(n_positive > n_negative, 1, -1).astype(np.int8)


def margin_auc(decided: pd.DataFrame, trial: list[str]) -> pd.DataFrame:
    """Per trial: the AUC of the vote ``margin`` against the ``label`` over the held-out
    objects, as sklearn.metrics.roc_auc_score gives it (ties count half; an all-equal
    margin gives 0.5), computed for every trial at once as the Mann-Whitney statistic
    (average ranks of the margins within the trial): a call per trial would cost minutes
    on a protocol's half a million trials. A trial with one label only has no AUC (NaN)."""
    positive = decided["label"].to_numpy() > 0
    ranks = decided.groupby(trial, observed=True, sort=False)["margin"].rank(method="average").to_numpy()
    frame = decided[trial].assign(rank=np.where(positive, ranks, 0.0), positives=positive, negatives=~positive)
    table = frame.groupby(trial, observed=True, sort=False).sum().reset_index()
    p, n = table.pop("positives").to_numpy(float), table.pop("negatives").to_numpy(float)
    with np.errstate(invalid="ignore", divide="ignore"):
        table["auc"] = np.where(p * n > 0, (table.pop("rank").to_numpy() - p * (p + 1) / 2) / (p * n), np.nan)
    return table
