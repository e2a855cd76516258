"""Adaptive test-time exploration (adaptive.py) and the ablation flags (ablations.py):
the adaptive trajectory never breaks the state graph, the cap or the budget; it stops
early once the vote is settled and then decides as reading everything would; each
ablation flag changes the policies it should and nothing else. On the real data: the
exp2 protocol's adaptive rows keep the fixed decisions' kappa while spending less time."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from guided_exploration import datasets, protocols
from guided_exploration.beyond import ablations, adaptive
from guided_exploration.common.errors import DataError
from guided_exploration.datasets.graph import TOLERANCE, BehaviorGraph
from guided_exploration.embedding import similarity
from guided_exploration.embedding import vectors as embeddings
from guided_exploration.method.decision import decide
from guided_exploration.method.evaluation import fold_tables
from guided_exploration.method.reliability import label_vector
from guided_exploration.protocols.budget import contexts as budget_contexts
from guided_exploration.protocols.budget import evaluate as budget_evaluate
from guided_exploration.protocols.budget import evaluate as exp2_evaluate
from guided_exploration.protocols.budget import policies as budget_policies
from guided_exploration.protocols.budget import setup as exp2_setup
from guided_exploration.protocols.budget import surrogate as budget_surrogate
from guided_exploration.results import stats
from tests.test_policies import AUTHORS_SECONDS

BEHAVIORS = ("look", "press", "push", "grasp", "drop", "lift", "hold", "lower")
EDGES = (
    ("look", "table", "table"),
    ("press", "table", "table"),
    ("push", "table", "table"),
    ("grasp", "table", "grasped"),
    ("drop", "grasped", "table"),
    ("lift", "grasped", "lifted"),
    ("hold", "lifted", "lifted"),
    ("lower", "lifted", "grasped"),
)
GRAPH = BehaviorGraph(BEHAVIORS, tuple(AUTHORS_SECONDS[b] for b in BEHAVIORS), EDGES, "table", 5)
# Two contexts per behavior, as the dataset has one to three.
CONTEXT_BEHAVIOR = np.repeat(np.arange(len(BEHAVIORS)), 2)


def replay(graph: BehaviorGraph, history: np.ndarray, trial: int) -> tuple[list[str], float]:
    """Replay one trial's behaviors: each available when taken, within the cap."""
    step = {(b, start): end for b, start, end in graph.edges}
    state, uses, spent, taken = graph.initial_state, Counter(), 0.0, []
    for b in history[:, trial]:
        if b == len(graph.behaviors):
            continue
        name = graph.behaviors[b]
        assert (name, state) in step, f"{name} taken in state {state}"
        uses[name] += 1
        assert uses[name] <= graph.max_uses
        state = step[name, state]
        spent += graph.seconds[b]
        taken.append(name)
    return taken, spent


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n_trials=st.integers(1, 6),
    budget_scale=st.floats(0.0, 3.5),
    zero_share=st.floats(0.0, 1.0),
)
def test_adaptive_never_breaks_the_graph_the_cap_or_the_budget(seed, n_trials, budget_scale, zero_share):
    rng = np.random.default_rng(seed)
    n_c = len(CONTEXT_BEHAVIOR)
    weights = rng.random((n_trials, n_c)) * (rng.random((n_trials, n_c)) > zero_share)
    predictions = rng.choice(np.array([-1, 1], dtype=np.int8), size=(n_trials, n_c, 5))
    trained = rng.integers(0, 6, size=(n_trials, len(BEHAVIORS)))
    budgets = rng.random(n_trials) * budget_scale * sum(GRAPH.seconds)
    explored = adaptive.explore(GRAPH, CONTEXT_BEHAVIOR, weights, predictions, trained, budgets)
    for t in range(n_trials):
        taken, spent = replay(GRAPH, explored.history, t)
        assert spent <= budgets[t] + TOLERANCE
        for rule in adaptive.STEPWISE:
            assert explored.seconds[rule][t] <= spent + 1e-9
        for rule in adaptive.RULES:
            assert explored.decisions[rule][t] in (-1, 1)
            assert (explored.margins[rule][t] > 0) == (explored.decisions[rule][t] == 1)
            assert explored.seconds[rule][t] <= budgets[t] + TOLERANCE


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_trials=st.integers(2, 40), zero_share=st.floats(0.0, 1.0))
def test_each_trial_explores_as_it_would_alone(seed, n_trials, zero_share):
    """Trials in lockstep (compacted as they stop) give each trial exactly what exploring
    it alone gives: decisions, seconds to the last bit, and its steps."""
    rng = np.random.default_rng(seed)
    n_c = len(CONTEXT_BEHAVIOR)
    weights = rng.random((n_trials, n_c)) * (rng.random((n_trials, n_c)) > zero_share)
    predictions = rng.choice(np.array([-1, 1], dtype=np.int8), size=(n_trials, n_c, 5))
    trained = rng.integers(0, 6, size=(n_trials, len(BEHAVIORS)))
    budgets = rng.random(n_trials) * 3 * sum(GRAPH.seconds)
    together = adaptive.explore(GRAPH, CONTEXT_BEHAVIOR, weights, predictions, trained, budgets)
    for t in range(n_trials):
        alone = adaptive.explore(
            GRAPH, CONTEXT_BEHAVIOR, weights[t : t + 1], predictions[t : t + 1], trained[t : t + 1], budgets[t : t + 1]
        )
        for rule in adaptive.RULES:
            assert together.decisions[rule][t] == alone.decisions[rule][0]
            assert together.seconds[rule][t].tobytes() == alone.seconds[rule][0].tobytes()
            assert together.margins[rule][t].tobytes() == alone.margins[rule][0].tobytes()
        assert together.unweighted[t] == alone.unweighted[0]
        steps = len(alone.history)
        np.testing.assert_array_equal(together.history[:steps, t], alone.history[:, 0])
        assert (together.history[steps:, t] == len(BEHAVIORS)).all()


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n_distinct=st.integers(1, 6),
    n_trials=st.integers(2, 60),
    fortran=st.booleans(),
)
def test_repeated_trials_are_explored_once_with_the_floats_of_the_whole_batch(seed, n_distinct, n_trials, fortran):
    """Trials of equal arguments are explored once (explore) and get, to the last bit, what
    exploring every trial in one batch gives (_explore): in either memory layout of the
    weights (the evaluator's are F-ordered), and when a single trial is repeated."""
    rng = np.random.default_rng(seed)
    n_c = len(CONTEXT_BEHAVIOR)
    pick = rng.integers(0, n_distinct, size=n_trials)
    weights = (rng.random((n_distinct, n_c)) * (rng.random((n_distinct, n_c)) > 0.3))[pick]
    weights = np.asfortranarray(weights) if fortran else weights
    predictions = rng.choice(np.array([-1, 1], dtype=np.int8), size=(n_distinct, n_c, 5))[pick]
    trained = rng.integers(0, 6, size=(n_distinct, len(BEHAVIORS)))[pick]
    budgets = (rng.random(n_distinct) * 3 * sum(GRAPH.seconds))[pick]
    once = adaptive.explore(GRAPH, CONTEXT_BEHAVIOR, weights, predictions, trained, budgets)
    batch = adaptive._explore(GRAPH, CONTEXT_BEHAVIOR, weights, predictions, trained, budgets)
    for rule in adaptive.RULES:
        for field in ("decisions", "seconds", "margins"):
            assert getattr(once, field)[rule].tobytes() == getattr(batch, field)[rule].tobytes(), (rule, field)
    np.testing.assert_array_equal(once.history, batch.history)
    np.testing.assert_array_equal(once.unweighted, batch.unweighted)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_trials=st.integers(1, 6))
def test_adaptive_decides_as_reading_every_trained_observation(seed, n_trials):
    """With time for everything and no preconditions (so that every trained observation
    can be read: with them, greedy moves may spend the cap of an enabling behavior), the
    adaptive rule only stops once reading the rest cannot change the sign: its decision
    is Eq. 1's over every trained observation."""
    graph = ablations.variant_graph(GRAPH, preconditions=False)
    rng = np.random.default_rng(seed)
    n_c = len(CONTEXT_BEHAVIOR)
    weights = rng.random((n_trials, n_c)) * (rng.random((n_trials, n_c)) > 0.5)
    predictions = rng.choice(np.array([-1, 1], dtype=np.int8), size=(n_trials, n_c, 5))
    trained = rng.integers(0, 6, size=(n_trials, len(BEHAVIORS)))
    budgets = np.full(n_trials, 10 * 5 * sum(GRAPH.seconds))
    explored = adaptive.explore(graph, CONTEXT_BEHAVIOR, weights, predictions, trained, budgets)
    n = trained[:, CONTEXT_BEHAVIOR]
    means = np.where(
        n > 0, (predictions * (np.arange(5)[None, None, :] < n[..., None])).sum(axis=2) / np.maximum(n, 1), 0.0
    )
    np.testing.assert_array_equal(explored.decisions["adaptive"], decide(weights, means))
    # Each rule's margin is the vote its decision is the sign of: Eq. 1's at the stop; pos - neg.
    for rule in adaptive.RULES:
        np.testing.assert_array_equal(explored.margins[rule] > 0, explored.decisions[rule] > 0)


def two_behaviors(seconds=(2.0, 3.0)) -> BehaviorGraph:
    return BehaviorGraph(("a", "b"), seconds, (("a", "s", "s"), ("b", "s", "s")), "s", 5)


def test_adaptive_stops_early_once_the_vote_is_settled():
    graph = two_behaviors()
    weights = np.array([[0.9, 0.1]])
    predictions = np.ones((1, 2, 5), dtype=np.int8)
    explored = adaptive.explore(graph, np.array([0, 1]), weights, predictions, np.array([[5, 5]]), np.array([100.0]))
    # After k reads of a (+1 each) the worst case of the 5 - k left and of b is
    # 0.9 (2k - 5)/5 - 0.1: positive from k = 3 on, so 3 reads of a (6 s) settle it.
    assert explored.seconds["adaptive"][0] == pytest.approx(6.0)
    assert explored.decisions["adaptive"][0] == 1
    # The authors' rule: each read adds 0.9/5 to pos; 0.54 > 0.5 after 3 reads.
    assert explored.seconds["adaptive_authors"][0] == pytest.approx(6.0)
    assert explored.decisions["adaptive_authors"][0] == 1
    assert [graph.behaviors[b] for b in explored.history[:3, 0]] == ["a", "a", "a"]
    # The margins at the stop: the vote 0.9 * 3/3 + 0.1 * 0 (b unread); pos - neg = 0.54 - 0.
    assert explored.margins["adaptive"][0] == pytest.approx(0.9) and explored.margins["adaptive_authors"][
        0
    ] == pytest.approx(0.54)


def test_nothing_worth_reading_stops_at_once_and_decides_negative():
    graph = two_behaviors()
    explored = adaptive.explore(
        graph,
        np.array([0, 1]),
        np.zeros((1, 2)),
        np.ones((1, 2, 5), dtype=np.int8),
        np.array([[5, 5]]),
        np.array([100.0]),
    )
    assert explored.seconds["adaptive"][0] == 0 and explored.decisions["adaptive"][0] == -1


def test_look_ahead_takes_an_enabling_behavior():
    """Only lift's contexts are worth anything: the robot grasps first (worth nothing by
    itself) to reach them, never looks."""
    weights = np.zeros((1, len(CONTEXT_BEHAVIOR)))
    weights[0, CONTEXT_BEHAVIOR == BEHAVIORS.index("lift")] = 0.5
    trained = np.zeros((1, len(BEHAVIORS)), dtype=int)
    trained[0, BEHAVIORS.index("lift")] = 2
    predictions = np.ones((1, len(CONTEXT_BEHAVIOR), 5), dtype=np.int8)
    explored = adaptive.explore(GRAPH, CONTEXT_BEHAVIOR, weights, predictions, trained, np.array([200.0]))
    taken = [BEHAVIORS[b] for b in explored.history[:, 0] if b < len(BEHAVIORS)]
    assert taken[:2] == ["grasp", "lift"] and "look" not in taken


def test_reach_seconds_count_the_precondition_moves():
    """From the table: lift needs a grasp first, hold and lower a grasp and a lift."""
    expected = {
        "look": 0.8,
        "press": 22,
        "push": 22,
        "grasp": 22,
        "drop": 22 + 9.8,
        "lift": 22 + 11.1,
        "hold": 22 + 11.1 + 5.7,
        "lower": 22 + 11.1 + 10.6,
    }
    np.testing.assert_allclose(adaptive.reach_seconds(GRAPH), [expected[b] for b in BEHAVIORS])
    free = ablations.variant_graph(GRAPH, preconditions=False)
    np.testing.assert_allclose(adaptive.reach_seconds(free), GRAPH.seconds)


def hand_case():
    """Four trials over look (two contexts, 0.015 each) and hold (two contexts): the
    robot starts on the table, so hold costs 38.8 s (grasp, lift, hold), look 0.8 s.
    0: hold's contexts 0.5 each: 1.0 / 38.8 = 0.026 per s < look's 0.03 / 0.8 = 0.0375
       (by hold's own 5.7 s it would win): look.
    1: hold's contexts 1.0 each: 2.0 / 38.8 = 0.052 per s: hold.
    2: as 1, but hold's classifiers were trained on no observation: look.
    3: every weight 0."""
    n_c = len(CONTEXT_BEHAVIOR)
    look, hold = (CONTEXT_BEHAVIOR == BEHAVIORS.index(b) for b in ("look", "hold"))
    weights = np.zeros((4, n_c))
    weights[:3, look] = 0.015
    weights[0, hold], weights[1:3, hold] = 0.5, 1.0
    weights[3] = 0.0
    trained = np.full((4, len(BEHAVIORS)), 5)
    trained[2, BEHAVIORS.index("hold")] = 0
    # The first observation says yes, the four others no (the rule must read one only).
    predictions = np.full((4, n_c, 5), -1, dtype=np.int8)
    predictions[:, :, 0] = 1
    return weights, predictions, trained


def test_best_one_reads_one_observation_of_the_behavior_worth_most_per_second():
    weights, predictions, trained = hand_case()
    decisions, seconds, margins, behavior = adaptive.best_one(
        GRAPH, CONTEXT_BEHAVIOR, weights, predictions, trained, np.full(4, 108.0)
    )
    assert [BEHAVIORS[b] if b >= 0 else None for b in behavior] == ["look", "hold", "look", None]
    np.testing.assert_allclose(seconds, [0.8, 22 + 11.1 + 5.7, 0.8, 0.0])
    # One observation read: the vote is the weights of the behavior's contexts times +1.
    np.testing.assert_allclose(margins, [0.03, 2.0, 0.03, 0.0])
    np.testing.assert_array_equal(decisions, [1, 1, 1, -1])
    # Had it read the second observation (-1) the decisions would be "no".
    flipped = predictions.copy()
    flipped[:, :, 0] = -1
    assert (adaptive.best_one(GRAPH, CONTEXT_BEHAVIOR, weights, flipped, trained, np.full(4, 108.0))[0] == -1).all()
    # A budget below hold's 38.8 s with its moves: the next best behavior that fits.
    _, tight, _, chosen = adaptive.best_one(GRAPH, CONTEXT_BEHAVIOR, weights, predictions, trained, np.full(4, 38.0))
    assert BEHAVIORS[chosen[1]] == "look" and tight[1] == pytest.approx(0.8)
    # The same through explore, with the all-zero trial counted as unweighted.
    explored = adaptive.explore(GRAPH, CONTEXT_BEHAVIOR, weights, predictions, trained, np.full(4, 108.0))
    np.testing.assert_array_equal(explored.decisions["best_one"], decisions)
    np.testing.assert_array_equal(explored.seconds["best_one"], seconds)
    np.testing.assert_array_equal(explored.unweighted, [False, False, False, True])
    for rule in adaptive.RULES:
        assert explored.seconds[rule][3] == 0 and explored.decisions[rule][3] == -1 and explored.margins[rule][3] == 0


def test_ablation_graphs():
    uniform = ablations.variant_graph(GRAPH, uniform_costs=True)
    assert uniform.seconds == (1.0,) * 8 and uniform.edges == GRAPH.edges and uniform.max_uses == GRAPH.max_uses
    free = ablations.variant_graph(GRAPH, preconditions=False)
    assert free.seconds == GRAPH.seconds and free.states == (ablations.ANYWHERE,) and free.max_uses == GRAPH.max_uses
    assert ablations.rescaled([108.0, 216.0], GRAPH, uniform) == pytest.approx(
        [108 * 8 / sum(GRAPH.seconds), 216 * 8 / sum(GRAPH.seconds)]
    )


@pytest.fixture(scope="module")
def exp2_quick(tmp_path_factory, params, ispy32):
    """The exp2 protocol on 2 predicates and 2 repetitions, the contexts and surrogate
    tables computed once."""
    folder = tmp_path_factory.mktemp("adaptive")
    datasets.write(ispy32, folder / "data" / "processed" / "ispy32")
    predicates = list(ispy32.predicates["predicate"])
    vectors, _ = embeddings.predicate_vectors(
        embeddings.load_backend({"backend": "glove50"}, words=predicates), predicates
    )
    (folder / "data" / "processed" / "embedding" / "ispy32").mkdir(parents=True)
    similarity.similarity_table(similarity.poscos_matrix(vectors, predicates)).to_parquet(
        folder / "data" / "processed" / "embedding" / "ispy32" / "similarity.parquet"
    )
    import os

    here = os.getcwd()
    os.chdir(folder)
    try:
        config = {**params, "profile": "quick"}
        config["protocol"] = {
            **params["protocol"],
            "exp2": {
                **params["protocol"]["exp2"],
                "profiles": {
                    "quick": {
                        # The paper's budgets only: the adaptive rules and ablations run there (paper_budgets).
                        "repetitions": 2,
                        "predicates": ["heavy", "red"],
                        "n_walks": 30,
                        "budgets": [108, 212, 316],
                        "estimators": ["uniform", "ba", "random"],
                        "ablations": {
                            **params["protocol"]["exp2"]["ablations"],
                            "reference": "uniform",
                            "estimators": ["uniform", "ba"],
                            "estimator_rows": [],
                        },
                    }
                },
            },
        }
        protocol = protocols.load("exp2", config)
        tables = budget_contexts.run(protocol, 2)
        surrogate = budget_surrogate.run(protocol, tables)
        yield config, protocol, tables, surrogate
    finally:
        os.chdir(here)


@pytest.fixture(scope="module")
def exp2_evaluated(exp2_quick):
    """The quick protocol's policies and evaluate_tables results, computed once."""
    _, protocol, tables, surrogate = exp2_quick
    policies = budget_policies.run(protocol, surrogate, 2)
    return policies, budget_evaluate.run(protocol, tables, policies, 2)


def without(config: dict, **changes) -> dict:
    """``config`` with ``changes`` to exp2's quick profile."""
    exp2_ = config["protocol"]["exp2"]
    quick = {**exp2_["profiles"]["quick"], **changes}
    return {**config, "protocol": {**config["protocol"], "exp2": {**exp2_, "profiles": {"quick": quick}}}}


def test_each_ablation_flag_changes_what_it_should_and_nothing_else(exp2_quick, exp2_evaluated):
    config, protocol, tables, surrogate = exp2_quick
    policies, results = exp2_evaluated
    alone = budget_policies.run(protocols.load("exp2", without(config, ablations=None)), surrogate, 2)
    base = policies[policies["variant"] == exp2_setup.BASE]
    # The protocol's own policies do not depend on the variants beside them.
    pd.testing.assert_frame_equal(
        base.drop(columns="variant").astype({"estimator": str, "predicate": str, "policy": str}).reset_index(drop=True),
        alone.drop(columns="variant")
        .astype({"estimator": str, "predicate": str, "policy": str})
        .reset_index(drop=True),
    )
    uniform = policies[policies["variant"] == "uniform_costs"]
    free = policies[policies["variant"] == "no_preconditions"]
    assert set(uniform["estimator"]) == set(free["estimator"]) == {"uniform", "ba"}
    # uniform_costs: a second per behavior, the budgets rescaled (×1, ×2, ×3 of 8 behaviors).
    counts = uniform[[f"n_{b}" for b in protocol.setup.behaviors]].sum(axis=1)
    np.testing.assert_allclose(uniform["seconds"], counts)
    assert sorted(uniform["budget"].unique()) == pytest.approx(
        ablations.rescaled(protocol.budgets, protocol.setup.graph, protocol.variants["uniform_costs"][0].graph)
    )
    assert (uniform["seconds"] <= uniform["budget"] + 1e-9).all()
    # no_preconditions: the same times and budgets; lift without a grasp first happens.
    assert sorted(free["budget"].unique()) == sorted(protocol.budgets)
    first = free["policy"].astype(str).str.split(",").str[0]
    assert first.isin(["lift", "hold", "lower", "drop"]).any()
    assert not base["policy"].astype(str).str.split(",").str[0].isin(["lift", "hold", "lower", "drop"]).any()
    # The evaluator's decisions of the protocol's own rows do not change either.
    plain = exp2_evaluate.evaluate(protocol.setup, alone, protocol.spec, 2)
    cols = ["estimator", "budget", "predicate", "repetition", "object", "decision", "label"]
    pd.testing.assert_frame_equal(results["decisions"][cols].reset_index(drop=True), plain[cols].reset_index(drop=True))
    assert set(results["variants"]["variant"]) == {"uniform_costs", "no_preconditions"}


def test_adaptive_keeps_the_fixed_decisions_in_less_time(exp2_quick, exp2_evaluated):
    config, protocol, tables, surrogate = exp2_quick
    policies, results = exp2_evaluated
    fixed = results["decisions"][results["decisions"]["estimator"] != "majority"]
    rows = results["adaptive"]
    assert set(rows["policy"]) == set(adaptive.RULES)
    ours = rows[rows["policy"] == "adaptive"]
    # With the training policy's time, the settled vote is the fixed policy's.
    assert (ours["decision"].to_numpy() == fixed["decision"].to_numpy()).mean() > 0.99
    spent = policies[policies["variant"] == exp2_setup.BASE]["seconds"].to_numpy()
    assert (ours["seconds"].to_numpy() <= spent + 1e-6).mean() > 0.99
    assert ours["seconds"].mean() < 0.8 * spent.mean()
    # The per-predicate side tables (what stage beyond reads instead of re-scoring the rows).
    side = results
    per = side["adaptive_per_predicate"]
    assert set(per["policy"]) == set(adaptive.RULES)
    assert len(per) == len(adaptive.RULES) * rows.groupby(["estimator", "budget", "predicate"]).ngroups
    mine = per[per["policy"] == "adaptive"].groupby(["estimator", "budget"])["seconds"].mean()
    pd.testing.assert_series_equal(
        mine, ours.groupby(["estimator", "budget"])["seconds"].mean(), check_dtype=False, rtol=1e-6
    )
    assert per["kappa"].between(-1, 1).all() and (per["repetitions"] == protocol.config["repetitions"]).all()
    # Each rule's rows carry its own margin (not the fixed policy's), and so its own AUC.
    np.testing.assert_array_equal(rows["margin"].to_numpy() > 0, rows["decision"].to_numpy() > 0)
    assert per["auc"].between(0, 1).all() and not np.allclose(ours["margin"].to_numpy(), fixed["margin"].to_numpy())
    # A protocol without ablation variants has an empty variants table, scored as empty.
    assert side["variants_per_predicate"].empty == results["variants"].empty
    assert exp2_evaluate.side_per_predicate(results["variants"].iloc[:0], "variant").empty


def test_best_one_on_real_data_reads_the_behavior_a_plain_loop_picks(exp2_quick, exp2_evaluated):
    """On heavy and red: each best_one row spends the seconds of the behavior a plain
    per-trial loop over the fold tables picks, with its precondition moves (0 s and "no"
    exactly when every training-fold weight is 0, as every behavior fits 108 s); its vote
    margin gives its decision; the rows do not depend on the order of the trials."""
    _, protocol, _, _ = exp2_quick
    policies, results = exp2_evaluated
    setup = protocol.setup
    rows = results["adaptive"]
    mine = rows[rows["policy"] == "best_one"]
    assert len(mine) == len(results["decisions"][results["decisions"]["estimator"] != "majority"])
    assert ((mine["margin"] > 0) == (mine["decision"] == 1)).all()
    assert ((mine["seconds"] == 0) == mine["unweighted"]).all() and (
        mine.loc[mine["unweighted"], "decision"] == -1
    ).all()
    cost = adaptive.reach_seconds(setup.graph)
    behaviors = setup.behaviors
    context_behavior = np.array([behaviors.index(b) for b in setup.context_behavior])
    q = "heavy"
    tables = fold_tables(
        setup.cubes(), label_vector(setup.ds, q, setup.unexplored), protocol.spec, setup.fidelity.weight_metric
    )
    part = policies[(policies["predicate"] == q) & (policies["variant"] == exp2_setup.BASE)]
    part = part.sort_values(["estimator", "budget", "repetition"], kind="stable")
    counts = part[[f"n_{b}" for b in behaviors]].to_numpy().reshape(-1, len(setup.unexplored), len(behaviors))
    budgets = part["budget"].to_numpy()[:: len(setup.unexplored)]
    expected = []
    for trial in counts:
        for o, n_b in enumerate(trial):
            n = np.minimum(n_b[context_behavior], tables.n_trials)
            w = np.array([tables.nested_kappa[c, n[c], o] for c in range(len(context_behavior))])
            worth = [w[context_behavior == b].sum() if n_b[b] > 0 else 0.0 for b in range(len(behaviors))]
            rate = [worth[b] / cost[b] for b in range(len(behaviors))]
            expected.append(cost[int(np.argmax(rate))] if max(worth) > 0 else 0.0)
    got = mine[mine["predicate"] == q].sort_values(["estimator", "budget", "repetition"], kind="stable")
    np.testing.assert_allclose(got["seconds"].to_numpy(), expected, rtol=1e-6)
    spent = got["seconds"].to_numpy(float)
    assert (spent > 0).any() and (np.abs(spent[:, None] - np.r_[0.0, cost][None, :]).min(axis=1) < 1e-5).all()
    explored = exp2_evaluate._explore_task(tables, setup.graph, protocol.spec, counts, budgets, context_behavior)
    backwards = exp2_evaluate._explore_task(
        tables, setup.graph, protocol.spec, counts[::-1], budgets[::-1], context_behavior
    )
    n_o = len(setup.unexplored)
    for rule in adaptive.RULES:
        again = explored.seconds[rule].reshape(-1, n_o)[::-1].ravel()
        assert backwards.seconds[rule].tobytes() == again.tobytes()
        assert backwards.decisions[rule].tobytes() == explored.decisions[rule].reshape(-1, n_o)[::-1].ravel().tobytes()
    # The side table: AUC of the margins and the 0-second shares per predicate.
    side = results["adaptive_per_predicate"]
    assert side["auc"].between(0, 1).all() and side["idle"].between(0, 1).all()
    assert (side["idle_unweighted"] <= side["idle"] + 1e-12).all()


def test_adaptive_report_on_a_hand_made_table():
    """Stage beyond's numbers on per-predicate tables made by hand: 24 predicates, the
    adaptive rule deciding as fixed does (equivalent), best_one 0.2 kappa worse (the
    adaptive rule beats it); seconds on the training objects are the policy's times 15;
    the 0-second shares carried through."""
    from guided_exploration.beyond import report as beyond

    rng = np.random.default_rng(0)
    predicates = [f"p{i}" for i in range(24)]
    budgets = [108.0, 212.0, 316.0]
    base = pd.DataFrame(
        [(e, b, p) for e in ("uniform", "ba") for b in budgets for p in predicates],
        columns=["estimator", "budget", "predicate"],
    )
    base["kappa"] = rng.uniform(0.0, 0.4, len(base))
    base["repetitions"] = 10
    fixed = base.copy()
    spread = rng.normal(0, 0.02, len(base))
    rules = pd.concat(
        [
            base.assign(policy="adaptive", seconds=20.0, idle=0.3, unweighted=0.3, idle_unweighted=0.3),
            base.assign(
                policy="best_one",
                kappa=base["kappa"] - 0.2 + spread,
                seconds=10.0,
                idle=0.3,
                unweighted=0.3,
                idle_unweighted=0.3,
            ),
        ],
        ignore_index=True,
    )
    rules["auc"] = 0.6
    policies = pd.DataFrame(
        {
            "estimator": np.repeat(["uniform", "ba"], 6),
            "budget": np.tile(np.repeat(budgets, 2), 2),
            "seconds": np.tile([100.0, 0.0], 6),
        }
    )
    summary = beyond.adaptive_summary(fixed, policies, rules, 0, 0.05, 15)
    cell = summary["best_one"]["ba"]["212"]
    assert cell["seconds_per_object"] == 10.0 and cell["training_seconds_per_object"] == 50.0 * 15
    assert (
        cell["total_seconds_per_object"] == 10.0 + 750.0
        and cell["idle_share"] == 0.3
        and cell["auc"] == pytest.approx(0.6)
    )
    assert cell["decisions"] == 24 * 10 * 16 and cell["idle_decisions"] == round(0.3 * 24 * 10 * 16)
    assert (
        summary["fixed"]["ba"]["212"]["idle_share"] == 0.5 and summary["fixed"]["ba"]["212"]["unweighted_share"] == 0.3
    )
    assert cell["vs_fixed"]["estimate"] == pytest.approx(-0.2, abs=0.02) and "verdict" not in cell["vs_fixed"]
    assert summary["adaptive"]["ba"]["212"]["vs_best_one"]["estimate"] == pytest.approx(0.2, abs=0.02)
    tests = beyond.check_tests(
        {"margin": 0.05, "budgets": [108, 212, 316], "estimators": ["uniform", "ba"]}, "beyond.exp2"
    )
    tested = beyond.rule_tests(fixed, rules, tests)
    assert tested["vs_fixed"]["adaptive"]["uniform"]["verdict"] == "equivalent within +-0.05"
    assert tested["vs_fixed"]["best_one"]["ba"]["verdict"].startswith("inconclusive")
    assert tested["vs_best_one"]["adaptive"]["ba"]["verdict"] == "supported"
    # Holm within each family only: vs_best_one holds the adaptive rule's two tests.
    one = list(tested["vs_best_one"]["adaptive"].values())
    np.testing.assert_allclose([t["p_holm"] for t in one], stats.holm([t["p"] for t in one]), rtol=1e-5)
    assert sorted(tested["vs_fixed"]) == ["adaptive", "best_one"] and list(tested["vs_best_one"]) == ["adaptive"]
    text = beyond.adaptive_markdown(summary, tested)
    assert "`adaptive` spends 20.0 s per test object against `best_one`'s 10.0 s (2.0 times as long)" in text
    assert "30%-30% of the trials" in text and "| supported |" in text
    with pytest.raises(DataError, match="tests.margin"):
        beyond.check_tests({"margin": 0, "budgets": [108], "estimators": ["ba"]}, "beyond.exp2")
