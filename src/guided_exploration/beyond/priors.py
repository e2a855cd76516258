"""How well the surrogate estimators' behavior weights agree with the behavior annotators:
the estimators that need no annotator (prior, lex, lex_all, norms, text, ...) against
A(p,b), the fraction of kept annotators who marked behavior b for predicate p.

Per estimator and predicate p (one with a row of A, among the predicates the estimator
scored):

- ``spearman``: Spearman's rank correlation (``scipy.stats.spearmanr``) between
  w_{p,b} and A(p,b) over the behaviors; undefined (None, counted in ``n_undefined``)
  when either is constant over the behaviors (uniform weights; a predicate no annotator
  marked any behavior for, or every one marked all).
- ``top_behavior`` / ``top_marked``: the behavior of largest w_{p,b} and whether the
  annotators marked it (A > 0); with tied top behaviors (np.isclose), the share of them
  that were marked, so uniform weights score the share of marked behaviors.

Over predicates: the mean Spearman over the predicates where it is defined and the
top-marked rate over all, each with the seeded 95% bootstrap interval of the mean
(stats.mean_interval), and the predicates whose weights fell back to uniform. Against
``lex`` (the paper's estimator that needs no annotator), each estimator is paired on
the same predicates (stats.paired: mean difference, its interval, Wilcoxon p, wins /
ties / losses; Holm's adjustment over every comparison of the result).

The weights are the long table the surrogate stage writes
(``data/processed/protocols/<protocol>/surrogate/behavior_values.parquet``). A
per-object estimator (oracle) is read as the mean of its weights over the held-out
objects; a stochastic one (random) is skipped: one draw is noise and the mean of many
is uniform by construction, so it says nothing about agreement (``skipped``).

Read the weights of fidelity ``paper`` (behavior-level kappas; a fallback is uniform over
the behaviors). Under ``authors`` w_{q,b} sums context weights, so uniform context weights
favour look (3 contexts against 2): uniform, and every fallback, then correlate with A
(annotators mark look often) and score top_marked 1."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from guided_exploration.method.surrogate import ESTIMATORS
from guided_exploration.results import stats

REFERENCE = "lex"
COLUMNS = ["estimator", "predicate", "behavior", "weight"]


def annotation_pivot(annotations: pd.DataFrame) -> pd.DataFrame:
    """A(p,b) as predicate x behavior, from the pivot itself or the dataset's long
    ``behavior_annotations`` table [predicate, behavior, score]."""
    if {"predicate", "behavior", "score"} <= set(annotations.columns):
        return annotations.pivot(index="predicate", columns="behavior", values="score")
    return annotations


def _constant(values: np.ndarray) -> bool:
    return bool(np.allclose(values, values[0]))


def predicate_agreement(weights: pd.Series, scores: pd.Series) -> dict:
    """One predicate: ``spearman`` (None when undefined), ``top_behavior`` (the tied top
    behaviors joined by ",") and ``top_marked`` (the share of them with A > 0)."""
    from scipy import stats as scipy_stats

    behaviors = list(weights.index)
    w = weights.to_numpy(dtype=float)
    a = scores.reindex(behaviors).to_numpy(dtype=float)
    if np.isnan(a).any():
        raise ValueError(f"no annotation score for behaviors {[b for b, x in zip(behaviors, a) if math.isnan(x)]}")
    rho = None
    if not (_constant(w) or _constant(a)):
        rho = float(scipy_stats.spearmanr(w, a).statistic)
        rho = rho if math.isfinite(rho) else None
    top = np.isclose(w, w.max())
    return {
        "spearman": rho,
        "top_behavior": ",".join(b for b, t in zip(behaviors, top) if t),
        "top_marked": float((a[top] > 0).mean()),
    }


def _weights(behavior_values: pd.DataFrame, estimator: str) -> pd.DataFrame:
    """predicate x behavior weights of one estimator, the mean over its repetitions and
    held-out objects (one row each for a deterministic estimator)."""
    part = behavior_values[behavior_values["estimator"] == estimator]
    return part.pivot_table(index="predicate", columns="behavior", values="weight", aggfunc="mean", observed=True)


def _interval(values: list[float], seed: int, key: tuple) -> tuple[float | None, float | None, float | None]:
    if not values:
        return None, None, None
    return stats.mean_interval(np.asarray(values, dtype=float), seed, key)


def agreement(behavior_values: pd.DataFrame, annotations: pd.DataFrame, estimators: list[str], seed: int = 0) -> dict:
    """{estimator: {spearman_mean, spearman_ci_low, spearman_ci_high, top_marked_rate,
    top_marked_ci_low, top_marked_ci_high, n_predicates, n_undefined, fallbacks,
    per_predicate: {p: {spearman, top_behavior, top_marked}}, vs_lex: {spearman,
    top_marked}}, plus "skipped": {estimator: why}} (module doc). ``behavior_values``:
    the surrogate stage's long table (columns estimator, predicate, behavior, weight,
    and fallback when known); ``annotations``: A(p,b), predicate x behavior (or the long
    table). An estimator of ``estimators`` absent from the table is skipped and said."""
    missing = [c for c in COLUMNS if c not in behavior_values.columns]
    if missing:
        raise ValueError(f"behavior_values lacks column {missing[0]!r}")
    scores = annotation_pivot(annotations)
    present = set(behavior_values["estimator"].astype(str).unique())
    out: dict = {}
    skipped: dict[str, str] = {}
    per_estimator: dict[str, dict[str, dict]] = {}
    for name in estimators:
        cls = ESTIMATORS.get(name)
        if cls is not None and cls.stochastic:
            skipped[name] = "stochastic: its weights are random draws, not a prior"
            continue
        if name not in present:
            skipped[name] = "not in the behavior values (not run by the protocol)"
            continue
        weights = _weights(behavior_values, name)
        # Behaviors in the annotations' order (ties read in that order), any other after.
        weights = weights[
            [b for b in scores.columns if b in weights.columns]
            + [b for b in weights.columns if b not in scores.columns]
        ]
        predicates = [p for p in weights.index if p in scores.index and scores.loc[p].notna().any()]
        rows = {p: predicate_agreement(weights.loc[p].dropna(), scores.loc[p]) for p in predicates}
        per_estimator[name] = rows
        rhos = [r["spearman"] for r in rows.values() if r["spearman"] is not None]
        marked = [r["top_marked"] for r in rows.values()]
        mean, low, high = _interval(rhos, seed, ("priors", "spearman", name))
        rate, rate_low, rate_high = _interval(marked, seed, ("priors", "top_marked", name))
        fallbacks = 0
        if "fallback" in behavior_values.columns:
            part = behavior_values[
                (behavior_values["estimator"] == name) & behavior_values["predicate"].isin(predicates)
            ]
            fallbacks = int(part.groupby("predicate", observed=True)["fallback"].any().sum())
        out[name] = {
            "spearman_mean": mean,
            "spearman_ci_low": low,
            "spearman_ci_high": high,
            "top_marked_rate": rate,
            "top_marked_ci_low": rate_low,
            "top_marked_ci_high": rate_high,
            "n_predicates": len(rows),
            "n_undefined": len(rows) - len(rhos),
            "fallbacks": fallbacks,
            "per_predicate": rows,
        }
    comparisons = []
    if REFERENCE in per_estimator:
        reference = per_estimator[REFERENCE]
        for name, rows in per_estimator.items():
            if name == REFERENCE:
                continue
            out[name]["vs_lex"] = {}
            for metric in ("spearman", "top_marked"):
                both = [
                    p
                    for p in rows
                    if p in reference and rows[p][metric] is not None and reference[p][metric] is not None
                ]
                if not both:
                    continue
                result = stats.paired(
                    [rows[p][metric] for p in both],
                    [reference[p][metric] for p in both],
                    seed,
                    ("priors", metric, name, REFERENCE),
                )
                result["n"] = len(both)
                out[name]["vs_lex"][metric] = result
                comparisons.append(result)
    for result, adjusted in zip(comparisons, stats.holm([c["p"] for c in comparisons])):
        result["p_holm"] = float(adjusted)
    out["skipped"] = skipped
    return out


def _cell(mean, low, high) -> str:
    return "-" if mean is None else f"{mean:.3f} [{low:.3f}, {high:.3f}]"


TITLE = "# Agreement of the surrogate behavior weights with the behavior annotators"


def markdown(result: dict, title: str | None = TITLE) -> str:
    """The agreement as a markdown table (one row per estimator) and its comparisons with
    lex, under ``title`` (None: no title line, for a report that gives its own heading)."""
    names = [n for n in result if n != "skipped"]
    lines = [
        *([title, ""] if title else []),
        "Per predicate: Spearman's rho between w_{p,b} and A(p,b) over the behaviors (undefined when",
        "either is constant, e.g. uniform weights), and whether the top-weighted behavior is one the",
        "annotators marked (A > 0; tied top behaviors share the credit). Each cell: the mean over",
        "predicates [its 95% bootstrap interval]; the Spearman mean is over the predicates where it is defined.",
        "",
        "| estimator | Spearman | top marked | predicates | undefined | fell back |",
        "|---|---|---|---|---|---|",
    ]
    for name in names:
        r = result[name]
        lines.append(
            f"| {name} | {_cell(r['spearman_mean'], r['spearman_ci_low'], r['spearman_ci_high'])} | "
            f"{_cell(r['top_marked_rate'], r['top_marked_ci_low'], r['top_marked_ci_high'])} | "
            f"{r['n_predicates']} | {r['n_undefined']} | {r['fallbacks']} |"
        )
    paired = [(n, result[n]["vs_lex"]) for n in names if result[n].get("vs_lex")]
    if paired:
        lines += [
            "",
            f"Against `{REFERENCE}` on the same predicates: mean difference [95% interval], Wilcoxon p (Holm), "
            "wins/ties/losses.",
            "",
            "| estimator | Spearman | top marked |",
            "|---|---|---|",
        ]
        for name, vs in paired:
            cells = []
            for metric in ("spearman", "top_marked"):
                c = vs.get(metric)
                cells.append(
                    "-"
                    if c is None
                    else f"{c['diff']:+.3f} [{c['ci_low']:+.3f}, {c['ci_high']:+.3f}], p = {c['p_holm']:.3g}, "
                    f"{c['wins']}/{c['ties']}/{c['losses']} (n = {c['n']})"
                )
            lines.append(f"| {name} | " + " | ".join(cells) + " |")
    if result.get("skipped"):
        lines += ["", "Not scored: " + "; ".join(f"`{n}` ({why})" for n, why in result["skipped"].items()) + "."]
    return "\n".join(lines) + "\n"
