"""Beyond the paper, on a budget protocol's results (stage ``beyond``): the adaptive
test-time policies against the fixed one (adaptive.py), kappa against the seconds each
actually spends per object; and the ablation table (ablations.py)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from . import stats
from .plotting import pyplot

FIXED = "fixed"


def adaptive_summary(fixed: pd.DataFrame, fixed_seconds: pd.DataFrame, adaptive: pd.DataFrame, seed: int = 0) -> dict:
    """{policy: {estimator: {budget: {kappa, ci_low, ci_high, seconds_per_object,
    n_predicates, vs_fixed}}}}: ``fixed`` the protocol's per-predicate table, ``fixed_seconds``
    its policies [estimator, budget, seconds], ``adaptive`` the adaptive policies'
    per-predicate table (budget.side_per_predicate: [policy, estimator, budget, predicate,
    kappa, ..., seconds]). The interval is the 95% bootstrap of the mean over predicates;
    ``vs_fixed`` pairs the predicates with the fixed policy of the same estimator and
    budget (Holm over all). Every predicate has as many trials, so the mean of its mean
    seconds is the mean over objects."""
    per_predicate = pd.concat([fixed.assign(policy=FIXED), adaptive], ignore_index=True)
    seconds = pd.concat([
        fixed_seconds.groupby(["estimator", "budget"], observed=True)["seconds"].mean().rename("seconds").reset_index().assign(policy=FIXED),
        adaptive.groupby(["policy", "estimator", "budget"], observed=True)["seconds"].mean().rename("seconds").reset_index(),
    ]).set_index(["policy", "estimator", "budget"])["seconds"]
    kappas = per_predicate.set_index(["policy", "estimator", "budget", "predicate"])["kappa"]
    out: dict = {}
    comparisons = []
    estimators = [e for e in pd.unique(adaptive["estimator"])]
    for (policy, estimator, budget), part in per_predicate.groupby(["policy", "estimator", "budget"], sort=False):
        if estimator not in estimators:
            continue
        values = part.set_index("predicate")["kappa"]
        mean, low, high = stats.mean_interval(values.to_numpy(), seed, ("adaptive", policy, estimator, budget))
        cell = {"kappa": mean, "ci_low": low, "ci_high": high, "seconds_per_object": float(seconds.loc[(policy, estimator, budget)]),
                "n_predicates": int(len(values))}
        if policy != FIXED:
            both = pd.concat([values, kappas.loc[(FIXED, estimator, budget)]], axis=1, join="inner")
            cell["vs_fixed"] = stats.paired(both.iloc[:, 0].to_numpy(), both.iloc[:, 1].to_numpy(), seed, ("adaptive", policy, estimator, budget))
            comparisons.append(cell["vs_fixed"])
        out.setdefault(policy, {}).setdefault(estimator, {})[stats.level(budget)] = cell
    for result, adjusted in zip(comparisons, stats.holm([c["p"] for c in comparisons])):
        result["p_holm"] = float(adjusted)
    return stats.rounded(out)


def adaptive_markdown(summary: dict) -> str:
    policies = list(summary)
    estimators = list(summary[FIXED])
    budgets = list(summary[FIXED][estimators[0]])
    lines = [
        "Cohen's kappa [95% interval over predicates] / mean seconds spent per test object; for the adaptive "
        "policies the paired difference from the fixed policy (same estimator, budget; Wilcoxon, Holm over the table).",
        "",
        "| estimator | budget | " + " | ".join(policies) + " |",
        "|---|---|" + "---|" * len(policies),
    ]
    for estimator in estimators:
        for budget in budgets:
            cells = []
            for policy in policies:
                c = summary[policy].get(estimator, {}).get(budget)
                if c is None:
                    cells.append("")
                    continue
                text = f"{c['kappa']:.3f} [{c['ci_low']:.3f}, {c['ci_high']:.3f}] / {c['seconds_per_object']:.1f} s"
                if "vs_fixed" in c:
                    text += f"; {c['vs_fixed']['diff']:+.3f} (p {c['vs_fixed']['p_holm']:.2g})"
                cells.append(text)
            lines.append(f"| {estimator} | {budget} s | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def kappa_vs_seconds(summary: dict, path: Path, title: str) -> None:
    """One panel per estimator: kappa (95% interval) against the seconds spent per
    object, a line per policy, a point per budget."""
    plt = pyplot()
    estimators = list(summary[FIXED])
    columns = min(4, len(estimators))
    rows = int(np.ceil(len(estimators) / columns))
    fig, axes = plt.subplots(rows, columns, figsize=(3.6 * columns, 3.0 * rows), sharex=True, sharey=True, squeeze=False)
    for ax, estimator in zip(axes.ravel(), estimators):
        for policy, marker in zip(summary, "osd^v"):
            cells = summary[policy].get(estimator)
            if not cells:
                continue
            x = np.array([c["seconds_per_object"] for c in cells.values()])
            y = np.array([c["kappa"] for c in cells.values()])
            low = np.array([c["ci_low"] for c in cells.values()])
            high = np.array([c["ci_high"] for c in cells.values()])
            ax.errorbar(x, y, yerr=[y - low, high - y], marker=marker, capsize=2, label=policy)
        ax.set_title(estimator, fontsize=9)
        ax.axhline(0, color="grey", lw=0.5)
        ax.grid(alpha=0.3)
    for ax in axes.ravel()[len(estimators):]:
        ax.axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("seconds spent per object")
    for ax in axes[:, 0]:
        ax.set_ylabel("Cohen's kappa")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def ablation_per_predicate(fixed: pd.DataFrame, variants: pd.DataFrame, base_rows: list[str]) -> pd.DataFrame:
    """The ablation table's input: the protocol's own per-predicate rows of ``base_rows``
    (variant ``base``) and the variants' per-predicate rows (budget.side_per_predicate)."""
    own = fixed[fixed["estimator"].isin(base_rows)].assign(variant="base")
    return own if variants.empty else pd.concat([own, variants], ignore_index=True)
