"""Stage report of the count kind: metrics.json and the markdown summary
(results.count_summary), Figure 2 (by predicate type) and Figure 3 (per predicate at the
smallest N), the plot series, and the setting the claims table files the protocol under."""

from __future__ import annotations

import pandas as pd

from guided_exploration.protocols.base import CLAIMS_NOTE
from guided_exploration.results import claims, count_summary, figures, scoring

# The paper's classifier for Exp 1, which the claims table calls ``reference``.
REFERENCE_CLASSIFIER = {"kernel": "rbf", "C": 1.0, "gamma": "scale"}


def setting(protocol) -> dict:
    """(fidelity, classifier, primary metric) for the claims table."""
    fidelity, classifier = claims.setting(protocol.config, REFERENCE_CLASSIFIER)
    return {"fidelity": fidelity, "classifier": classifier, "primary": protocol.primary}


def run(protocol, per_predicate: pd.DataFrame) -> tuple[dict, dict, str]:
    """(metrics, extra metrics, markdown summary); writes the figures."""
    p = protocol
    threshold = float(p.config.get("kappa_threshold", 0.95))
    types = sorted(set(p.ds.predicate_types.values()))
    primary = p.primary
    metrics, panels = count_summary.summary(per_predicate, types, p.seed, primary, p.bands)
    reach = count_summary.reach(metrics, types, threshold)
    figures.panels(
        panels,
        p.figures / "kappa_by_behaviors.png",
        f"{p.name} ({p.dataset_name}): {scoring.METRIC_NAMES[primary]} by number of behaviors",
        "behaviors N",
        ylabel=scoring.METRIC_NAMES[primary],
        bands=p.bands,
    )
    first = per_predicate[per_predicate["budget"] == min(p.counts)]
    bars = {
        m: dict(zip(g["predicate"], g[primary]))
        for m, g in first.groupby("estimator", sort=False)
        if m == "lex" or m.startswith("lex[") or m == "random"
    }
    figures.grouped_bars(
        bars,
        p.figures / "kappa_n1.png",
        f"{p.name}: {scoring.METRIC_NAMES[primary]} per predicate with N = {min(p.counts)}",
    )
    rows = count_summary.plot_rows(metrics, types, primary)
    n1 = first.pivot(index="predicate", columns="estimator", values=primary)
    sampling = p.setup.sampling_report()
    text = count_summary.markdown(
        f"{p.name} ({p.dataset_name})", primary, metrics, reach, threshold, n1, sampling, types
    )
    text += p.skipped_markdown() + CLAIMS_NOTE
    extra = {
        "series": rows,
        "reach": {"threshold": threshold, "smallest_n": reach},
        "n1": n1,
        "setting": setting(p),
        "sampling": sampling,
        "skipped": p.skipped,
    }
    return metrics, extra, text
