"""Stage report of the budget kind: metrics.json and the markdown summary
(results.budget_summary), Figure 8, the other estimators' figure and the differences
against uniform (results.figures.budget_figures), the plot series, and the setting the
claims table files the protocol under."""

from __future__ import annotations

import pandas as pd

from guided_exploration.protocols.base import CLAIMS_NOTE
from guided_exploration.results import claims, figures, scoring, stats
from guided_exploration.results.budget_summary import plot_rows, summary, summary_markdown

# The paper's classifier for Exp 2, which the claims table calls ``reference``.
REFERENCE_CLASSIFIER = {"kernel": "linear", "C": 1.0, "gamma": "scale"}


def setting(protocol) -> dict:
    """(fidelity, classifier, primary metric) and, on repeated splits, the design: its own
    column in the claims table."""
    fidelity, classifier = claims.setting(protocol.config, REFERENCE_CLASSIFIER)
    design = {"design": f"{len(protocol.splits)} splits"} if protocol.splits else {}
    return {"fidelity": fidelity, "classifier": classifier, "primary": protocol.primary} | design


def count_splits(protocol, metrics: dict, per_predicate: pd.DataFrame) -> None:
    """Each metrics cell with the number of splits and of (predicate, split) pairs scored."""
    for (name, budget), part in per_predicate.groupby(["estimator", "budget"], observed=True, sort=False):
        metrics[str(name)][stats.level(budget)].update(
            splits=len(protocol.splits), predicate_splits=int(part["splits"].sum())
        )


def run(protocol, per_predicate: pd.DataFrame) -> tuple[dict, dict, str]:
    """(metrics, extra metrics, markdown summary); writes the figures."""
    p = protocol
    metrics = summary(per_predicate, p.seed, p.primary)
    if p.splits:
        count_splits(p, metrics, per_predicate)
    rows = plot_rows(metrics)
    value = p.fidelity.value(p.estimator["value"])
    figures.budget_figures(
        rows,
        per_predicate,
        p.figures,
        f"{p.name} ({p.dataset_name}, fidelity {p.fidelity.mode}, values '{value}')",
        p.primary,
        scoring.METRIC_NAMES[p.primary],
        p.bands,
        p.seed,
        figure8_budgets=p.paper_budgets,
    )
    text = (
        summary_markdown(metrics, value, f"{p.name} ({p.dataset_name}, fidelity {p.fidelity.mode})")
        + p.skipped_markdown()
    )
    text += CLAIMS_NOTE
    extra = {
        "series": rows,
        "setting": setting(p),
        "budgets": p.budgets,
        "paper_budgets": p.paper_budgets,
        "skipped": p.skipped,
    }
    if p.splits:
        # A split without a test predicate (a short predicates list) is not run.
        extra["splits"] = {
            "drawn": p.config["splits"]["count"],
            "seed": p.config["splits"].get("seed", 0),
            "count": len(p.splits),
            "test_predicates": {str(s.index): len(setup.test) for s, setup, _ in p.splits},
        }
        text += (
            f"\n{len(p.splits)} seeded O_E / O_U splits (seed {p.config['splits'].get('seed', 0)}); each predicate "
            f"averaged over the splits where it is a test predicate: {int(per_predicate['splits'].min())} to "
            f"{int(per_predicate['splits'].max())} splits per predicate.\n"
        )
    return metrics, extra, text
