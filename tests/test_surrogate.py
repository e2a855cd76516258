"""Surrogate reliability weights (Eq. 3, 5, 6), behavior weights and values (Eq. 4), and
the neighbours P_q they borrow from, on small hand-made frames."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from sklearn.exceptions import NotFittedError

from guided_exploration.embedding.similarity import top_k_neighbours
from guided_exploration.method.surrogate import (
    ESTIMATORS,
    SurrogateInputs,
    behavior_values,
    behavior_weights,
    make_estimator,
    register,
)

CONTEXTS = pd.Series({"a__x": "a", "a__y": "a", "b__x": "b", "c__x": "c"})
KNOWN = pd.DataFrame(
    {
        "a__x": [0.8, 0.0, 0.4, 0.2, 0.5],
        "a__y": [0.2, 0.6, 0.0, 0.2, 0.5],
        "b__x": [0.0, 0.3, 0.6, 0.2, 0.5],
        "c__x": [0.0, 0.1, 0.0, 0.2, 0.5],
    },
    index=["p1", "p2", "p3", "p4", "q"],
)
# poscos to q: p1 0.9, then p2 and p3 tie at 0.8, p4 0.1; q is also known (leave one
# predicate out: it must never be its own neighbour); "oov" has no vector.
POSCOS_Q = {"p1": 0.9, "p2": 0.8, "p3": 0.8, "p4": 0.1, "q": 1.0, "oov": np.nan}


def similarity_frame() -> pd.DataFrame:
    names = list(POSCOS_Q)
    frame = pd.DataFrame(0.5 + 0.5 * np.eye(len(names)), index=names, columns=names)
    for name, value in POSCOS_Q.items():
        frame.loc["q", name] = frame.loc[name, "q"] = value
    frame.loc["oov", :] = frame.loc[:, "oov"] = np.nan
    return frame


ANNOTATIONS = pd.DataFrame({"a": [0.6, 1.0], "b": [0.3, 0.5], "c": [0.0, 0.2]}, index=["q", "oov"])
ORACLE = pd.DataFrame({"a__x": [0.1], "a__y": [0.0], "b__x": [0.7], "c__x": [0.2]}, index=["q"])


@pytest.fixture
def inputs() -> SurrogateInputs:
    return SurrogateInputs(CONTEXTS, KNOWN, similarity_frame(), ANNOTATIONS, ORACLE)


def fitted(name: str, inputs: SurrogateInputs, **params):
    return make_estimator(name, **params).fit(inputs)


# P_q ------------------------------------------------------------------------------------
def test_top_k_includes_ties_at_the_kth_value():
    neighbours = top_k_neighbours(similarity_frame(), "q", list(KNOWN.index), 2)
    assert neighbours.to_dict() == {"p1": 0.9, "p2": 0.8, "p3": 0.8}
    assert list(neighbours) == sorted(neighbours, reverse=True)


def test_top_k_excludes_the_query_and_words_without_vectors():
    neighbours = top_k_neighbours(similarity_frame(), "q", ["q", "oov", "p4"], 3)
    assert neighbours.to_dict() == {"p4": 0.1}


def test_top_k_of_a_word_without_vector_is_empty():
    assert top_k_neighbours(similarity_frame(), "oov", list(KNOWN.index), 3).empty
    assert top_k_neighbours(similarity_frame(), "absent", list(KNOWN.index), 3).empty


def test_top_k_more_than_candidates():
    assert len(top_k_neighbours(similarity_frame(), "q", ["p1", "p2"], 5)) == 2


# the estimators ---------------------------------------------------------------------
def test_registry_names():
    assert set(ESTIMATORS) == {
        "uniform",
        "lex",
        "ba",
        "ba+lex",
        "oracle",
        "oracle_upper",
        "random",
        "prior",
        "lex_all",
        "norms",
        "text",
        "text+lex",
    }
    assert all(cls.name == name for name, cls in ESTIMATORS.items())


def test_unknown_estimator():
    with pytest.raises(ValueError, match=r"unknown estimator 'x'; known: .*ba\+lex"):
        make_estimator("x")


def test_a_name_registers_once():
    with pytest.raises(ValueError, match="already registered"):
        register("lex")(type("Other", (ESTIMATORS["uniform"],), {}))


@pytest.mark.parametrize("k", [0, -1, 1.5, True])
def test_k_must_be_a_positive_integer(k):
    for name in ("lex", "ba+lex"):
        with pytest.raises(ValueError, match="k must be"):
            make_estimator(name, k=k)


def test_uniform(inputs):
    weights = fitted("uniform", inputs).context_weights("q")
    assert list(weights.index) == list(CONTEXTS.index)
    assert weights.tolist() == [0.25] * 4


def test_lex_is_eq3_with_ties(inputs):
    """k=2, p2 and p3 tie at the 2nd value: |P_q| = 3."""
    lex = fitted("lex", inputs, k=2)
    expected = (0.9 * KNOWN.loc["p1"] + 0.8 * KNOWN.loc["p2"] + 0.8 * KNOWN.loc["p3"]) / 3
    pd.testing.assert_series_equal(lex.context_weights("q"), expected.rename("q"), check_names=False)
    assert not lex.falls_back("q")


def test_lex_with_k1(inputs):
    weights = fitted("lex", inputs, k=1).context_weights("q")
    assert weights.to_numpy() == pytest.approx(0.9 * KNOWN.loc["p1"].to_numpy())


def test_lex_falls_back_to_uniform_without_vector(inputs):
    lex = fitted("lex", inputs, k=3)
    assert lex.falls_back("oov")
    assert lex.context_weights("oov").tolist() == [0.25] * 4


def test_ba_is_eq5_with_contexts_per_behavior(inputs):
    weights = fitted("ba", inputs).context_weights("q")
    # A(q,a) = 0.6 over |C_a| = 2 contexts, A(q,b) = 0.3 over 1, A(q,c) = 0.
    assert weights.to_dict() == pytest.approx({"a__x": 0.3, "a__y": 0.3, "b__x": 0.3, "c__x": 0.0})


def test_ba_lex_is_eq6(inputs):
    product = fitted("ba", inputs).context_weights("q") * fitted("lex", inputs, k=2).context_weights("q")
    weights = fitted("ba+lex", inputs, k=2).context_weights("q")
    assert weights.to_numpy() == pytest.approx(product.to_numpy())


def test_ba_lex_without_vector_is_proportional_to_ba(inputs):
    estimator = fitted("ba+lex", inputs)
    assert estimator.falls_back("oov")
    expected = fitted("ba", inputs).context_weights("oov") / 4
    assert estimator.context_weights("oov").to_numpy() == pytest.approx(expected.to_numpy())


@pytest.mark.parametrize("name", ["ba", "ba+lex"])
def test_annotations_required(inputs, name):
    no_annotations = SurrogateInputs(CONTEXTS, KNOWN, similarity_frame())
    with pytest.raises(ValueError, match="needs behavior annotations"):
        make_estimator(name).fit(no_annotations)


def test_ba_unannotated_predicate(inputs):
    with pytest.raises(ValueError, match="no behavior annotation for predicate 'p1'"):
        fitted("ba", inputs).context_weights("p1")


def test_lex_requires_known_weights_and_similarity():
    with pytest.raises(ValueError, match="needs known_weights and similarity"):
        make_estimator("lex").fit(SurrogateInputs(CONTEXTS))


def test_known_weights_must_be_clipped():
    negative = KNOWN.copy()
    negative.loc["p1", "a__x"] = -0.2
    with pytest.raises(ValueError, match="clip kappa at 0"):
        make_estimator("lex").fit(SurrogateInputs(CONTEXTS, negative, similarity_frame()))


def test_known_weights_must_cover_the_contexts():
    with pytest.raises(ValueError, match="no column for contexts"):
        make_estimator("lex").fit(SurrogateInputs(CONTEXTS, KNOWN.drop(columns="c__x"), similarity_frame()))


def test_oracle_upper(inputs):
    weights = fitted("oracle_upper", inputs).context_weights("q")
    assert weights.to_dict() == ORACLE.loc["q"].to_dict()
    with pytest.raises(ValueError, match="needs oracle_weights"):
        make_estimator("oracle_upper").fit(SurrogateInputs(CONTEXTS))


def test_oracle_reads_one_row_per_held_out_object():
    heldout = pd.concat({("q", 3): ORACLE.loc["q"], ("q", 7): ORACLE.loc["q"] * 0.5}, axis=1).T
    oracle = make_estimator("oracle").fit(SurrogateInputs(CONTEXTS, heldout_weights=heldout))
    assert oracle.per_object and oracle.objects("q") == [3, 7]
    assert oracle.context_weights("q", None, 7).to_dict() == (ORACLE.loc["q"] * 0.5).to_dict()
    with pytest.raises(ValueError, match="needs a held-out object"):
        oracle.context_weights("q")
    with pytest.raises(ValueError, match="needs heldout_weights"):
        make_estimator("oracle").fit(SurrogateInputs(CONTEXTS))


def test_authors_annotations_are_not_shared_among_contexts(inputs):
    weights = fitted("ba", inputs, share=False).context_weights("q")
    assert weights.to_dict() == {"a__x": 0.6, "a__y": 0.6, "b__x": 0.3, "c__x": 0.0}


def test_top_k_ties_as_the_authors_compare_them():
    frame = similarity_frame()
    frame.loc["q", "p3"] = frame.loc["p3", "q"] = 0.8 + 1e-12  # a tie up to rounding
    exact = top_k_neighbours(frame, "q", list(KNOWN.index), 2)
    close = top_k_neighbours(frame, "q", list(KNOWN.index), 2, ties="isclose")
    assert list(exact.index) == ["p1", "p3"] and list(close.index) == ["p1", "p3", "p2"]


def test_random_is_seeded(inputs):
    estimator = fitted("random", inputs)
    assert estimator.stochastic and not fitted("lex", inputs).stochastic
    first = estimator.context_weights("q", np.random.default_rng(3))
    again = estimator.context_weights("q", np.random.default_rng(3))
    other = estimator.context_weights("q", np.random.default_rng(4))
    assert first.equals(again) and not first.equals(other)
    assert ((first >= 0) & (first < 1)).all()
    with pytest.raises(ValueError, match="needs an rng"):
        estimator.context_weights("q")


def test_not_fitted():
    with pytest.raises(NotFittedError):
        make_estimator("uniform").context_weights("q")


def test_from_tables():
    contexts = pd.DataFrame(
        {"context": ["a__x", "a__y", "z__x"], "behavior": ["a", "a", "z"], "enabled": [True, True, False]}
    )
    annotations = pd.DataFrame({"predicate": ["q", "q"], "behavior": ["a", "z"], "score": [0.5, 1.0]})
    inputs = SurrogateInputs.from_tables(contexts, annotations)
    assert inputs.context_behavior.to_dict() == {"a__x": "a", "a__y": "a"}
    assert inputs.annotations.loc["q", "a"] == 0.5
    assert SurrogateInputs.from_tables(contexts).annotations is None


# behavior level -----------------------------------------------------------------------
def test_behavior_weights_sum_contexts_and_normalise():
    weights = behavior_weights(pd.Series({"a__x": 0.2, "a__y": 0.4, "b__x": 0.2, "c__x": 0.0}), CONTEXTS)
    assert weights.to_dict() == pytest.approx({"a": 0.75, "b": 0.25, "c": 0.0})


def test_behavior_weights_all_zero_is_uniform():
    weights = behavior_weights(pd.Series(0.0, index=CONTEXTS.index), CONTEXTS)
    assert weights.to_dict() == pytest.approx({"a": 1 / 3, "b": 1 / 3, "c": 1 / 3})


def test_behavior_weights_need_every_context():
    with pytest.raises(ValueError, match="no weight for contexts"):
        behavior_weights(pd.Series({"a__x": 1.0}), CONTEXTS)


SECONDS = pd.Series({"a": 2.0, "b": 0.5, "c": 10.0})


def test_behavior_values_paper_and_per_second():
    weights = pd.Series({"a": 0.75, "b": 0.25, "c": 0.0})
    paper = behavior_values(weights, SECONDS, epsilon=0.001, value="paper")
    assert paper.to_dict() == pytest.approx({"a": 0.751, "b": 0.251, "c": 0.001})
    per_second = behavior_values(weights, SECONDS, epsilon=0.001, value="per_second")
    assert per_second.to_dict() == pytest.approx({"a": 0.751 / 2, "b": 0.251 / 0.5, "c": 0.001 / 10})


def test_behavior_values_bad_arguments():
    weights = pd.Series({"a": 1.0, "b": 0.0, "c": 0.0})
    with pytest.raises(ValueError, match="unknown value"):
        behavior_values(weights, SECONDS, value="per_minute")
    with pytest.raises(ValueError, match="no time in seconds"):
        behavior_values(weights, SECONDS.drop("c"), value="per_second")


def test_ba_behavior_values(inputs):
    weights = behavior_weights(fitted("ba", inputs).context_weights("q"), CONTEXTS)
    values = behavior_values(weights, SECONDS, epsilon=0.01, value="per_second")
    # ba: a 0.3 + 0.3, b 0.3, c 0 -> normalised 2/3, 1/3, 0.
    assert values.to_dict() == pytest.approx({"a": (2 / 3 + 0.01) / 2, "b": (1 / 3 + 0.01) / 0.5, "c": 0.01 / 10})


def test_behavior_weights_of_many_sets_are_those_of_one_set_at_a_time_bit_for_bit():
    """The surrogate stage sums every set of context weights in one call
    (behavior_weight_rows); each row must be the floats of the straightforward per-set sum
    (pandas' grouped sum over one Series, its total, the division), also with weights
    spread over 16 orders of magnitude, all-zero sets (uniform) and a subnormal weight."""
    from guided_exploration.method.surrogate.base import behavior_value_rows, behavior_weight_rows

    def one_set(weights: pd.Series, context_behavior: pd.Series) -> pd.Series:
        sums = weights.groupby(context_behavior.to_numpy()).sum().reindex(pd.unique(context_behavior))
        total = sums.sum()
        return sums / total if total > 0 else pd.Series(1.0 / len(sums), index=sums.index)

    rng = np.random.default_rng(5)
    for trial in range(40):
        n_behaviors = int(rng.integers(1, 10))
        n_contexts = int(rng.integers(n_behaviors, 30))
        names = [f"b{i}" for i in rng.permutation(n_behaviors)]
        owner = [names[i] if i < n_behaviors else names[rng.integers(n_behaviors)] for i in range(n_contexts)]
        context_behavior = pd.Series(owner, index=[f"c{i}" for i in range(n_contexts)]).sample(
            frac=1, random_state=trial
        )
        weights = rng.random((30, n_contexts)) ** 7 * 10.0 ** rng.integers(-8, 8, size=(30, 1))
        weights[rng.random(weights.shape) < 0.3] = 0.0
        weights[0], weights[1] = 0.0, 5e-324
        table, behaviors = behavior_weight_rows(weights, context_behavior)
        assert list(behaviors) == list(pd.unique(context_behavior))
        seconds = pd.Series(rng.random(n_behaviors) * 20 + 0.5, index=names)
        values = behavior_value_rows(table, behaviors, seconds, 0.001, "per_second")
        for row, w in enumerate(weights):
            expected = one_set(pd.Series(w, index=context_behavior.index), context_behavior)
            np.testing.assert_array_equal(table[row], expected.to_numpy())
            np.testing.assert_array_equal(values[row], ((expected + 0.001) / seconds[expected.index]).to_numpy())
    assert np.array_equal(behavior_weight_rows(np.zeros((1, 3)), pd.Series(["a", "b", "a"]))[0], [[0.5, 0.5]])
