"""The count kind's results (Figures 2 and 3's numbers): metrics.json per estimator and N
with the per-type means, the smallest N that reaches a threshold, and the markdown summary."""

from __future__ import annotations

import pandas as pd

from guided_exploration.results import figures, scoring, stats


def summary(per_predicate: pd.DataFrame, types: list[str], seed: int, primary: str, bands: str) -> tuple[dict, dict]:
    """(metrics, panels): scoring.summary's cells, each with its mean and interval per
    predicate type (``by_type``, ``by_type_ci``), and per type the curves Figure 2 draws."""
    metrics = scoring.summary(per_predicate, ["estimator", "budget"], seed, primary)
    panels: dict = {t: {} for t in types}
    for (estimator, n), group in per_predicate.groupby(["estimator", "budget"], sort=False):
        entry = metrics[str(estimator)][str(int(n))]
        entry["by_type"] = {}
        for t in types:
            values = group.loc[group["type"] == t, primary]
            mean, low, high = stats.mean_interval(values.to_numpy(), seed, ("type", primary, estimator, int(n), t))
            spread = float(
                group.loc[group["type"] == t, "kappa_std" if primary == "kappa" else "kappa_reference_std"]
                .fillna(0)
                .mean()
            )
            entry["by_type"][t] = round(mean, 6)
            entry.setdefault("by_type_ci", {})[t] = [round(low, 6), round(high, 6)]
            if "[" not in str(estimator):
                low, high = (low, high) if bands == "ci" else (mean - spread, mean + spread)
                panels[t].setdefault(str(estimator), []).append((int(n), mean, *figures.band_limits(mean, low, high)))
    return metrics, panels


def reach(metrics: dict, types: list[str], threshold: float) -> dict:
    """Per estimator and type: the smallest N whose mean exceeds ``threshold`` (None if none)."""
    return {
        estimator: {
            t: next(
                (
                    int(n)
                    for n, cell in sorted(cells.items(), key=lambda kv: int(kv[0]))
                    if cell["by_type"][t] > threshold
                ),
                None,
            )
            for t in types
        }
        for estimator, cells in metrics.items()
    }


def plot_rows(metrics: dict, types: list[str], primary: str) -> pd.DataFrame:
    """The metrics as a long CSV series for DVC plots (``value``: the primary metric)."""
    return pd.DataFrame(
        [
            {
                "estimator": m,
                "budget": int(n),
                "value": c[primary],
                "kappa": c["kappa"],
                "kappa_reference": c["kappa_reference"],
                "kappa_spread": c["kappa_spread"],
                "ci_low": c["ci_low"],
                "ci_high": c["ci_high"],
                **{k: c.get(k) for k in ("auc", "auc_ci_low", "auc_ci_high")},
                **{f"kappa_{t}": c["by_type"][t] for t in types},
            }
            for m, cells in metrics.items()
            for n, c in cells.items()
        ]
    )


def markdown(
    title: str,
    primary: str,
    metrics: dict,
    reach: dict,
    threshold: float,
    n1: pd.DataFrame,
    sampling: dict,
    types: list[str],
) -> str:
    counts = sorted({int(n) for cells in metrics.values() for n in cells})
    name = scoring.METRIC_NAMES[primary]
    lines = [
        f"# {title}: {name} by number of behaviors",
        "",
        "Each cell: the mean over predicates [95% bootstrap interval over predicates]. `lex` is the paper's guided",
        "exploration, `random` its random baseline; `majority`: each run's",
        "explored majority label (no skill); `oracle`: the held-out word's own weights on the explored objects;",
        "`oracle_upper`: its kappas on the test objects themselves (an upper bound, not a method).",
        "",
        "| estimator | " + " | ".join(f"N={n}" for n in counts) + " |",
        "|---|" + "---|" * len(counts),
    ]
    for m, cells in metrics.items():
        lines.append(
            f"| {m} | "
            + " | ".join(
                f"{cells[str(n)][primary]:.3f} [{cells[str(n)]['ci_low']:.2f}, {cells[str(n)]['ci_high']:.2f}]"
                for n in counts
            )
            + " |"
        )
    lines += ["", *scoring.comparison_markdown(metrics, "estimator", [str(n) for n in counts], "")]
    if "auc" in next(iter(next(iter(metrics.values())).values())):
        lines += scoring.auc_markdown(metrics, "estimator", [str(n) for n in counts], baseline="random")
    lines += [
        f"Smallest N with {name} > {threshold} per predicate type:",
        "",
        "| estimator | " + " | ".join(types) + " |",
        "|---|" + "---|" * len(types),
    ]
    for m, row in reach.items():
        lines.append(f"| {m} | " + " | ".join("-" if row[t] is None else str(row[t]) for t in types) + " |")
    lines += [
        "",
        f"Per-predicate {name} at N = {min(counts)}:",
        "",
        "| predicate | " + " | ".join(n1.columns) + " |",
        "|---|" + "---|" * len(n1.columns),
    ]
    for p, row in n1.iterrows():
        lines.append(f"| {p} | " + " | ".join(f"{v:.3f}" for v in row) + " |")
    any_cell = next(iter(next(iter(metrics.values())).values()))
    lines += [
        "",
        f"{any_cell['n_predicates']} predicates, {any_cell['repetitions']} runs; train on each run's explored "
        "objects, test on the others.",
        f"Explored objects: `{sampling['explored_sampling']}` sampling; {sampling['rejected_draws']} draws rejected in "
        f"{sampling['runs_redrawn']} of {sampling['runs']} runs; runs in which some held-out word has fewer than 2 "
        "positives "
        f"or 2 negatives among the explored objects: {sampling['runs_with_a_word_below_2_2']}.",
    ]
    return "\n".join(lines) + "\n"
