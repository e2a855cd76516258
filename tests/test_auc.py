"""The AUC beside kappa: every decision's margin is the Eq. 1 vote it is the sign of (on
the real data, checked against the fold tables context by context), the per-trial AUC is
sklearn's roc_auc_score (hand cases with ties, synthetic and real trials), the majority
has none; and the figures' colours: one per estimator, the same in every figure."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from sklearn.metrics import roc_auc_score

from guided_exploration.method import surrogate
from guided_exploration.method.classifiers import ClassifierSpec
from guided_exploration.method.evaluation import decisions, fold_tables, votes
from guided_exploration.method.reliability import label_vector
from guided_exploration.protocols.budget import evaluate as exp2_evaluate
from guided_exploration.protocols.budget import setup as exp2_setup
from guided_exploration.results import budget_summary as exp2_summary
from guided_exploration.results import figures, scoring
from tests.helpers import categorical

PREDICATES = ["heavy", "red"]
REPETITIONS = 3
TRIAL = ["estimator", "budget", "predicate", "repetition"]


def trials(labels: np.ndarray, margins) -> pd.DataFrame:
    """One trial per column of ``margins`` [object, trial], labels the first column."""
    n_objects, n_trials = np.shape(margins)
    return pd.DataFrame(
        {
            "estimator": "e",
            "budget": 1.0,
            "predicate": "p",
            "repetition": np.repeat(np.arange(n_trials), n_objects),
            "object": np.tile(np.arange(n_objects), n_trials),
            "label": np.tile(labels, n_trials),
            "margin": np.asarray(margins, dtype=np.float32).T.ravel(),
            "decision": np.where(np.asarray(margins).T.ravel() > 0, 1, -1),
        }
    )


def test_auc_by_hand_with_ties():
    labels = np.array([1, 1, -1, -1])
    # Pairs (positive, negative): 0.5 > 0 and > -0.2; 0 = 0 (half); 0 > -0.2: 3.5 of 4.
    table = scoring.scores(
        trials(labels, np.array([[0.5, 0.0, 0.0, -0.2], [0.3] * 4, [-1.0, -2.0, 3.0, 4.0]]).T), TRIAL
    )
    np.testing.assert_allclose(table["auc"], [0.875, 0.5, 0.0])
    assert table["auc"].tolist() == [
        roc_auc_score(labels > 0, m) for m in ([0.5, 0.0, 0.0, -0.2], [0.3] * 4, [-1.0, -2.0, 3.0, 4.0])
    ]
    # A missing margin or a single class: no AUC.
    missing = scoring.scores(trials(labels, np.array([[0.5, np.nan, 0.0, -0.2]]).T), TRIAL)
    single = scoring.scores(trials(np.ones(4, dtype=int), np.array([[0.5, 0.1, 0.0, -0.2]]).T), TRIAL)
    assert np.isnan(missing["auc"]).all() and np.isnan(single["auc"]).all()


def test_auc_is_roc_auc_score_on_many_trials_with_ties():
    rng = np.random.default_rng(4)
    frames = []
    for predicate in range(6):
        n = int(rng.integers(5, 25))
        labels = np.where(rng.random(n) < 0.35, 1, -1)
        labels[:2] = [1, -1]
        margins = np.round(rng.normal(size=(n, 40)) + 0.5 * labels[:, None], 1)  # rounded: many ties
        frames.append(trials(labels, margins).assign(predicate=str(predicate)))
    decided = pd.concat(frames, ignore_index=True)
    table = scoring.scores(decided, TRIAL).set_index(["predicate", "repetition"])
    expected = decided.groupby(["predicate", "repetition"]).apply(lambda t: roc_auc_score(t["label"] > 0, t["margin"]))
    np.testing.assert_allclose(table["auc"].loc[expected.index], expected, rtol=0, atol=1e-12)
    assert table["auc"].between(0, 1).all()


@pytest.fixture(scope="module")
def real(ispy32):
    """Real decisions of the fast evaluator: two test predicates, random use counts per
    (repetition, object) under two budgets' worth of behaviors (the evaluator reads only
    the counts), plus the majority rows."""
    setup = exp2_setup.Setup.of(ispy32, PREDICATES)
    rng = np.random.default_rng(0)
    n_objects, behaviors = len(setup.unexplored), setup.behaviors
    frames = []
    for q in PREDICATES:
        for budget, most in ((20.0, 1), (316.0, 5)):
            rows = REPETITIONS * n_objects
            frame = pd.DataFrame(
                {
                    "estimator": "uniform",
                    "budget": budget,
                    "predicate": q,
                    "repetition": np.repeat(np.arange(REPETITIONS), n_objects).astype(np.int16),
                    "object": np.tile(setup.unexplored, REPETITIONS).astype(np.int16),
                }
            )
            counts = rng.integers(0, most + 1, size=(rows, len(behaviors))) * (rng.random((rows, len(behaviors))) < 0.5)
            for i, b in enumerate(behaviors):
                frame[f"n_{b}"] = counts[:, i]
            frames.append(frame)
    policies = categorical(pd.concat(frames, ignore_index=True).assign(policy="", seconds=0.0, variant=exp2_setup.BASE))
    spec = ClassifierSpec()
    return setup, policies, spec, exp2_evaluate.evaluate(setup, policies, spec, jobs=2)


def test_margin_is_the_vote_each_decision_is_the_sign_of(real):
    setup, policies, spec, decided = real
    ours = decided[decided["estimator"] != "majority"]
    assert ours["margin"].dtype == np.float32 and len(ours) == len(policies)
    np.testing.assert_array_equal(ours["margin"].to_numpy() > 0, ours["decision"].to_numpy() > 0)
    assert (ours["margin"] > 0).any() and (ours["margin"] <= 0).any() and (ours["margin"] == 0).any()
    # Context by context from the fold tables: sum_c w_{q,c}[n_c, o] * G_{q,c}[n_c, o].
    behaviors = setup.behaviors
    context_behavior = np.array([behaviors.index(b) for b in setup.context_behavior])
    for q in PREDICATES[:1]:
        tables = fold_tables(setup.cubes(), label_vector(setup.ds, q, setup.unexplored), spec)
        part = policies[policies["predicate"] == q].sort_values(["budget", "repetition"], kind="stable")
        counts = exp2_evaluate.policy_counts(part, behaviors)
        mine = ours[ours["predicate"] == q].sort_values(["budget", "repetition"], kind="stable")
        o = np.tile(np.arange(len(setup.unexplored)), len(part) // len(setup.unexplored))
        expected = np.zeros(len(part))
        for row in range(len(part)):
            for c, b in enumerate(context_behavior):
                n = min(counts[row, b], tables.n_trials)
                expected[row] += tables.nested_kappa[c, n, o[row]] * tables.outer_mean[c, n, o[row]]
        np.testing.assert_allclose(mine["margin"].to_numpy(), expected.astype(np.float32), rtol=1e-6, atol=1e-7)
        shaped = counts.reshape(-1, len(setup.unexplored), len(behaviors))
        np.testing.assert_array_equal(
            decisions(tables, shaped, context_behavior), np.where(votes(tables, shaped, context_behavior) > 0, 1, -1)
        )


def test_auc_of_real_trials_is_roc_auc_score_and_the_majority_has_none(real):
    decided = real[3]
    per_trial = exp2_evaluate.scores(decided)
    ours = per_trial[per_trial["estimator"] != "majority"].set_index(TRIAL)
    rows = decided[decided["estimator"] != "majority"].groupby(TRIAL, observed=True)
    expected = rows.apply(lambda t: roc_auc_score(t["label"] > 0, t["margin"]))
    np.testing.assert_allclose(ours.loc[expected.index, "auc"], expected, atol=1e-12)
    assert decided.loc[decided["estimator"] == "majority", "margin"].isna().all()
    assert per_trial.loc[per_trial["estimator"] == "majority", "auc"].isna().all()
    per_predicate = exp2_evaluate.per_predicate(per_trial)
    metrics = exp2_summary.summary(per_predicate, seed=0)
    cell = metrics["uniform"]["316"]
    values = per_predicate.loc[(per_predicate["estimator"] == "uniform") & (per_predicate["budget"] == 316.0), "auc"]
    assert cell["auc"] == pytest.approx(values.mean(), abs=1e-6) and cell["auc_n_predicates"] == len(PREDICATES)
    assert 0 <= cell["auc_ci_low"] <= cell["auc"] <= cell["auc_ci_high"] <= 1
    assert metrics["majority"]["316"]["auc"] is None
    text = exp2_summary.summary_markdown(metrics, "paper")
    assert "| majority | - | - |" in text and f"{cell['auc']:.3f} [" in text
    rows = exp2_summary.plot_rows(metrics)
    assert (
        rows.loc[rows["estimator"] == "uniform", "auc"].notna().all()
        and rows.loc[rows["estimator"] == "majority", "auc"].isna().all()
    )


def test_one_colour_per_estimator_the_same_in_every_figure():
    names = [*surrogate.ESTIMATORS, "majority"]
    assert set(names) <= set(figures.COLORS)
    assert len({figures.color(n) for n in names}) == len(names)
    assert not set(figures.SPARE_COLORS) & set(figures.COLORS.values())
    # Fixed, not drawn from a colour cycle: the paper's four, and a name without a colour of its own.
    assert [figures.color(n) for n in ("uniform", "lex", "ba", "ba+lex")] == [
        "#000000",
        "#1f77b4",
        "#2ca02c",
        "#d62728",
    ]
    assert figures.color("lex[glove50]") == figures.color("lex[glove50]") in figures.SPARE_COLORS
    assert set(figures.FIGURE8) <= set(figures.COLORS)


def test_budget_figures_over_a_sweep(tmp_path):
    """Six budgets from 5 to 316 s: Figure 8, the others' figure and the differences
    against uniform are drawn; the differences are the summary's paired comparisons."""
    rng = np.random.default_rng(1)
    budgets = [5.0, 20.0, 60.0, 108.0, 212.0, 316.0]
    names = ["uniform", "lex", "ba", "random", "oracle_upper", "norms"]
    rows = [
        {
            "estimator": e,
            "budget": b,
            "predicate": f"p{i}",
            "kappa": float(np.clip(rng.normal(0.1, 0.2), -1, 1)),
            "kappa_std": 0.1,
            "kappa_reference": 0.5,
            "kappa_reference_std": 0.1,
            "accuracy": 0.7,
            "f1": 0.4,
            "auc": float(rng.uniform(0.3, 0.9)),
            "auc_std": 0.05,
            "repetitions": 2,
        }
        for e in names
        for b in budgets
        for i in range(12)
    ]
    per_predicate = pd.DataFrame(rows)
    metrics = exp2_summary.summary(per_predicate, seed=0)
    folder = tmp_path / "figures"
    figures.budget_figures(exp2_summary.plot_rows(metrics), per_predicate, folder, "sweep", "kappa", "Cohen's kappa")
    for name in ("kappa_by_budget", "kappa_by_budget_others", "differences_vs_uniform"):
        assert (folder / f"{name}.png").stat().st_size > 10_000, name
    # Figure 8 at the paper's three budgets only: a different picture, the others unchanged.
    paper = tmp_path / "paper"
    figures.budget_figures(
        exp2_summary.plot_rows(metrics),
        per_predicate,
        paper,
        "sweep",
        "kappa",
        "Cohen's kappa",
        figure8_budgets=[108, 212, 316],
    )
    assert (paper / "kappa_by_budget.png").read_bytes() != (folder / "kappa_by_budget.png").read_bytes()
    assert (paper / "differences_vs_uniform.png").read_bytes() == (folder / "differences_vs_uniform.png").read_bytes()
    for value, key in (("kappa", "vs_uniform"), ("auc", "auc_vs_uniform")):
        differences = scoring.paired_differences(per_predicate, ["estimator", "budget"], value, baselines=("uniform",))
        series = figures.comparison_series(differences, ["ba", "uniform"], "uniform")
        assert list(series) == ["ba"] and [p[0] for p in series["ba"]] == budgets
        for budget, diff, low, high in series["ba"]:
            cell = metrics["ba"][f"{budget:g}"][key]
            assert (diff, low, high) == (
                pytest.approx(cell["diff"], abs=1e-6),
                pytest.approx(cell["ci_low"], abs=1e-6),
                pytest.approx(cell["ci_high"], abs=1e-6),
            )
    assert "auc_vs_uniform" not in metrics["uniform"]["5"] and metrics["uniform"]["5"]["auc_vs_random"]["n"] == 12
