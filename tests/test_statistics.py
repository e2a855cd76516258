"""The statistics of every table (bootstrap intervals, paired Wilcoxon tests, Holm),
the figure bands, and the README's claims block, against scipy and hand cases."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import stats as scipy_stats

from guided_exploration.common.seeding import task_rng
from guided_exploration.results import figures, scoring, stats

ROOT = Path(__file__).resolve().parents[1]
SCORES = np.array([0.12, 0.40, -0.05, 0.33, 0.90, 0.0, 0.25, 0.61])


def test_mean_interval_is_scipys_percentile_bootstrap():
    mean, low, high = stats.mean_interval(SCORES, seed=3, key=("case",))
    expected = scipy_stats.bootstrap(
        (SCORES,),
        np.mean,
        n_resamples=stats.N_RESAMPLES,
        confidence_level=0.95,
        method="percentile",
        vectorized=True,
        rng=task_rng(3, "stats", "mean", "case"),
    ).confidence_interval
    assert mean == pytest.approx(SCORES.mean())
    assert (low, high) == (pytest.approx(expected.low), pytest.approx(expected.high))
    assert SCORES.min() <= low < mean < high <= SCORES.max()
    # Seeded: the same seed and key give the same interval, another seed another one.
    assert stats.mean_interval(SCORES, seed=3, key=("case",)) == (mean, low, high)
    assert stats.mean_interval(SCORES, seed=4, key=("case",)) != (mean, low, high)
    assert stats.mean_interval([0.5, 0.5, 0.5]) == (0.5, 0.5, 0.5)


def test_wilcoxon_matches_scipy_and_the_exact_table():
    # Five positive differences of distinct ranks: exact two-sided p = 2 / 2^5.
    assert stats.wilcoxon_p([1, 2, 3, 4, 5]) == pytest.approx(0.0625)
    d = SCORES - SCORES[::-1] * 0.5
    assert stats.wilcoxon_p(d) == pytest.approx(scipy_stats.wilcoxon(d).pvalue)
    assert stats.wilcoxon_p(np.zeros(6)) == 1.0


@pytest.mark.parametrize(
    "d",
    [
        [0.1, 0.1, -0.2, 0.3, 0.0, 0.2],  # ties and a zero, n = 6
        [0.25, -0.25, 0.25, 0.5, 0.5, -0.75, 0.25, 1.0, 0.0, 0.0, 0.5, -0.25, 0.75],  # n = 13, the largest
        [0.3, -0.1, 0.2, 0.0, 0.4],  # a zero, no tie
        [1 / 3, 1 / 3, 2 / 3, -1 / 3, 1e-13, 0.25, -0.25, 0.5],  # a difference within TIE counts as zero
        [0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, -0.2],  # n = 14: scipy's normal approximation
    ],
)
def test_wilcoxon_exact_permutation_path_is_scipys_p(d):
    """Ties or zeros among at most 13 differences: scipy.stats.wilcoxon's p is its exact
    permutation test, which wilcoxon_p takes vectorised; the same p, to the last bit."""
    x = np.asarray(d, dtype=float)
    expected = scipy_stats.wilcoxon(np.where(np.abs(x) > stats.TIE, x, 0.0), zero_method="wilcox").pvalue
    assert stats.wilcoxon_p(x) == float(expected)


def test_paired_counts_wins_ties_losses():
    result = stats.paired([0.5, 0.2, 0.3, 0.1], [0.1, 0.2, 0.4, 0.0], seed=0)
    assert (result["wins"], result["ties"], result["losses"]) == (2, 1, 1)
    assert result["diff"] == pytest.approx(0.1)
    assert result["ci_low"] <= result["diff"] <= result["ci_high"]


def test_holm_by_hand():
    # sorted 0.01, 0.03, 0.04: x3 = 0.03, x2 = 0.06, x1 = 0.04 -> running max 0.03, 0.06, 0.06
    assert stats.holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    assert stats.holm([0.5, 0.9]) == pytest.approx([1.0, 1.0])


def _table(shift: dict[str, float], n: int = 30, seed: int = 0) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    base = rng.uniform(0.0, 0.5, n)
    rows = []
    for method, delta in shift.items():
        noise = rng.normal(0, 0.02, n) if delta else 0.0
        for budget in (108, 212):
            rows.append(
                pd.DataFrame(
                    {
                        "estimator": method,
                        "budget": float(budget),
                        "predicate": [f"p{i}" for i in range(n)],
                        "kappa": np.clip(base + delta + noise, -1, 1),
                        "kappa_std": 0.1,
                        "kappa_reference": 0.6,
                        "kappa_reference_std": 0.05,
                        "accuracy": 0.7,
                        "f1": 0.5,
                        "repetitions": 10,
                    }
                )
            )
    return pd.concat(rows, ignore_index=True)


def test_every_cell_carries_its_interval_and_comparisons():
    metrics = scoring.summary(_table({"uniform": 0.0, "random": 0.0, "ba": 0.1, "lex": 0.0}), ["estimator", "budget"])
    cell = metrics["ba"]["108"]
    # Descriptions: the difference, its interval, the raw p; no Holm over the table (the plan tests the claims).
    assert set(cell["vs_uniform"]) == {"diff", "ci_low", "ci_high", "p", "wins", "ties", "losses"}
    assert cell["ci_low"] <= cell["kappa"] <= cell["ci_high"]
    assert cell["vs_uniform"]["p"] < 1e-6 and cell["vs_uniform"]["wins"] == 30
    assert "vs_uniform" not in metrics["uniform"]["108"] and "vs_random" in metrics["uniform"]["108"]
    text = "\n".join(scoring.comparison_markdown(metrics, "estimator", ["108", "212"], " s"))
    assert "+0.000 [+0.000, +0.000] p=1 0/30/0" in text  # lex vs uniform: identical scores
    assert "Holm" not in text and "n.s." not in text


def test_figure_bands_stay_inside_kappas_range():
    rows = pd.DataFrame(
        {
            "estimator": ["a", "a", "b"],
            "budget": [1.0, 2.0, 1.0],
            "kappa": [0.95, -0.9, 0.2],
            "kappa_spread": [0.3, 0.4, 0.1],
            "ci_low": [0.9, -0.95, 0.1],
            "ci_high": [1.0, -0.8, 0.3],
        }
    )
    for bands in ("ci", "spread"):
        for points in figures.band_series(rows, "estimator", "budget", "kappa", bands).values():
            for _, mean, low, high in points:
                assert -1.0 <= low <= mean <= high <= 1.0
    spread = figures.band_series(rows, "estimator", "budget", "kappa", "spread")["a"]
    assert spread[0][3] == pytest.approx(1.0) and spread[1][2] == pytest.approx(-1.0)
    with pytest.raises(ValueError, match="bands"):
        figures.band_series(rows, "estimator", "budget", "kappa", "std")


def test_committed_figure_series_bands_stay_in_range():
    for path in sorted((ROOT / "reports").glob("exp*/series.csv")):
        rows = pd.read_csv(path)
        if "ci_low" not in rows:
            continue
        for points in figures.band_series(rows, "estimator", "budget", "kappa", "ci").values():
            assert all(-1.0 <= low <= high <= 1.0 for _, _, low, high in points), path


def test_majority_decisions_by_hand():
    labels = np.array([1, 1, -1, -1, -1])
    folds = ~np.eye(5, dtype=bool)
    # Leaving out a positive leaves 1 positive vs 3 negatives; leaving out a negative 2 vs 2: a tie, negative.
    assert scoring.majority_decisions(labels, folds).tolist() == [-1] * 5
    assert scoring.majority_decisions(np.array([1, 1, 1, -1]), ~np.eye(4, dtype=bool)).tolist() == [1, 1, 1, 1]


def test_readme_quotes_the_generated_claims_table():
    """The README's claims table is reports/claims.md as the claims stage wrote it."""
    readme = (ROOT / "README.md").read_text()
    block = re.search(r"<!-- claims:begin -->\n(.*?)<!-- claims:end -->", readme, re.S)
    assert block, "README.md has no claims block"
    assert block.group(1) == (ROOT / "reports" / "claims.md").read_text()
