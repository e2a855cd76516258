"""Exploration policies: walks respect the state graph, the cap and the budget; the
choice rule (max value, then min time, distinct multisets); seeded task generators."""

from __future__ import annotations

import subprocess
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from guided_exploration.common.seeding import task_rng
from guided_exploration.datasets.dataset import behaviors_from_config
from guided_exploration.datasets.graph import TOLERANCE, BehaviorGraph
from guided_exploration.method.policies import choose_policies, choose_policy, sample_walk, sample_walks

ROOT = Path(__file__).resolve().parents[1]
# The authors' code's times (METHOD.md); the graph itself comes from the dataset config.
AUTHORS_SECONDS = {
    "look": 0.8,
    "grasp": 22,
    "lift": 11.1,
    "hold": 5.7,
    "lower": 10.6,
    "drop": 9.8,
    "press": 22,
    "push": 22,
}


@pytest.fixture(scope="module")
def ispy32() -> BehaviorGraph:
    spec = yaml.safe_load((ROOT / "conf" / "dataset" / "ispy32.yaml").read_text())["dataset"]["ispy32"]
    behaviors, transitions, initial = behaviors_from_config(spec, AUTHORS_SECONDS)
    return BehaviorGraph.from_tables(behaviors, transitions, initial, spec["max_uses"])


def graph(seconds: dict[str, float], max_uses: int = 1, edges=None) -> BehaviorGraph:
    """One state "s" where every behavior loops, unless ``edges`` are given."""
    edges = edges or [(b, "s", "s") for b in seconds]
    return BehaviorGraph(tuple(seconds), tuple(seconds.values()), tuple(edges), "s", max_uses)


def check_walk(g: BehaviorGraph, values: np.ndarray, budget: float, walk: tuple[str, ...]) -> None:
    """Replay ``walk``: each behavior available when taken, and none left at the end."""
    step = {(b, start): end for b, start, end in g.edges}
    seconds = dict(zip(g.behaviors, g.seconds))
    value = dict(zip(g.behaviors, values))
    state, uses, remaining = g.initial_state, Counter(), budget
    for behavior in walk:
        assert (behavior, state) in step, f"{behavior} taken in state {state}"
        assert uses[behavior] < g.max_uses and value[behavior] > 0
        state, remaining = step[behavior, state], remaining - seconds[behavior]
        uses[behavior] += 1
        assert remaining >= -TOLERANCE
    left = [
        b
        for b in g.behaviors
        if (b, state) in step and uses[b] < g.max_uses and seconds[b] <= remaining + TOLERANCE and value[b] > 0
    ]
    assert not left, f"walk {walk} stopped with {left} available"


def test_graph_from_the_config(ispy32):
    assert set(ispy32.behaviors) == set(AUTHORS_SECONDS)
    assert ispy32.initial_state == "table" and ispy32.max_uses == 5
    assert set(ispy32.states) == {"table", "grasped", "lifted"}


@settings(max_examples=60, deadline=None)
@given(
    values=st.lists(st.floats(0, 1), min_size=8, max_size=8),
    budget=st.floats(0, 400),
    seed=st.integers(0, 2**32),
)
def test_walks_respect_graph_cap_and_budget(ispy32, values, budget, seed):
    values = np.array(values) + np.where(np.arange(8) % 3 == 0, 0.0, 0.001)  # some exact zeros
    rng = np.random.default_rng(seed)
    for walk in sample_walks(ispy32, values, budget, rng, 20):
        check_walk(ispy32, values, budget, walk)
    for policy in choose_policies(ispy32, values, budget, rng, n_policies=3, n_walks=10):
        check_walk(ispy32, values, budget, policy)


def test_first_step_frequencies_follow_values(ispy32):
    values = pd.Series(1.0, index=ispy32.behaviors)
    values[["look", "press", "push", "grasp"]] = [1.0, 2.0, 3.0, 4.0]
    walks = sample_walks(ispy32, values, 316, np.random.default_rng(0), 8000)
    first = Counter(w[0] for w in walks)
    assert set(first) == {"look", "press", "push", "grasp"}
    for behavior, p in {"look": 0.1, "press": 0.2, "push": 0.3, "grasp": 0.4}.items():
        assert first[behavior] / len(walks) == pytest.approx(p, abs=0.02)


def test_budget_below_the_cheapest_behavior_gives_the_empty_policy(ispy32):
    values = np.ones(8)
    assert choose_policy(ispy32, values, 0.79, np.random.default_rng(0)) == ()
    assert sample_walk(ispy32, values, 0.0, np.random.default_rng(0)) == ()


def test_budget_spent_exactly_despite_rounding():
    g = graph({"a": 0.1}, max_uses=3)
    assert 0.1 + 0.1 + 0.1 > 0.3
    assert sample_walk(g, [1.0], 0.3, np.random.default_rng(0)) == ("a", "a", "a")


def test_a_generous_budget_uses_every_behavior_to_the_cap(ispy32):
    policy = choose_policy(ispy32, np.ones(8), 10_000, np.random.default_rng(0))
    counts = Counter(policy)
    # Each use of grasp needs a drop to come back to the table; all 5 + 5 fit.
    assert all(counts[b] == 5 for b in ispy32.behaviors), counts


def test_max_value_first():
    g = graph({"x": 1.0, "y": 2.0})
    for seed in range(20):
        assert choose_policy(g, {"x": 1.0, "y": 3.0}, 2.0, np.random.default_rng(seed)) == ("y",)


def test_then_min_time():
    g = graph({"x": 1.0, "y": 2.0})
    for seed in range(20):
        assert choose_policy(g, pd.Series({"x": 1.0, "y": 1.0}), 2.0, np.random.default_rng(seed)) == ("x",)


def test_a_distinct_multiset_is_drawn_uniformly_not_a_walk():
    """{x, x} and {y} tie on value and time; a walk is {y} twice as often (v(y) = 2 v(x)),
    but each multiset is chosen half of the time."""
    g = graph({"x": 1.0, "y": 2.0}, max_uses=2)
    policies = choose_policies(g, pd.Series({"x": 1.0, "y": 2.0}), 2.0, np.random.default_rng(1), 1000, 100)
    assert set(policies) == {("x", "x"), ("y",)}
    assert policies.count(("y",)) / len(policies) == pytest.approx(0.5, abs=0.06)


def test_orders_of_one_multiset_are_one_policy():
    g = graph({"x": 1.0, "z": 1.0})
    policies = choose_policies(g, np.ones(2), 2.0, np.random.default_rng(0), 200, 20)
    assert {tuple(sorted(p)) for p in policies} == {("x", "z")}


def test_values_per_policy():
    g = graph({"x": 1.0, "y": 2.0})
    values = pd.DataFrame({"y": [3.0, 1.0], "x": [1.0, 3.0]})
    assert choose_policies(g, values, 2.0, np.random.default_rng(0), 2) == [("y",), ("x",)]
    with pytest.raises(ValueError, match="2 rows for 3 policies"):
        choose_policies(g, values, 2.0, np.random.default_rng(0), 3)


def test_zero_value_behaviors_are_never_taken(ispy32):
    values = pd.Series(1.0, index=ispy32.behaviors)
    values["grasp"] = 0.0
    walks = sample_walks(ispy32, values, 316, np.random.default_rng(0), 200)
    assert all(set(w) <= {"look", "press", "push"} for w in walks)


def test_task_rng_is_deterministic_per_key(ispy32):
    values = np.random.default_rng(0).random(8) + 0.001
    key = ("lex", 108, "heavy", 3, 17)
    draw = [choose_policy(ispy32, values, 108, task_rng(7, *key)) for _ in range(2)]
    assert draw[0] == draw[1]
    assert task_rng(7, *key).random() == task_rng(7, *key).random()
    others = [task_rng(8, *key), task_rng(7, "lex", 108, "heavy", 3, 18), task_rng(7, "lex", "108", "heavy", 3, 17)]
    first = task_rng(7, *key).random(4)
    assert all(not np.array_equal(first, other.random(4)) for other in others)


def test_task_rng_does_not_depend_on_python_hash_seed():
    code = "from guided_exploration.common.seeding import task_rng; print(task_rng(1, 'ba', 212, 'red').random())"
    outputs = {
        subprocess.run(
            [sys.executable, "-c", code], env={"PYTHONHASHSEED": seed}, capture_output=True, text=True, check=True
        ).stdout
        for seed in ("1", "2")
    }
    assert len(outputs) == 1


def test_task_rng_rejects_ambiguous_keys():
    with pytest.raises(TypeError):
        task_rng(0, "lex", 108.0)
    with pytest.raises(ValueError):
        task_rng(-1, "lex")


def test_unknown_behavior_in_transitions():
    behaviors = pd.DataFrame({"behavior": ["look"], "seconds": [0.8]})
    transitions = pd.DataFrame({"behavior": ["look", "squeeze"], "from_state": ["t", "t"], "to_state": ["t", "t"]})
    with pytest.raises(ValueError, match="unknown behavior 'squeeze'"):
        BehaviorGraph.from_tables(behaviors, transitions, "t", 5)


def test_unknown_initial_state():
    behaviors = pd.DataFrame({"behavior": ["look"], "seconds": [0.8]})
    transitions = pd.DataFrame({"behavior": ["look"], "from_state": ["t"], "to_state": ["t"]})
    with pytest.raises(ValueError, match="unknown initial state 'floor'"):
        BehaviorGraph.from_tables(behaviors, transitions, "floor", 5)


@pytest.mark.parametrize(
    "seconds, edges, max_uses, problem",
    [
        ({"a": 1.0}, [("a", "s", "s"), ("a", "s", "t")], 1, "two transitions"),
        ({"a": 1.0, "b": 1.0}, [("a", "s", "s")], 1, "no transition"),
        ({"a": 0.0}, [("a", "s", "s")], 1, "seconds > 0"),
        ({"a": 1.0}, [("a", "s", "s")], 0, "max_uses"),
    ],
)
def test_bad_graphs(seconds, edges, max_uses, problem):
    with pytest.raises(ValueError, match=problem):
        graph(seconds, max_uses, edges)


def test_bad_values(ispy32):
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="no value for behaviors"):
        choose_policy(ispy32, pd.Series({"look": 1.0}), 108, rng)
    with pytest.raises(ValueError, match=">= 0"):
        choose_policy(ispy32, -np.ones(8), 108, rng)
    with pytest.raises(ValueError, match="budget"):
        choose_policy(ispy32, np.ones(8), float("nan"), rng)


def naive_walk(g: BehaviorGraph, values: np.ndarray, budget: float, rng: np.random.Generator) -> tuple[str, ...]:
    """The rule as written, one behavior at a time."""
    step = {(b, start): end for b, start, end in g.edges}
    state, uses, remaining, walk = g.initial_state, Counter(), budget, []
    while True:
        options = [
            i
            for i, b in enumerate(g.behaviors)
            if (b, state) in step and uses[b] < g.max_uses and g.seconds[i] <= remaining + TOLERANCE and values[i] > 0
        ]
        if not options:
            return tuple(walk)
        p = values[options] / values[options].sum()
        b = g.behaviors[options[rng.choice(len(options), p=p)]]
        walk.append(b)
        uses[b] += 1
        state, remaining = step[b, state], remaining - g.seconds[g.behaviors.index(b)]


@pytest.mark.parametrize("budget", [108, 316])
def test_lockstep_walks_match_the_rule_in_distribution(ispy32, budget):
    values = np.array([0.05, 0.3, 0.1, 0.2, 0.05, 0.1, 0.15, 0.05]) + 0.001
    n = 3000
    fast = sample_walks(ispy32, values, budget, np.random.default_rng(0), n)
    rng = np.random.default_rng(1)
    slow = [naive_walk(ispy32, values, budget, rng) for _ in range(n)]

    def mean_counts(walks):
        return np.array([[Counter(w)[b] for b in ispy32.behaviors] for w in walks]).mean(axis=0)

    # Counts per walk are at most 5: a standard error below 5 / sqrt(n) ~ 0.09.
    assert mean_counts(fast) == pytest.approx(mean_counts(slow), abs=0.15)
    assert np.mean([len(w) for w in fast]) == pytest.approx(np.mean([len(w) for w in slow]), abs=0.3)
