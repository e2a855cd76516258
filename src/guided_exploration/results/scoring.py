"""Scores of held-out decisions, whatever the protocol: one confusion matrix per trial
(Cohen's kappa, the authors' formula, accuracy, F1) and, where the decisions carry their
Eq. 1 vote (``margin``), the AUC of that vote; then per predicate, then the metrics
averaged over predicates as the paper did.

The AUC is a continuous outcome beside kappa: how well the vote ranks the held-out
positives above the negatives, which a decision that flips on few of 16 objects hides.
It is sklearn.metrics.roc_auc_score's value: ties count half, so an all-equal vote (an
empty policy, every weight 0) scores 0.5; a trial with a NaN margin (``majority`` casts
no vote) or a single class among its held-out objects has none (NaN, left out of the
means over repetitions)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from guided_exploration.common import kappa


def scores(decided: pd.DataFrame, trial: list[str]) -> pd.DataFrame:
    """Per trial (the ``trial`` columns, e.g. estimator, budget, predicate, repetition):
    the confusion matrix over the held-out objects and its scores."""
    positive, said = decided["label"] > 0, decided["decision"] > 0
    keys = _categories(decided[trial])
    frame = keys.assign(tp=positive & said, fp=~positive & said, fn=positive & ~said, tn=~positive & ~said)
    if "margin" in decided:
        frame = frame.assign(**_rank_columns(keys.assign(margin=decided["margin"]), trial, positive))
    table = frame.groupby(trial, observed=True, sort=False).sum().reset_index()
    for column in trial:
        if table[column].dtype != decided[column].dtype:
            table[column] = table[column].astype(decided[column].dtype)
    tp, fp, fn, tn = (table[c].to_numpy() for c in ("tp", "fp", "fn", "tn"))
    table["kappa"] = kappa.cohen_kappa_counts(tp, fp, fn, tn)
    table["kappa_reference"] = kappa.reference_kappa_counts(tp, fp, fn, tn)
    table["accuracy"] = (tp + tn) / (tp + fp + fn + tn)
    with np.errstate(invalid="ignore", divide="ignore"):
        table["f1"] = np.where(2 * tp + fp + fn > 0, 2 * tp / (2 * tp + fp + fn), 0.0)
    if "margin" in decided:
        table["auc"] = _auc(table.pop("positive_ranks").to_numpy(), tp + fn, fp + tn, table.pop("no_margin").to_numpy())
    return table


def _categories(keys: pd.DataFrame) -> pd.DataFrame:
    """``keys`` with its text columns as categories: grouped (observed, unsorted), the same
    groups in the same order (of first appearance) as the text, which pandas groups through
    Python objects (exp2's 7.4 million decisions: 2.4 s against 1.1 s)."""
    text = [c for c in keys.columns if pd.api.types.is_string_dtype(keys[c]) and not keys[c].isna().any()]
    return keys.astype(dict.fromkeys(text, "category")) if text else keys


def _rank_columns(decided: pd.DataFrame, trial: list[str], positive: pd.Series) -> dict:
    """Per row, what the AUC of its trial sums: the margin's rank within the trial if the
    row is positive (ties averaged), and whether its margin is missing."""
    ranks = decided.groupby(trial, observed=True, sort=False)["margin"].rank(method="average")
    return {"positive_ranks": ranks.where(positive, 0.0).fillna(0.0), "no_margin": decided["margin"].isna()}


def _auc(positive_ranks: np.ndarray, n_positive: np.ndarray, n_negative: np.ndarray, missing: np.ndarray) -> np.ndarray:
    """The AUC as the Mann-Whitney U of the positives over n_positive x n_negative: the
    value roc_auc_score gives (ties half), but for every trial at once from one grouped
    rank: roc_auc_score takes ~3 ms of CPU a call here, ~9 minutes for Exp 2's 172,944
    trials, where the ranks add about 0.05 s per 10,000 trials to the scores."""
    with np.errstate(invalid="ignore", divide="ignore"):
        u = positive_ranks - n_positive * (n_positive + 1) / 2.0
        auc = u / (n_positive * n_negative)
    return np.where((missing > 0) | (n_positive == 0) | (n_negative == 0), np.nan, auc)


def per_predicate(per_trial: pd.DataFrame, group: list[str], repetition: str) -> pd.DataFrame:
    """Per ``group`` (e.g. estimator, budget, predicate): means over the repetitions and
    the std of kappa (and of the AUC where the trials have one; a NaN AUC is left out)."""
    auc = {"auc": ("auc", "mean"), "auc_std": ("auc", "std")} if "auc" in per_trial else {}
    return (
        per_trial.groupby(group, observed=True, sort=False)
        .agg(
            kappa=("kappa", "mean"),
            kappa_std=("kappa", "std"),
            kappa_reference=("kappa_reference", "mean"),
            kappa_reference_std=("kappa_reference", "std"),
            accuracy=("accuracy", "mean"),
            f1=("f1", "mean"),
            **auc,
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


def auc_cell(per_predicate_auc: pd.Series, seed: int = 0, key: tuple = ()) -> dict:
    """``auc``: the mean over predicates of the per-predicate AUC, ``auc_ci_low`` /
    ``auc_ci_high`` its 95% bootstrap interval over predicates (stats.mean_interval),
    ``auc_n_predicates`` the predicates with an AUC; None for a method without a vote
    (``majority``)."""
    from guided_exploration.results import stats

    values = per_predicate_auc.dropna().to_numpy(float)
    if not len(values):
        return {"auc": None, "auc_ci_low": None, "auc_ci_high": None, "auc_n_predicates": 0}
    mean, low, high = stats.mean_interval(values, seed, ("auc", *key))
    return {"auc": mean, "auc_ci_low": low, "auc_ci_high": high, "auc_n_predicates": int(len(values))}


def paired_differences(per_predicate: pd.DataFrame, keys: list[str], value: str, seed: int = 0, baselines=None) -> dict:
    """{(method, level): {baseline: {diff, ci_low, ci_high, n}}}: the mean over the
    predicates both have a ``value`` for of method - baseline at the same level (keys:
    method, level), with its paired bootstrap interval (stats.mean_interval on the
    per-predicate differences); ``baselines`` default stats.BASELINES. Descriptions: no p."""
    from guided_exploration.results import stats

    wide = per_predicate.pivot_table(index="predicate", columns=keys, values=value, aggfunc="mean", observed=True)
    out: dict = {}
    for (name, lvl), column in wide.items():
        label = stats.level(lvl)
        for base in stats.BASELINES if baselines is None else baselines:
            if base == name or (base, lvl) not in wide:
                continue
            d = (column - wide[(base, lvl)]).dropna().to_numpy(float)
            if not len(d):
                continue
            # stats.paired's key: on the primary metric these are the cells' own intervals.
            diff, low, high = stats.mean_interval(d, seed, ("paired", value, name, label, base))
            out.setdefault((str(name), label), {})[base] = {
                "diff": diff,
                "ci_low": low,
                "ci_high": high,
                "n": int(len(d)),
            }
    return out


def summary(per_predicate: pd.DataFrame, keys: list[str], seed: int = 0, primary: str = "kappa") -> dict:
    """metrics.json cells {method: {level: cell}} for the per-predicate table grouped by
    ``keys`` (method, level): :func:`cell`, the 95% bootstrap interval of the mean of
    the ``primary`` metric over predicates, the paired comparisons against the
    baselines (``vs_uniform``, ``vs_random``, where those rows exist) and, where the
    table has an AUC, :func:`auc_cell`."""
    from guided_exploration.results import stats

    if primary not in METRIC_NAMES:
        raise ValueError(f"primary metric must be one of {sorted(METRIC_NAMES)}, got {primary!r}")
    method, level = keys
    statistics = stats.table(per_predicate, method, level, primary, seed)
    aucs = paired_differences(per_predicate, keys, "auc", seed) if "auc" in per_predicate else {}
    metrics: dict = {}
    for (name, lvl), group in per_predicate.groupby(keys, observed=True, sort=False):
        label = stats.level(lvl)
        entry = cell(group)
        st = statistics[str(name)][label]
        entry.update(primary=primary, ci_low=st["ci_low"], ci_high=st["ci_high"])
        if "auc" in group:
            entry.update(auc_cell(group["auc"], seed, (name, label)))
            entry.update({f"auc_vs_{base}": c for base, c in aucs.get((str(name), label), {}).items()})
        entry.update({k: v for k, v in st.items() if k.startswith("vs_")})
        metrics.setdefault(str(name), {})[label] = stats.rounded(entry)
    return metrics


def comparison_markdown(metrics: dict, method: str, levels: list[str], unit: str = "") -> list[str]:
    """Markdown lines: each method against each baseline per level: the mean difference
    [its 95% interval], the raw Wilcoxon p and wins/ties/losses, as descriptions (the
    paper's claims are tested in reports/claims.md)."""
    from guided_exploration.results import stats

    baselines = [
        b for b in stats.BASELINES if any(f"vs_{b}" in c for cells in metrics.values() for c in cells.values())
    ]
    lines = []
    for base in baselines:
        lines += [
            f"Paired against `{base}` over the same predicates, described: mean difference [95% bootstrap interval],"
            " raw Wilcoxon signed-rank p, wins/ties/losses (no test of a claim: those are in reports/claims.md):",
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
                row.append(
                    f"{c['diff']:+.3f} [{c['ci_low']:+.3f}, {c['ci_high']:+.3f}] p={c['p']:.3g} "
                    f"{c['wins']}/{c['ties']}/{c['losses']}"
                )
            lines.append(f"| {name} | " + " | ".join(row) + " |")
        lines.append("")
    return lines


def auc_markdown(metrics: dict, method: str, levels: list[str], unit: str = "", baseline: str = "uniform") -> list[str]:
    """Markdown lines: the AUC per method and level [its 95% interval over predicates] and,
    where there is one, its paired difference from ``baseline`` [95% interval]."""
    lines = [
        "AUC of the Eq. 1 vote (the margin whose sign is the decision) over each trial's held-out objects",
        "(sklearn's roc_auc_score: ties count half, so an all-equal vote such as an empty policy's scores 0.5),",
        "averaged per predicate, then over predicates [95% bootstrap interval]; then the paired difference",
        f"from `{baseline}` [95% interval], a description beside kappa's tests. `majority` casts no vote (-).",
        "",
        f"| {method} | " + " | ".join(f"{lvl}{unit}" for lvl in levels) + " |",
        "|---|" + "---|" * len(levels),
    ]
    for name, cells in metrics.items():
        row = []
        for lvl in levels:
            c = cells.get(lvl, {})
            if c.get("auc") is None:
                row.append("-")
                continue
            text = f"{c['auc']:.3f} [{c['auc_ci_low']:.3f}, {c['auc_ci_high']:.3f}]"
            if f"auc_vs_{baseline}" in c:
                d = c[f"auc_vs_{baseline}"]
                text += f"; {d['diff']:+.3f} [{d['ci_low']:+.3f}, {d['ci_high']:+.3f}]"
            row.append(text)
        lines.append(f"| {name} | " + " | ".join(row) + " |")
    return [*lines, ""]


def majority_decisions(labels: np.ndarray, folds: np.ndarray) -> np.ndarray:
    """The no-skill baseline: each held-out object gets the majority label of its fold's
    training objects (``folds`` [object, training object] bool); a tie is negative, as
    Eq. 1's."""
    positive = (np.asarray(labels) > 0).astype(int)
    folds = np.asarray(folds, dtype=bool)
    n_positive = folds @ positive
    n_negative = folds.sum(axis=1) - n_positive
    return np.where(n_positive > n_negative, 1, -1).astype(np.int8)
