"""The compiled walks (walk_kernel.py) against the numpy lockstep reference: the same
histories, use counts and generator state afterwards, and the same chosen policies, on
random graphs, values and budgets."""

from __future__ import annotations

import numpy as np
import pytest

from guided_exploration.datasets.graph import BehaviorGraph, multiset_codes
from guided_exploration.method import policies, walk_kernel
from guided_exploration.method.policies import _walks, _walks_reference, choose_policies


def random_graph(rng: np.random.Generator, n_behaviors: int, max_uses: int | None = None) -> BehaviorGraph:
    """1..5 states; each behavior leaves from a random non-empty set of states, some to
    another state; times with ties, from 0.1 to 30 s; max_uses 1..3 unless given."""
    n_states = int(rng.integers(1, 6))
    names = [f"b{i}" for i in range(n_behaviors)]
    states = [f"s{i}" for i in range(n_states)]
    edges = []
    for name in names:
        starts = np.flatnonzero(rng.random(n_states) < 0.5)
        for start in starts if len(starts) else [rng.integers(n_states)]:
            edges.append((name, states[start], states[rng.integers(n_states)]))
    seconds = rng.choice([0.1, 0.8, 5.7, 9.8, 10.6, 11.1, 22.0, 30.0], n_behaviors)
    used = sorted({s for _, a, b in edges for s in (a, b)})
    uses = int(rng.integers(1, 4)) if max_uses is None else max_uses
    return BehaviorGraph(tuple(names), tuple(seconds), tuple(edges), str(rng.choice(used)), uses)


def random_values(rng: np.random.Generator, shape) -> np.ndarray:
    """Values with exact zeros, subnormal and tiny ones, ties and ordinary ones."""
    kinds = rng.integers(0, 5, shape)
    return np.choose(
        kinds, [np.zeros(shape), np.full(shape, 5e-324), rng.random(shape) * 1e-300, np.ones(shape), rng.random(shape)]
    )


def random_budget(rng: np.random.Generator, graph: BehaviorGraph) -> float:
    cheapest, total = min(graph.seconds), sum(graph.seconds) * graph.max_uses
    return float(rng.choice([0.0, cheapest * 0.99, cheapest, rng.uniform(0, total), total * 2]))


def bit_generators(seed: int):
    """PCG64 (the pipeline's; rewound by advance), PCG64 holding a 32-bit half-word and
    MT19937 (both rewound by drawing)."""
    halfword = np.random.Generator(np.random.PCG64(seed))
    halfword.random(dtype=np.float32)
    return [np.random.default_rng(seed), halfword, np.random.Generator(np.random.MT19937(seed))]


def plain(state):
    """A bit generator's state with its arrays (MT19937's key) as lists."""
    if isinstance(state, dict):
        return {k: plain(v) for k, v in state.items()}
    return state.tolist() if isinstance(state, np.ndarray) else state


def assert_same_generator(a: np.random.Generator, b: np.random.Generator) -> None:
    assert plain(a.bit_generator.state) == plain(b.bit_generator.state)
    assert a.random() == b.random()


@pytest.mark.parametrize("case", range(240))
def test_kernel_walks_equal_the_reference(case):
    rng = np.random.default_rng([20261217, case])
    # Up to 14 behaviors: past walk_kernel.MEMO_BEHAVIORS the sums are not memoised.
    n_behaviors = int(rng.integers(1, 8)) if case % 4 else int(rng.integers(8, walk_kernel.MEMO_BEHAVIORS + 3))
    # Use counts packed in 1 to 4 bits each (max_uses 3 fills 2 bits, 4 needs 3, 8 needs 4).
    graph = random_graph(rng, n_behaviors, None if case % 5 else int(rng.choice([1, 3, 4, 7, 8])))
    budget = random_budget(rng, graph)
    n_rows, group = int(rng.integers(1, 8)), int(rng.integers(1, 30))
    shared = case % 3 == 0
    values = random_values(rng, n_behaviors if shared else (n_rows, n_behaviors))
    n = int(rng.integers(1, 200)) if shared else n_rows * group
    for a, b in zip(bit_generators(case), bit_generators(case)):
        history, uses = _walks(graph, values, budget, a, n, 1 if shared else group)
        reference = values if shared else np.repeat(values, group, axis=0)
        expected_history, expected_uses = _walks_reference(graph, reference, budget, b, n)
        assert history.shape == expected_history.shape
        np.testing.assert_array_equal(history, expected_history)
        np.testing.assert_array_equal(uses, expected_uses)
        assert_same_generator(a, b)


@pytest.mark.parametrize("case", range(60))
def test_choose_policies_equal_with_the_reference(case):
    """The compiled walks and choice against the numpy reference's, end to end; and a
    small call (fewer walks than policies.COMPILE_FROM) takes the reference."""
    rng = np.random.default_rng([20261218, case])
    graph = random_graph(rng, int(rng.integers(1, 9)))
    budget = random_budget(rng, graph)
    n_policies, n_walks = int(rng.integers(1, 20)), int(rng.integers(1, 40))
    values = random_values(rng, len(graph.behaviors) if case % 2 else (n_policies, len(graph.behaviors)))
    a, b, c = (np.random.default_rng(case) for _ in range(3))
    chosen = choose_policies(graph, values, budget, a, n_policies, n_walks, compiled=True)
    assert choose_policies(graph, values, budget, b, n_policies, n_walks, compiled=False) == chosen
    assert_same_generator(a, b)
    assert not policies.compiled_for(n_policies * n_walks)
    assert choose_policies(graph, values, budget, c, n_policies, n_walks) == chosen


@pytest.mark.parametrize("case", range(40))
def test_coded_policies_are_the_policies_joined(case):
    """choose_policies_counted(text=True): the distinct texts and each policy's index into
    them spell each policy's behaviors joined by commas, as choose_policies gives them (the
    same draws); the texts are distinct, and a budget below every behavior is the empty text."""
    rng = np.random.default_rng([20261224, case])
    graph = random_graph(rng, int(rng.integers(1, 9)))
    budget = 0.0 if case % 10 == 0 else random_budget(rng, graph)
    n_policies, n_walks = int(rng.integers(1, 60)), int(rng.integers(1, 20))
    values = random_values(rng, len(graph.behaviors) if case % 2 else (n_policies, len(graph.behaviors)))
    a, b = (np.random.default_rng(case) for _ in range(2))
    (distinct, ids), uses = policies.choose_policies_counted(graph, values, budget, a, n_policies, n_walks, text=True)
    chosen = choose_policies(graph, values, budget, b, n_policies, n_walks)
    assert [distinct[i] for i in ids] == [",".join(p) for p in chosen]
    assert len(set(distinct)) == len(distinct) and set(ids) == set(range(len(distinct)))
    assert uses.shape == (n_policies, len(graph.behaviors))
    if budget == 0.0:
        assert distinct == [""]


@pytest.mark.parametrize("case", range(80))
def test_the_compiled_choice_equals_the_numpy_reference(case):
    """The same walk per policy and the same generator state afterwards, on totals with
    exact ties, ties within and just past np.isclose's tolerance (relative 1e-5, absolute
    1e-8), zeros and large values, and uses whose codes fit int64 or do not (dense ranks)."""
    rng = np.random.default_rng([20261222, case])
    n_policies, n_walks, n_behaviors = int(rng.integers(1, 30)), int(rng.integers(1, 120)), int(rng.integers(1, 12))
    high = 3 if case % 5 else 200  # 200 ** 11 does not fit int64
    uses = rng.integers(0, high, (n_policies * n_walks, n_behaviors))
    uses[rng.random(len(uses)) < 0.5] = uses[0]  # repeated multisets
    scale = 10.0 ** rng.integers(-12, 6)

    def totals():
        base = rng.choice([0.0, 1.0, 7.25], (n_policies, n_walks)) * scale
        nudge = rng.choice([0.0, 0.0, 0.99e-5, 1.01e-5, 1e-9, 2e-8, -0.99e-5], (n_policies, n_walks))
        return base * (1 + nudge) + rng.choice([0.0, 0.0, 0.9e-8, 1.1e-8], (n_policies, n_walks))

    total_value, total_time = totals(), totals()
    distinct, count = walk_kernel.distinct_candidates(total_value, total_time, multiset_codes(uses)[0])
    assert (count >= 1).all() and (count <= n_walks).all()
    assert ((distinct >= 0).sum(axis=1) == count).all()
    a, b = np.random.default_rng(case), np.random.default_rng(case)
    np.testing.assert_array_equal(
        policies._choose(total_value, total_time, uses, a), policies._choose_reference(total_value, total_time, uses, b)
    )
    assert_same_generator(a, b)


def test_a_block_past_the_last_step_is_rewound():
    """Walks of one behavior end after max_uses steps, inside the first block: the
    generator is rewound to one draw per walk and step taken."""
    graph = BehaviorGraph(("a",), (1.0,), (("a", "s", "s"),), "s", 3)
    rng = np.random.default_rng(0)
    history, uses = _walks(graph, np.ones(1), 10.0, rng, 5)
    assert history.shape == (3, 5) and (uses == 3).all()
    expected = np.random.default_rng(0)
    expected.random((3, 5))
    assert_same_generator(rng, expected)
    assert policies.BLOCK > 3


@pytest.mark.parametrize(
    ("n_behaviors", "max_uses", "compiled"),
    [
        (walk_kernel.MAX_BEHAVIORS + 8, 1, False),  # sets of behaviors past an int64's bits
        (21, 7, True),  # use counts of 3 bits each: 63 bits packed, the most that fit
        (22, 5, False),  # 66 bits
        (16, 8, False),  # 4 bits each: 64 bits
    ],
)
def test_graphs_past_the_packed_bits_take_the_reference(n_behaviors, max_uses, compiled, monkeypatch):
    """Past walk_kernel.MAX_BEHAVIORS (sets of behaviors as int64 bits) or use counts that
    do not fit 63 bits packed the numpy walks run; up to them the compiled ones, the same walks."""
    assert walk_kernel.compiles(n_behaviors, max_uses) == compiled
    rng = np.random.default_rng(7)
    graph = random_graph(rng, n_behaviors, max_uses)
    values = random_values(rng, (3, len(graph.behaviors)))
    calls = []
    advance = walk_kernel.advance
    monkeypatch.setattr(walk_kernel, "advance", lambda *a: calls.append(1) or advance(*a))
    history, uses = _walks(graph, values, 300.0, np.random.default_rng(1), 30, 10)
    assert bool(calls) == compiled
    expected_history, expected_uses = _walks_reference(
        graph, np.repeat(values, 10, axis=0), 300.0, np.random.default_rng(1), 30
    )
    np.testing.assert_array_equal(history, expected_history)
    np.testing.assert_array_equal(uses, expected_uses)
    assert uses.max() == max_uses  # the counts reach the cap, where a packed field is fullest
