"""Statistics of a results table: how sure is a mean over predicates, and is a method
better than a baseline on the same predicates?

- :func:`mean_interval`: the mean over predicates with a seeded 95% percentile
  bootstrap interval (``scipy.stats.bootstrap``, resampling predicates). A percentile
  interval of a mean lies between the smallest and the largest value, so an interval
  of kappas never leaves [-1, 1].
- :func:`paired`: a method against a baseline over the same predicates: the mean
  difference, its paired bootstrap interval, the Wilcoxon signed-rank p
  (``scipy.stats.wilcoxon``) and wins / ties / losses.
- :func:`holm`: Holm's step-down adjustment of the p-values of one table.
- :func:`table`: all of it for a per-predicate table, one cell per (method, level)."""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Sequence

import numpy as np
import pandas as pd
from scipy import stats

from .seeding import task_rng

CONFIDENCE = 0.95
N_RESAMPLES = 9999
ALPHA = 0.05
# Two per-predicate scores closer than this are a tie.
TIE = 1e-12
BASELINES = ("uniform", "random")


def _rng(seed: int, *key) -> np.random.Generator:
    return task_rng(int(seed), "stats", *(str(k) for k in key))


def mean_interval(values: Sequence[float], seed: int = 0, key: Iterable = ()) -> tuple[float, float, float]:
    """(mean, ci_low, ci_high) of ``values`` (one per predicate); the interval is the 95%
    percentile bootstrap of the mean, seeded by ``seed`` and ``key``. One value, or
    values all equal, give a zero-width interval."""
    x = np.asarray(values, dtype=float)
    if x.ndim != 1 or not len(x) or not np.isfinite(x).all():
        raise ValueError(f"mean_interval needs finite values, got {x!r}")
    mean = float(x.mean())
    if len(x) < 2 or np.ptp(x) == 0:
        return mean, mean, mean
    result = stats.bootstrap(
        (x,), np.mean, n_resamples=N_RESAMPLES, confidence_level=CONFIDENCE, method="percentile",
        vectorized=True, rng=_rng(seed, "mean", *key),
    )
    low, high = result.confidence_interval
    return mean, float(low), float(high)


# scipy.stats.wilcoxon's own rule: with zeros or ties among at most this many differences
# its p is the exact permutation test over all 2^n sign patterns.
EXACT_PERMUTATION_N = 13


def wilcoxon_p(differences: Sequence[float]) -> float:
    """Two-sided Wilcoxon signed-rank p of paired differences; zero differences are
    dropped (``zero_method='wilcox'``), and all-zero differences give p = 1.

    This is ``scipy.stats.wilcoxon``'s p. Where scipy takes its exact permutation test
    (zeros or ties among at most 13 differences), the same ``stats.permutation_test`` is
    called with a vectorised statistic (:func:`_positive_rank_sum`), all 2^n sign
    patterns at once, instead of scipy's one pattern at a time (0.4 s a call)."""
    d = np.asarray(differences, dtype=float)
    if not np.any(np.abs(d) > TIE):
        return 1.0
    d = np.where(np.abs(d) > TIE, d, 0.0)
    ties = bool((d == 0).any()) or np.unique(np.abs(d)).size < d.size
    if d.size <= EXACT_PERMUTATION_N and ties:
        return float(stats.permutation_test(
            (d,), _positive_rank_sum, permutation_type="samples", vectorized=True, n_resamples=N_RESAMPLES,
            alternative="two-sided", axis=-1,
        ).pvalue)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # scipy warns on small samples
        return float(stats.wilcoxon(d, zero_method="wilcox").pvalue)


def _positive_rank_sum(d: np.ndarray, axis: int = -1) -> np.ndarray:
    """The signed-rank statistic R+ along ``axis``: the ranks of |d| (ties averaged) of
    the positive differences summed, zeros ranked last (so they move no other rank) and
    never counted, as scipy.stats.wilcoxon's ``zero_method='wilcox'`` ranks them."""
    d = np.moveaxis(d, axis, -1)
    ranks = stats.rankdata(np.where(d == 0, np.inf, np.abs(d)), axis=-1)
    return ((d > 0) * ranks).sum(axis=-1)


def paired(method: Sequence[float], baseline: Sequence[float], seed: int = 0, key: Iterable = ()) -> dict:
    """``method`` against ``baseline``, both one score per predicate in the same order:
    ``diff`` (mean of method - baseline), its bootstrap interval ``ci_low``/``ci_high``,
    the Wilcoxon ``p``, and ``wins``/``ties``/``losses`` of the method."""
    a, b = np.asarray(method, dtype=float), np.asarray(baseline, dtype=float)
    if a.shape != b.shape or a.ndim != 1:
        raise ValueError(f"paired scores must be 1-D of equal length, got {a.shape} and {b.shape}")
    d = a - b
    diff, low, high = mean_interval(d, seed, ("paired", *key))
    return {
        "diff": diff,
        "ci_low": low,
        "ci_high": high,
        "p": wilcoxon_p(d),
        "wins": int((d > TIE).sum()),
        "ties": int((np.abs(d) <= TIE).sum()),
        "losses": int((d < -TIE).sum()),
    }


def holm(pvalues: Sequence[float]) -> np.ndarray:
    """Holm's step-down adjusted p-values (monotone, capped at 1), in the input order."""
    p = np.asarray(pvalues, dtype=float)
    m = len(p)
    if not m:
        return p
    order = np.argsort(p, kind="stable")
    adjusted = np.maximum.accumulate((m - np.arange(m)) * p[order])
    out = np.empty(m)
    out[order] = np.minimum(adjusted, 1.0)
    return out


def verdict(comparison: dict, alpha: float = ALPHA) -> str:
    """'better' / 'worse' when the Holm p is at most ``alpha``, else 'not significant'."""
    if comparison["p_holm"] > alpha:
        return "not significant"
    return "better" if comparison["diff"] > 0 else "worse"


def table(
    per_predicate: pd.DataFrame, method: str, level_column: str, value: str = "kappa", seed: int = 0,
    baselines: Sequence[str] = BASELINES,
) -> dict:
    """Statistics of every (method, level) cell of a per-predicate table (columns
    ``method``, ``level_column``, ``predicate`` and ``value``): {method: {level: {"mean",
    "ci_low", "ci_high", "vs_<baseline>": paired(...) + "p_holm"}}}, levels as strings
    (:func:`level`). Comparisons pair the predicates both rows share; Holm's
    adjustment runs over every comparison of the table."""
    wide = per_predicate.pivot_table(index="predicate", columns=[method, level_column], values=value, aggfunc="mean", observed=True)
    out: dict = {}
    comparisons = []
    for (name, lvl), column in wide.items():
        label = level(lvl)
        values = column.dropna()
        mean, low, high = mean_interval(values.to_numpy(), seed, (value, name, label))
        cell = out.setdefault(str(name), {})[label] = {"mean": mean, "ci_low": low, "ci_high": high, "n": int(len(values))}
        for base in baselines:
            if base == name or (base, lvl) not in wide:
                continue
            both = pd.concat([column, wide[(base, lvl)]], axis=1).dropna()
            if len(both) < 1:
                continue
            result = paired(both.iloc[:, 0].to_numpy(), both.iloc[:, 1].to_numpy(), seed, (value, name, label, base))
            cell[f"vs_{base}"] = result
            comparisons.append(result)
    for result, adjusted in zip(comparisons, holm([c["p"] for c in comparisons])):
        result["p_holm"] = float(adjusted)
    return out


def level(value) -> str:
    """A level's key in a :func:`table` (and metrics.json): numbers as ``f"{value:g}"``
    (1.0 and 1 are both "1"), anything else as ``str(value)``."""
    return f"{value:g}" if isinstance(value, (int, float, np.integer, np.floating)) else str(value)


def rounded(tree, digits: int = 6):
    """The same nested dict with floats rounded (for metrics.json)."""
    if isinstance(tree, dict):
        return {k: rounded(v, digits) for k, v in tree.items()}
    if isinstance(tree, float):
        return round(tree, digits)
    return tree
