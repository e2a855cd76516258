"""Statistics of a results table: how sure is a mean over predicates, and is a method
better than a baseline on the same predicates?

- :func:`mean_interval`: the mean over predicates with a seeded 95% percentile
  bootstrap interval (``scipy.stats.bootstrap``, resampling predicates). A percentile
  interval of a mean lies between the smallest and the largest value, so an interval
  of kappas never leaves [-1, 1].
- :func:`paired`: a method against a baseline over the same predicates: the mean
  difference, its paired bootstrap interval, the Wilcoxon signed-rank p
  (``scipy.stats.wilcoxon``) and wins / ties / losses.
- :func:`signed_rank`: one Wilcoxon signed-rank test of paired differences with its own
  Hodges-Lehmann shift and distribution-free interval (the estimate, the interval and
  the p of a claim all come from this one test).
- :func:`equivalence_p`: two one-sided signed-rank tests (TOST) of |shift| < margin.
- :func:`detectable`: the smallest shift a paired test over n units detects with a power.
- :func:`holm`: Holm's step-down adjustment of the p-values of one family.
- :func:`table`: a per-predicate table described (raw p's, no test of a claim), one cell per
  (method, level)."""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Sequence

import numpy as np
import pandas as pd

from guided_exploration.common.seeding import task_rng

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
    from scipy import stats

    x = np.asarray(values, dtype=float)
    if x.ndim != 1 or not len(x) or not np.isfinite(x).all():
        raise ValueError(f"mean_interval needs finite values, got {x!r}")
    mean = float(x.mean())
    if len(x) < 2 or np.ptp(x) == 0:
        return mean, mean, mean
    result = stats.bootstrap(
        (x,),
        np.mean,
        n_resamples=N_RESAMPLES,
        confidence_level=CONFIDENCE,
        method="percentile",
        vectorized=True,
        rng=_rng(seed, "mean", *key),
    )
    low, high = result.confidence_interval
    return mean, float(low), float(high)


# scipy.stats.wilcoxon's own rule: with zeros or ties among at most this many differences
# its p is the exact permutation test over all 2^n sign patterns.
EXACT_PERMUTATION_N = 13


def wilcoxon_p(differences: Sequence[float], alternative: str = "two-sided") -> float:
    """Wilcoxon signed-rank p of paired differences (``alternative`` as scipy's:
    "two-sided", "greater" for a positive shift, "less"); zero differences are dropped
    (``zero_method='wilcox'``), and all-zero differences give p = 1.

    This is ``scipy.stats.wilcoxon``'s p. Where scipy takes its exact permutation test
    (zeros or ties among at most 13 differences), the same ``stats.permutation_test`` is
    called with a vectorised statistic (:func:`_positive_rank_sum`), all 2^n sign
    patterns at once, instead of scipy's one pattern at a time (0.4 s a call)."""
    from scipy import stats

    d = np.asarray(differences, dtype=float)
    if not np.any(np.abs(d) > TIE):
        return 1.0
    d = np.where(np.abs(d) > TIE, d, 0.0)
    ties = bool((d == 0).any()) or np.unique(np.abs(d)).size < d.size
    if d.size <= EXACT_PERMUTATION_N and ties:
        return float(
            stats.permutation_test(
                (d,),
                _positive_rank_sum,
                permutation_type="samples",
                vectorized=True,
                n_resamples=N_RESAMPLES,
                alternative=alternative,
                axis=-1,
            ).pvalue
        )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # scipy warns on small samples
        return float(stats.wilcoxon(d, zero_method="wilcox", alternative=alternative).pvalue)


def _positive_rank_sum(d: np.ndarray, axis: int = -1) -> np.ndarray:
    """The signed-rank statistic R+ along ``axis``: the ranks of |d| (ties averaged) of
    the positive differences summed, zeros ranked last (so they move no other rank) and
    never counted, as scipy.stats.wilcoxon's ``zero_method='wilcox'`` ranks them."""
    from scipy import stats

    d = np.moveaxis(d, axis, -1)
    ranks = stats.rankdata(np.where(d == 0, np.inf, np.abs(d)), axis=-1)
    return ((d > 0) * ranks).sum(axis=-1)


# Up to this many differences the interval's critical value comes from the exact null
# distribution of the signed-rank statistic (scipy's own exact threshold for its p).
EXACT_INTERVAL_N = 50


def _signed_rank_null_cdf(n: int) -> np.ndarray:
    """P(T+ <= t), t = 0..n(n+1)/2, for n untied nonzero differences under no shift: the
    number of subsets of the ranks 1..n summing to t, over 2^n."""
    counts = np.zeros(n * (n + 1) // 2 + 1)
    counts[0] = 1.0
    for r in range(1, n + 1):
        counts[r:] = counts[r:] + counts[:-r].copy()
    return np.cumsum(counts) / 2.0**n


def _critical_rank(n: int, confidence: float) -> int:
    """k such that the interval [W_(k), W_(M+1-k)] of the sorted Walsh averages (1-based,
    M = n(n+1)/2) inverts the two-sided signed-rank test at 1 - ``confidence``. Exact
    (the smallest t with P(T+ <= t) >= alpha/2, as R's wilcox.test) up to
    EXACT_INTERVAL_N, else the normal approximation (Hollander & Wolfe); at least 1, so
    a sample too small for the confidence asked gets the widest interval it has."""
    from scipy import stats

    alpha = 1.0 - confidence
    m = n * (n + 1) // 2
    if n <= EXACT_INTERVAL_N:
        k = int(np.searchsorted(_signed_rank_null_cdf(n), alpha / 2 - 1e-12))
    else:
        z = stats.norm.ppf(1 - alpha / 2)
        k = int(np.round(m / 2 - z * np.sqrt(n * (n + 1) * (2 * n + 1) / 24)))
    return min(max(k, 1), (m + 1) // 2)


def interval_coverage(n: int, confidence: float = CONFIDENCE) -> float:
    """The confidence :func:`signed_rank`'s interval of ``n`` differences really has: the
    exact 1 - 2 P(T+ < k) up to EXACT_INTERVAL_N (below ``confidence`` where n is too
    small to reach it: 75% for 3 differences), else ``confidence``."""
    if n > EXACT_INTERVAL_N:
        return float(confidence)
    return float(1 - 2 * _signed_rank_null_cdf(n)[_critical_rank(n, confidence) - 1])


def signed_rank(differences: Sequence[float], confidence: float = CONFIDENCE) -> dict:
    """One Wilcoxon signed-rank test of paired differences (one per predicate or word):
    ``estimate`` the Hodges-Lehmann shift (the median of the n(n+1)/2 Walsh averages
    (d_i + d_j) / 2, i <= j), ``ci_low``/``ci_high`` the test's own distribution-free
    interval for that shift (the Walsh averages at the critical rank,
    :func:`_critical_rank`), ``p`` its two-sided p (:func:`wilcoxon_p`), ``n``,
    ``wins``/``ties``/``losses`` (signs of d) and ``sd`` (the SD of d, ddof 1). Zero
    differences count in the estimate and the interval (the Walsh averages of all n)
    and are dropped from the p, as scipy's ``zero_method='wilcox'``."""
    d = np.asarray(differences, dtype=float)
    if d.ndim != 1 or not len(d) or not np.isfinite(d).all():
        raise ValueError(f"signed_rank needs finite paired differences, got {d!r}")
    d = np.where(np.abs(d) > TIE, d, 0.0)
    n = len(d)
    i, j = np.triu_indices(n)
    walsh = np.sort((d[i] + d[j]) / 2)
    k = _critical_rank(n, confidence)
    return {
        "estimate": float(np.median(walsh)),
        "ci_low": float(walsh[k - 1]),
        "ci_high": float(walsh[len(walsh) - k]),
        "p": wilcoxon_p(d),
        "n": int(n),
        "wins": int((d > 0).sum()),
        "ties": int((d == 0).sum()),
        "losses": int((d < 0).sum()),
        "sd": float(d.std(ddof=1)) if n > 1 else 0.0,
    }


def equivalence_p(differences: Sequence[float], margin: float) -> float:
    """Two one-sided signed-rank tests (TOST) of |shift| < ``margin``: the larger of the p
    of "d + margin is shifted above 0" and of "d - margin is shifted below 0"; small
    when the shift is shown to lie inside (-margin, margin)."""
    if not margin > 0:
        raise ValueError(f"an equivalence margin must be positive, got {margin!r}")
    d = np.asarray(differences, dtype=float)
    return max(wilcoxon_p(d + margin, "greater"), wilcoxon_p(d - margin, "less"))


def detectable(sd: float, n: int, alpha: float = ALPHA, power: float = 0.8, sides: int = 2) -> float:
    """The smallest mean shift a paired t test over ``n`` units detects with ``power`` at
    level ``alpha`` (``sides`` 1 or 2), given the SD of the paired differences: the
    noncentral t power solved for the shift. The t test stands in for the signed-rank
    test, whose power it approximates (asymptotic relative efficiency 0.955 under
    normal differences). Infinite below two units."""
    from scipy import optimize, special, stats

    if sides not in (1, 2):
        raise ValueError(f"sides must be 1 or 2, got {sides!r}")
    if n < 2:
        return float("inf")
    if sd <= 0:
        return 0.0
    df = n - 1
    crit = stats.t.ppf(1 - alpha / sides, df)

    def cdf(nc: float, x: float) -> float:
        # special.nctdtr, the noncentral t cdf (stats.nct's sf turns NaN far in the tail);
        # with few units and a large shift it too gives NaN at the lower critical value,
        # where the cdf has underflowed (x < 0 < nc): 0 there.
        value = special.nctdtr(df, nc, x)
        return 0.0 if np.isnan(value) and x < 0 < nc else float(value)

    def shortfall(effect: float) -> float:
        nc = effect * np.sqrt(n)
        reached = 1.0 - cdf(nc, crit) + (cdf(nc, -crit) if sides == 2 else 0.0)
        return reached - power

    # The normal approximation's standardised effect, doubled until it is enough.
    high = 2 * (stats.norm.ppf(1 - alpha / sides) + stats.norm.ppf(power)) / np.sqrt(n)
    while shortfall(high) < 0:
        high *= 2
    return float(optimize.brentq(shortfall, 0.0, high, xtol=1e-12)) * float(sd)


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


def table(
    per_predicate: pd.DataFrame,
    method: str,
    level_column: str,
    value: str = "kappa",
    seed: int = 0,
    baselines: Sequence[str] = BASELINES,
) -> dict:
    """Statistics of every (method, level) cell of a per-predicate table (columns
    ``method``, ``level_column``, ``predicate`` and ``value``): {method: {level: {"mean",
    "ci_low", "ci_high", "vs_<baseline>": paired(...)}}}, levels as strings
    (:func:`level`). Comparisons pair the predicates both rows share. They describe the
    table, with raw p's: no adjustment over a table of every method and level, whose
    size says nothing of a claim; the paper's claims are tested by the declared plan
    (:mod:`plan`, the claims stage)."""
    wide = per_predicate.pivot_table(
        index="predicate", columns=[method, level_column], values=value, aggfunc="mean", observed=True
    )
    out: dict = {}
    for (name, lvl), column in wide.items():
        label = level(lvl)
        values = column.dropna()
        mean, low, high = mean_interval(values.to_numpy(), seed, (value, name, label))
        cell = out.setdefault(str(name), {})[label] = {
            "mean": mean,
            "ci_low": low,
            "ci_high": high,
            "n": int(len(values)),
        }
        for base in baselines:
            if base == name or (base, lvl) not in wide:
                continue
            both = pd.concat([column, wide[(base, lvl)]], axis=1).dropna()
            if len(both) < 1:
                continue
            cell[f"vs_{base}"] = paired(
                both.iloc[:, 0].to_numpy(), both.iloc[:, 1].to_numpy(), seed, (value, name, label, base)
            )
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
