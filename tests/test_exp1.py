"""Experiment 1 on the real 36 containers, with few runs."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from sklearn.metrics import roc_auc_score

from guided_exploration.embedding import similarity
from guided_exploration.embedding import vectors as embeddings
from guided_exploration.method.classifiers import ClassifierSpec
from guided_exploration.method.surrogate import values as exp1_values
from guided_exploration.protocols.base import TRIAL
from guided_exploration.protocols.count import contexts as exp1_contexts
from guided_exploration.protocols.count import evaluate as exp1_evaluate
from guided_exploration.protocols.count import policies as exp1_policies
from guided_exploration.protocols.count import setup as exp1_setup
from guided_exploration.results import scoring

# The count kind runs the estimators of estimator.names its dataset supports (icra2014
# has no behavior annotations: no ba, no ba+lex).
ESTIMATORS = ["uniform", "lex", "oracle", "oracle_upper", "random"]


def settings(k: int) -> dict:
    return {"k": k, "epsilon": 0.001, "value": "paper", "ties": "exact"}


RUNS = 3
COLORS = ["brown", "green", "blue"]


@pytest.fixture(scope="module")
def poscos(icra2014) -> pd.DataFrame:
    predicates = list(icra2014.predicates["predicate"])
    vectors, _ = embeddings.predicate_vectors(
        embeddings.load_backend({"backend": "glove50"}, words=predicates), predicates
    )
    return similarity.poscos_matrix(vectors, predicates)


def _protocol(ds, poscos, seed: int, k: int = 7):
    setup = exp1_setup.Setup.of(ds, repetitions=RUNS, n_explored=12, seed=seed)
    weights, means = exp1_contexts.run_tables(setup, ClassifierSpec(kernel="rbf"), jobs=2)
    values = exp1_values.behavior_value_table(setup, weights, {"glove50": poscos}, ESTIMATORS, settings(k))
    policies = exp1_policies.sample_behaviors(setup, values, list(range(1, 12)))
    decided = exp1_evaluate.evaluate(setup, weights, means, policies)
    per_trial = scoring.scores(decided, TRIAL)
    return setup, weights, values, policies, scoring.per_predicate(per_trial, TRIAL[:3], "repetition"), decided, means


@pytest.fixture(scope="module")
def protocol(icra2014, poscos):
    return _protocol(icra2014, poscos, seed=0)


def test_runs_sample_their_own_explored_objects(protocol):
    setup = protocol[0]
    splits = [setup.split(run) for run in range(RUNS)]
    for explored, test in splits:
        assert len(explored) == 12 and len(test) == 24 and not set(explored) & set(test)
    assert not np.array_equal(splits[0][0], splits[1][0])


def test_color_words_learn_from_look(protocol):
    weights = protocol[1]
    known = weights[weights["objects"] == "explored"].groupby(["predicate", "context"])["weight"].mean()
    for color in COLORS:
        assert known[color, "look__color"] > 0.8
        assert known[color, "lift_slow__proprioception"] < 0.2
    assert known["heavy", "lift_slow__proprioception"] > 0.8 and known["heavy", "look__color"] < 0.2


def test_guided_puts_most_mass_on_look_for_a_color_word(icra2014, poscos, protocol):
    """With the other color words as the neighbours (k = 2), look takes most of the mass.
    With the paper's k = 7 of 9 known words, lex averages over nearly every known word;
    look is then still above its uniform share (1/11) for each color word."""
    setup, weights = protocol[0], protocol[1]
    narrow = exp1_values.behavior_value_table(setup, weights, {"glove50": poscos}, ESTIMATORS, settings(2))
    for values, floor in ((narrow, 0.5), (protocol[2], 1 / 11)):
        guided = values[values["estimator"] == "lex"].groupby(["predicate", "behavior"])["weight"].mean()
        for color in COLORS:
            assert guided[color, "look"] > floor, (color, guided[color].round(3).to_dict())
        if floor == 0.5:
            assert all(guided[color].idxmax() == "look" for color in COLORS)


def test_every_method_draws_n_distinct_behaviors(protocol):
    policies = protocol[3]
    chosen = policies["behaviors"].str.split(",")
    assert (chosen.map(len) == policies["budget"]).all()
    assert (chosen.map(lambda b: len(set(b))) == policies["budget"]).all()
    assert set(policies["estimator"]) == {"uniform", "lex", "random", "oracle", "oracle_upper"}


def test_oracle_is_never_below_random_on_average(protocol):
    per_predicate = protocol[4]
    mean = per_predicate.groupby("estimator")["kappa"].mean()
    assert mean["oracle"] >= mean["random"]
    at_all = (
        per_predicate[(per_predicate["budget"] == 11) & (per_predicate["estimator"] != "majority")]
        .groupby("estimator")["kappa"]
        .mean()
    )
    assert at_all.max() - at_all.min() < 1e-12  # with every behavior, every method is the same classifier


def test_majority_scores_no_skill(protocol):
    """The majority row predicts one class for every test object: Cohen's kappa 0."""
    per_predicate = protocol[4]
    majority = per_predicate[per_predicate["estimator"] == "majority"]
    assert len(majority) == 11 * 10
    assert np.allclose(majority["kappa"], 0.0)
    assert (majority["kappa_reference"] > 0.5).all()  # the authors' formula still rewards "no"


def test_margins_are_the_votes_and_the_auc_stands_beside_kappa(protocol):
    """Each decision is the sign of its margin, the Eq. 1 vote over the chosen behaviors'
    contexts (checked by hand for one trial); the AUC is roc_auc_score's; with every
    behavior every method is the same classifier, so the same AUC; the majority has none."""
    setup, weights, policies, per_predicate, decided, means = (protocol[i] for i in (0, 1, 3, 4, 5, 6))
    ours = decided[decided["estimator"] != "majority"]
    np.testing.assert_array_equal(ours["margin"].to_numpy() > 0, ours["decision"].to_numpy() > 0)
    assert decided.loc[decided["estimator"] == "majority", "margin"].isna().all()
    policy = policies[(policies["estimator"] == "lex") & (policies["budget"] == 3)].iloc[0]
    run, q = int(policy["repetition"]), policy["predicate"]
    w = weights[
        (weights["objects"] == "explored") & (weights["repetition"] == run) & (weights["predicate"] == q)
    ].set_index("context")["weight"]
    chosen = [c for c, b in setup.context_behavior.items() if b in policy["behaviors"].split(",")]
    g = means[(means["repetition"] == run) & (means["predicate"] == q)].pivot(
        index="object", columns="context", values="mean"
    )
    trial = ours[
        (ours["estimator"] == "lex") & (ours["budget"] == 3) & (ours["repetition"] == run) & (ours["predicate"] == q)
    ]
    expected = sum(w[c] * g[c] for c in chosen).loc[trial["object"]]
    assert len(trial) == 24 and len(chosen) >= 3
    np.testing.assert_allclose(trial["margin"].to_numpy(), expected.to_numpy(), rtol=1e-6, atol=1e-7)
    assert roc_auc_score(trial["label"] > 0, trial["margin"]) == pytest.approx(
        scoring.scores(trial, TRIAL)["auc"].iloc[0], abs=1e-12
    )
    methods = per_predicate[per_predicate["estimator"] != "majority"]
    assert (
        methods["auc"].between(0, 1).all()
        and per_predicate.loc[per_predicate["estimator"] == "majority", "auc"].isna().all()
    )
    at_all = methods[methods["budget"] == 11].groupby("estimator")["auc"].mean()
    assert at_all.max() - at_all.min() < 1e-12 and at_all.min() > 0.5


def test_stratified_draws_teach_every_held_out_word(icra2014):
    """Stratified sampling always leaves >= 2 positives and >= 2 negatives of every word
    among the explored objects; random sampling does not, and its draws are the
    stratified ones whenever the first draw already qualifies."""
    runs = 40
    stratified = exp1_setup.Setup.of(icra2014, repetitions=runs, n_explored=12, seed=0)
    plain = exp1_setup.Setup.of(icra2014, repetitions=runs, n_explored=12, seed=0, sampling="random")
    labels = icra2014.labels.pivot(index="object", columns="predicate", values="label")
    short = 0
    for run in range(runs):
        explored, rest, rejected = stratified.draw(run)
        positives = (labels.loc[explored] > 0).sum()
        assert (positives >= 2).all() and ((12 - positives) >= 2).all(), (run, positives.to_dict())
        first = plain.split(run)[0]
        if rejected == 0:
            assert np.array_equal(first, explored)
        positives = (labels.loc[first] > 0).sum()
        short += int(((positives < 2) | (12 - positives < 2)).any())
    assert short > 0
    report = plain.sampling_report()
    assert report["runs_with_a_word_below_2_2"] == short and report["rejected_draws"] == 0
    assert stratified.sampling_report()["runs_with_a_word_below_2_2"] == 0


def test_oracle_reads_only_the_explored_objects(protocol, poscos):
    """The oracle's values come from q's weights on the explored objects; changing q's
    kappas on the test objects changes oracle_upper only."""
    setup, weights = protocol[0], protocol[1]
    tampered = weights.copy()
    test = tampered["objects"] == "test"
    tampered.loc[test, "weight"] = 1.0 - tampered.loc[test, "weight"]
    before = exp1_values.behavior_value_table(setup, weights, {"glove50": poscos}, ESTIMATORS, settings(7))
    after = exp1_values.behavior_value_table(setup, tampered, {"glove50": poscos}, ESTIMATORS, settings(7))
    for method, same in (("oracle", True), ("oracle_upper", False), ("lex", True)):
        a = before[before["estimator"] == method]["value"].to_numpy()
        b = after[after["estimator"] == method]["value"].to_numpy()
        assert np.array_equal(a, b) == same, method


def test_identical_seeds_identical_results(icra2014, poscos, protocol):
    again = _protocol(icra2014, poscos, seed=0)
    pd.testing.assert_frame_equal(again[3], protocol[3])
    pd.testing.assert_frame_equal(again[4], protocol[4])
    other = exp1_setup.Setup.of(icra2014, repetitions=RUNS, n_explored=12, seed=1)
    assert not np.array_equal(other.split(0)[0], protocol[0].split(0)[0])
