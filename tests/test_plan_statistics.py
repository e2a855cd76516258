"""The plan's statistics (one signed-rank test per claim: Hodges-Lehmann shift, its
interval, the p; the equivalence test; the detectable effect) and the verdict rules,
against hand cases, scipy and statsmodels."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats as scipy_stats
from statsmodels.stats.power import TTestPower

from guided_exploration.results import plan, stats


def test_hodges_lehmann_shift_and_interval_by_hand():
    # Walsh averages of 0.1, -0.2, 0.4: -0.2, -0.05, 0.1, 0.1, 0.25, 0.4 -> median 0.1.
    assert stats.signed_rank([0.1, -0.2, 0.4])["estimate"] == pytest.approx(0.1)
    # n = 8: the two-sided 5% critical value of T+ is 3 (P(T+ <= 3) = 5/256, P(T+ <= 4) = 7/256),
    # so the interval runs from the 4th to the 33rd of the 36 Walsh averages. Of 1..8
    # those are 2 (1, 1.5, 2, 2, ...) and 7; the median of the Walsh averages is 4.5.
    result = stats.signed_rank(np.arange(1.0, 9.0))
    assert (result["estimate"], result["ci_low"], result["ci_high"]) == (4.5, 2.0, 7.0)
    assert (result["n"], result["wins"], result["ties"], result["losses"]) == (8, 8, 0, 0)
    assert result["p"] == pytest.approx(2 / 256)
    assert result["sd"] == pytest.approx(np.std(np.arange(1.0, 9.0), ddof=1))
    # n = 6 cannot reach 95% (P(T+ = 0) = 1/64, P(T+ <= 1) = 2/64 > 0.025): the widest interval.
    six = stats.signed_rank([-1.0, 2.0, 3.0, 5.0, 7.0, 11.0])
    assert (six["ci_low"], six["ci_high"]) == (-1.0, 11.0)
    assert (six["wins"], six["ties"], six["losses"]) == (5, 0, 1)


@pytest.mark.parametrize("n", [9, 20, 48])
def test_interval_inverts_the_exact_signed_rank_test(n):
    """The interval is the set of shifts the test does not reject: moving d by a shift just
    inside either end leaves scipy's exact two-sided p above 5%, just outside drops it to 5% or below."""
    d = np.random.default_rng(n).normal(0.05, 0.1, n)
    result = stats.signed_rank(d)
    eps = 1e-9

    def p(shift):
        return scipy_stats.wilcoxon(d - shift, method="exact").pvalue

    assert p(result["ci_low"] + eps) > 0.05 and p(result["ci_high"] - eps) > 0.05
    assert p(result["ci_low"] - eps) <= 0.05 and p(result["ci_high"] + eps) <= 0.05
    assert result["ci_low"] < result["estimate"] < result["ci_high"]


def test_large_samples_take_the_normal_approximation_of_the_critical_rank():
    for n in (51, 80, 200):
        exact = int(np.searchsorted(stats._signed_rank_null_cdf(n), 0.025 - 1e-12))
        assert abs(stats._critical_rank(n, 0.95) - exact) <= 1


def test_signed_rank_p_is_scipys_wilcoxon():
    rng = np.random.default_rng(4)
    d = rng.normal(0.02, 0.1, 48)
    assert stats.signed_rank(d)["p"] == pytest.approx(scipy_stats.wilcoxon(d).pvalue)
    # Zero differences are dropped from the p (zero_method="wilcox") but count as ties.
    with_zeros = np.concatenate([d[:30], np.zeros(18)])
    result = stats.signed_rank(with_zeros)
    assert result["p"] == pytest.approx(scipy_stats.wilcoxon(with_zeros, zero_method="wilcox").pvalue)
    assert result["p"] == stats.wilcoxon_p(with_zeros)
    assert result["ties"] == 18


def test_equivalence_p_is_two_one_sided_scipy_tests():
    rng = np.random.default_rng(5)
    d = rng.normal(0.01, 0.08, 48)
    for margin in (0.02, 0.05, 0.1):
        expected = max(
            scipy_stats.wilcoxon(d + margin, alternative="greater").pvalue,
            scipy_stats.wilcoxon(d - margin, alternative="less").pvalue,
        )
        assert stats.equivalence_p(d, margin) == pytest.approx(expected)
    # By hand: 1..8 within +-10: every d + 10 > 0 and every d - 10 < 0, each one-sided p 1/2^8.
    assert stats.equivalence_p(np.arange(1.0, 9.0), 10.0) == pytest.approx(1 / 256)
    # Within +-0.5 they are not: every d - 0.5 > 0, the "less" test's p is 1.
    assert stats.equivalence_p(np.arange(1.0, 9.0), 0.5) == pytest.approx(1.0)
    # Five identical differences of 0 within +-0.1: five tied ranks, the exact p 1/2^5.
    assert stats.equivalence_p(np.zeros(5), 0.1) == pytest.approx(1 / 32)
    with pytest.raises(ValueError, match="margin"):
        stats.equivalence_p(d, 0.0)


@pytest.mark.parametrize(
    ("sd", "n", "alpha", "sides"),
    [
        (0.1, 48, 0.05, 2),
        (0.2, 10, 0.05, 2),
        (0.157, 48, 0.05 / 5, 2),
        (0.1, 20, 0.05, 1),
        (0.05, 300, 0.01, 2),
    ],
)
def test_detectable_effect_is_statsmodels_ttest_power(sd, n, alpha, sides):
    effect = TTestPower().solve_power(
        effect_size=None, nobs=n, alpha=alpha, power=0.8, alternative="two-sided" if sides == 2 else "larger"
    )
    assert stats.detectable(sd, n, alpha, 0.8, sides) == pytest.approx(effect * sd, rel=1e-4)


@pytest.mark.parametrize(("n", "alpha"), [(4, 0.05 / 5), (3, 0.05 / 6), (2, 0.05)])
def test_detectable_effect_with_few_units(n, alpha):
    """A quick profile's 4 predicates at a 5-claim family's alpha: the search passes shifts
    where scipy's noncentral t cdf is NaN in the far lower tail (statsmodels' solver stops
    short there: 0.359 at n = 4, whose power is 0.77); the shift found has power 0.8 by
    the upper tail alone, the lower one below 1e-6."""
    from scipy import stats as scipy_stats

    shift = stats.detectable(1.0, n, alpha)
    crit, nc = scipy_stats.t.ppf(1 - alpha / 2, n - 1), shift * np.sqrt(n)
    lower = scipy_stats.nct.cdf(-crit, n - 1, nc)
    assert np.isnan(lower) or lower < 1e-6
    assert scipy_stats.nct.sf(crit, n - 1, nc) == pytest.approx(0.8, abs=1e-6)


def test_detectable_effect_by_hand():
    # Large n: the normal approximation (z_0.975 + z_0.8) * sd / sqrt(n) = 2.8016 * 1 / 100.
    assert stats.detectable(1.0, 10_000) == pytest.approx(0.028016, abs=2e-5)
    assert stats.detectable(0.0, 48) == 0.0
    assert stats.detectable(0.1, 1) == float("inf")
    # Four times the units, half the detectable effect (nearly: the t quantiles shrink too).
    assert stats.detectable(0.1, 400) / stats.detectable(0.1, 1600) == pytest.approx(2.0, rel=0.01)


def _noise(n: int, seed: int = 0, sd: float = 0.01) -> np.ndarray:
    return np.random.default_rng(seed).normal(0.0, sd, n)


def test_verdicts_of_a_directional_claim():
    assert plan.assess(0.1 + _noise(48), "greater", 0.05)["verdict"] == plan.SUPPORTED
    assert plan.assess(-0.1 + _noise(48), "greater", 0.05)["verdict"] == plan.CONTRADICTED
    assert plan.assess(-0.1 + _noise(48), "less", 0.05)["verdict"] == plan.SUPPORTED
    assert plan.assess(np.zeros(48), "greater", 0.05)["verdict"] == "equivalent within +-0.05"
    noisy = plan.assess(_noise(6, 1, 0.2), "greater", 0.05)
    assert noisy["verdict"] == f"inconclusive (detectable: {noisy['mde']:.3f})"
    assert noisy["mde"] == pytest.approx(stats.detectable(noisy["sd"], 6))
    assert noisy["mde"] > 0.2
    assert set(noisy) == {
        "estimate",
        "ci_low",
        "ci_high",
        "p",
        "n",
        "wins",
        "ties",
        "losses",
        "sd",
        "p_equivalence",
        "mde",
        "verdict",
    }


def test_verdicts_come_from_the_adjusted_p_when_given():
    clear = 0.1 + _noise(48)
    assert plan.assess(clear, "greater", 0.05, p_adjusted=0.2)["verdict"].startswith("inconclusive")
    small = 0.01 + _noise(48, 2)
    assert plan.assess(small, "greater", 0.05)["verdict"] in (plan.SUPPORTED, "equivalent within +-0.05")
    assert plan.assess(small, "greater", 0.05, p_adjusted=1.0, p_equivalence_adjusted=1.0)["verdict"].startswith(
        "inconclusive"
    )


def test_verdicts_of_an_equivalence_claim():
    assert plan.assess(_noise(48), "equivalent", 0.05)["verdict"] == "equivalent within +-0.05"
    # a better than b: what the claim denies.
    assert plan.assess(0.2 + _noise(48), "equivalent", 0.05)["verdict"] == plan.CONTRADICTED
    # a significantly worse than b is neither what it denies nor equivalence.
    worse = plan.assess(-0.2 + _noise(48), "equivalent", 0.05)
    assert worse["verdict"] == f"inconclusive (detectable: {worse['mde']:.3f})"
    with pytest.raises(ValueError, match="direction"):
        plan.assess(_noise(48), "better", 0.05)
