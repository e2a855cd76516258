"""Stage report: reports/exp2/metrics.json, the CSV series for DVC plots, Figure 8 and a
markdown summary table, from the per-repetition scores."""

from pathlib import Path

import pandas as pd
from _common import params, run

from guided_exploration import exp2, figures
from guided_exploration.io import atomic_file, write_json, write_text


def main() -> None:
    config = params()
    metrics = exp2.summary(pd.read_parquet("data/processed/exp2/results/per_predicate.parquet"))
    out = Path("reports/exp2")
    write_json(metrics, out / "metrics.json")
    rows = exp2.plot_rows(metrics)
    with atomic_file(out / "kappa_by_budget.csv") as handle:
        rows.to_csv(handle, index=False)
    value = config["estimator"]["value"]
    figures.lines_with_bands(
        {name: [(b, c["kappa"], c["kappa_spread"]) for b, c in zip(g["budget"], g.to_dict("records"))] for name, g in rows.groupby("estimator", sort=False)},
        Path("reports/figures/exp2_kappa_by_budget.png"),
        f"Exp 2 ({config['protocol']['exp2']['dataset']}): kappa by budget, values '{value}'",
        "time budget per object (s)",
    )
    summary = exp2.summary_markdown(metrics, value)
    write_text(summary, out / "summary.md")
    print(summary)


if __name__ == "__main__":
    run(main)
