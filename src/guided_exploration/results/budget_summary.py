"""The budget kind's results (Figure 8's numbers): metrics.json per estimator and budget,
the series for DVC plots and the markdown summary."""

from __future__ import annotations

import pandas as pd

from guided_exploration.results import scoring


def summary(predicates: pd.DataFrame, seed: int = 0, primary: str = "kappa") -> dict:
    """metrics.json from the :func:`per_predicate` table: {estimator: {budget: {kappa,
    kappa_spread, kappa_reference, accuracy, f1, n_predicates, repetitions, primary,
    ci_low, ci_high, vs_uniform, vs_random, auc, auc_ci_low, auc_ci_high,
    auc_n_predicates, auc_vs_uniform, auc_vs_random}}}: the interval is of the mean of the
    ``primary`` metric over predicates, the comparisons pair the same predicates
    (:func:`stats.table`); the AUC's (scoring.auc_cell, scoring.paired_differences) are
    descriptions, None for the majority (it casts no vote)."""
    return scoring.summary(predicates, ["estimator", "budget"], seed, primary)


AUC_COLUMNS = ("auc", "auc_ci_low", "auc_ci_high")


def plot_rows(metrics: dict) -> pd.DataFrame:
    """The metrics as a long CSV series for DVC plots: estimator, budget, ``value`` (the
    primary metric), the metrics, the spread and the interval of the primary metric, the
    AUC and its interval (empty for the majority)."""
    columns = ("kappa", "kappa_reference", "kappa_spread", "kappa_reference_spread", "ci_low", "ci_high", *AUC_COLUMNS)
    rows = [
        {
            "estimator": name,
            "budget": float(budget),
            "value": cell[cell["primary"]],
            **{k: cell.get(k) for k in columns},
        }
        for name, budgets in metrics.items()
        for budget, cell in budgets.items()
    ]
    return pd.DataFrame(rows)


def summary_markdown(metrics: dict, value: str, title: str = "Experiment 2") -> str:
    budgets = sorted({b for cells in metrics.values() for b in cells}, key=float)
    any_cell = next(iter(next(iter(metrics.values())).values()))
    primary = any_cell["primary"]
    name = scoring.METRIC_NAMES[primary]
    other = "kappa_reference" if primary == "kappa" else "kappa"
    lines = [
        f"# {title}: {name} by estimator and budget",
        "",
        f"Behavior values: `{value}`. Each cell: the mean over predicates of the per-predicate mean",
        f"{name} [its 95% bootstrap interval over predicates] / the mean {scoring.METRIC_NAMES[other]}.",
        "Cohen's kappa is the metric; the authors' formula (acc - 1/n)/(1 - 1/n) is what the",
        "published figure plotted. `majority` predicts each fold's training majority (no skill; leaving",
        "one object out shifts the majority against that object's own label, so its Cohen's kappa is below 0);",
        "`oracle_upper` reads the held-out object and is an upper bound, not a method.",
        "",
        "| estimator | " + " | ".join(f"{b} s" for b in budgets) + " |",
        "|---|" + "---|" * len(budgets),
    ]
    for estimator, cells in metrics.items():
        row = [
            f"{cells[b][primary]:.3f} [{cells[b]['ci_low']:.3f}, {cells[b]['ci_high']:.3f}] / {cells[b][other]:.3f}"
            for b in budgets
        ]
        lines.append(f"| {estimator} | " + " | ".join(row) + " |")
    lines += ["", *scoring.comparison_markdown(metrics, "estimator", budgets, " s")]
    if "auc" in any_cell:
        lines += scoring.auc_markdown(metrics, "estimator", budgets, " s")
    lines += ["", f"{any_cell['n_predicates']} test predicates, {any_cell['repetitions']} repetitions."]
    return "\n".join(lines) + "\n"
