"""The estimators that need no behavior annotators (prior, lex_all, norms, text,
text+lex), the modality norms and behavior descriptions they read, and their agreement
with the annotators (priors.py): hand cases, and the real Exp 2 data (a fresh fetch)."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from guided_exploration import datasets
from guided_exploration.beyond import priors
from guided_exploration.common.errors import DataError
from guided_exploration.embedding import similarity
from guided_exploration.embedding import vectors as embeddings
from guided_exploration.method.classifiers import ClassifierSpec
from guided_exploration.method.surrogate import SurrogateInputs, behavior_weights, make_estimator
from guided_exploration.method.surrogate import values as exp2_values
from guided_exploration.protocols.budget import contexts as exp2_contexts
from guided_exploration.protocols.budget import setup as exp2_setup
from guided_exploration.results.data_report import data_report

from .test_bad_input import make_custom, read_custom

CONTEXTS = pd.Series({"a__x": "a", "a__y": "a", "b__x": "b", "c__x": "c"})
KNOWN = pd.DataFrame(
    {"a__x": [0.8, 0.0, 0.4], "a__y": [0.2, 0.6, 0.0], "b__x": [0.0, 0.3, 0.6], "c__x": [0.0, 0.1, 0.0]},
    index=["p1", "p2", "p3"],
)
POSCOS = pd.DataFrame(
    [
        [1.0, 0.5, 0.5, 0.9, np.nan],
        [0.5, 1.0, 0.5, 0.6, np.nan],
        [0.5, 0.5, 1.0, 0.3, np.nan],
        [0.9, 0.6, 0.3, 1.0, np.nan],
        [np.nan] * 5,
    ],
    index=["p1", "p2", "p3", "q", "oov"],
    columns=["p1", "p2", "p3", "q", "oov"],
)


def tiny(**fields) -> SurrogateInputs:
    return SurrogateInputs(CONTEXTS, KNOWN, POSCOS, **fields)


# prior, lex_all on hand-made frames ---------------------------------------------------
def test_prior_is_the_mean_of_the_known_weights():
    weights = make_estimator("prior").fit(tiny()).context_weights("q")
    assert weights.to_dict() == pytest.approx({"a__x": 0.4, "a__y": 0.8 / 3, "b__x": 0.3, "c__x": 0.1 / 3})
    # The caller leaves q out; prior leaves it out too when it is known.
    assert make_estimator("prior").fit(tiny()).context_weights("p1")["a__x"] == pytest.approx(0.2)


def test_lex_all_is_the_poscos_weighted_mean_over_every_known_predicate():
    estimator = make_estimator("lex_all").fit(tiny())
    expected = (0.9 * KNOWN.loc["p1"] + 0.6 * KNOWN.loc["p2"] + 0.3 * KNOWN.loc["p3"]) / 1.8
    assert estimator.context_weights("q").to_numpy() == pytest.approx(expected.to_numpy())
    assert not estimator.falls_back("q")


def test_lex_all_falls_back_to_uniform_without_vector():
    estimator = make_estimator("lex_all").fit(tiny())
    assert estimator.falls_back("oov") and estimator.falls_back("absent")
    assert estimator.context_weights("oov").tolist() == [0.25] * 4


# norms and text on hand-made frames -----------------------------------------------------
MODALITY = pd.Series({"a__x": "x", "a__y": "y", "b__x": "x", "c__x": "z"})
NORMS = pd.DataFrame({"x": [0.7, 0.0], "y": [0.3, 0.0], "w": [0.0, 1.0]}, index=["q", "elsewhere"])


def test_norms_weights_are_the_modality_strengths_normalised_over_contexts():
    estimator = make_estimator("norms").fit(tiny(context_modality=MODALITY, norms=NORMS))
    # x twice (0.7 each), y once (0.3), z has no norm (0): sum 1.7.
    assert estimator.context_weights("Q").to_dict() == pytest.approx(
        {"a__x": 0.7 / 1.7, "a__y": 0.3 / 1.7, "b__x": 0.7 / 1.7, "c__x": 0.0}
    )
    assert not estimator.falls_back("q")
    # A word only of a modality without contexts, or not in the norms: uniform.
    for word in ("elsewhere", "absent"):
        assert estimator.falls_back(word) and estimator.context_weights(word).tolist() == [0.25] * 4


def test_norms_needs_the_norms():
    with pytest.raises(ValueError, match="modality norms"):
        make_estimator("norms").fit(tiny(context_modality=MODALITY))


SIMILAR = pd.DataFrame(
    {"a": [0.6, -0.2, np.nan], "b": [0.2, -0.1, np.nan], "c": [-0.3, -0.4, np.nan]}, index=["q", "far", "oov"]
)


def test_text_is_eq5_with_the_clipped_description_cosine():
    estimator = make_estimator("text").fit(tiny(behavior_similarity=SIMILAR))
    assert estimator.context_weights("q").to_dict() == pytest.approx(
        {"a__x": 0.3, "a__y": 0.3, "b__x": 0.2, "c__x": 0.0}
    )
    for word in ("far", "oov", "absent"):
        assert estimator.falls_back(word) and estimator.context_weights(word).tolist() == [0.25] * 4


def test_text_lex_is_the_product_of_text_and_lex():
    inputs = tiny(behavior_similarity=SIMILAR)
    product = make_estimator("text").fit(inputs).context_weights("q") * make_estimator("lex", k=2).fit(
        inputs
    ).context_weights("q")
    estimator = make_estimator("text+lex", k=2).fit(inputs)
    assert estimator.context_weights("q").to_numpy() == pytest.approx(product.to_numpy())
    assert not estimator.falls_back("q") and estimator.falls_back("far")


# the agreement on hand cases ----------------------------------------------------------
def long_weights(rows: dict[str, dict[str, dict[str, float]]], fallback: set[str] = frozenset()) -> pd.DataFrame:
    return pd.DataFrame(
        [
            {
                "estimator": e,
                "predicate": p,
                "repetition": -1,
                "object": -1,
                "behavior": b,
                "weight": w,
                "value": w + 0.001,
                "fallback": p in fallback,
            }
            for e, by_predicate in rows.items()
            for p, weights in by_predicate.items()
            for b, w in weights.items()
        ]
    )


A = pd.DataFrame({"look": [1.0, 0.0], "lift": [0.5, 0.0], "drop": [0.0, 0.0]}, index=["red", "none"])


def test_agreement_perfect_ranking_constant_weights_and_ties():
    values = long_weights(
        {
            "good": {"red": {"look": 0.6, "lift": 0.3, "drop": 0.1}},
            "uniform": {"red": {"look": 1 / 3, "lift": 1 / 3, "drop": 1 / 3}},
            "lex": {"red": {"look": 0.1, "lift": 0.3, "drop": 0.6}},
        }
    )
    result = priors.agreement(values, A, ["good", "uniform", "lex", "random"], seed=0)
    good = result["good"]
    assert good["per_predicate"]["red"] == {"spearman": pytest.approx(1.0), "top_behavior": "look", "top_marked": 1.0}
    assert good["spearman_mean"] == pytest.approx(1.0) and good["top_marked_rate"] == 1.0
    assert good["n_predicates"] == 1 and good["n_undefined"] == 0
    # Uniform weights: no rank correlation; the three tied tops share the credit (2 of 3 marked).
    uniform = result["uniform"]
    assert uniform["per_predicate"]["red"]["spearman"] is None and uniform["n_undefined"] == 1
    assert uniform["spearman_mean"] is None and uniform["top_marked_rate"] == pytest.approx(2 / 3)
    assert result["lex"]["per_predicate"]["red"] == {
        "spearman": pytest.approx(-1.0),
        "top_behavior": "drop",
        "top_marked": 0.0,
    }
    assert result["good"]["vs_lex"]["spearman"]["diff"] == pytest.approx(2.0)
    assert "random" in result["skipped"]
    assert "| good | 1.000 [1.000, 1.000] | 1.000" in priors.markdown(result)


def test_agreement_counts_undefined_annotations_and_fallbacks():
    values = long_weights(
        {"norms": {"none": {"look": 0.5, "lift": 0.3, "drop": 0.2}, "red": {"look": 0.4, "lift": 0.4, "drop": 0.2}}},
        {"red"},
    )
    result = priors.agreement(values, A, ["norms"])["norms"]
    assert result["per_predicate"]["none"]["spearman"] is None  # no annotator marked anything
    assert result["per_predicate"]["red"]["top_behavior"] == "look,lift"
    assert result["n_undefined"] == 1 and result["fallbacks"] == 1 and result["n_predicates"] == 2


# the real data ----------------------------------------------------------------------
def norms_of(ds: datasets.Dataset) -> pd.DataFrame:
    return ds.modality_norms.set_index("word")


def test_ispy32_carries_the_modality_norms(ispy32):
    norms = norms_of(ispy32)
    assert len(norms) == 1001 and set(norms.columns) == {"audio", "haptics", "color", "fpfh", "fc7"}
    assert np.allclose(norms.sum(axis=1), 1.0)
    # Visual is split equally among the three look modalities.
    assert (norms["color"] == norms["fc7"]).all() and (norms["color"] == norms["fpfh"]).all()
    # "faint" is listed as an adjective and as a noun: the adjective row is kept (Auditory 2.33...).
    assert norms.loc["faint", "audio"] == pytest.approx(2.3333333333 / (2.3333333333 + 0.619047619 + 2.7619047619))
    in_norms = set(ispy32.predicates["predicate"]) & set(norms.index)
    assert len(in_norms) == 42  # as datasets/README.md says
    report = data_report(ispy32)
    assert (report["n_norm_words"], report["n_predicates_in_norms"], report["n_test_predicates_in_norms"]) == (
        1001,
        42,
        28,
    )


def test_norms_send_heavy_to_the_haptic_contexts_and_rattles_falls_back(ispy32):
    contexts = ispy32.contexts
    inputs = SurrogateInputs.from_tables(contexts, norms=norms_of(ispy32))
    estimator = make_estimator("norms").fit(inputs)
    norms = norms_of(ispy32)
    assert norms.loc["heavy"].idxmax() == "haptics"
    weights = estimator.context_weights("heavy").sort_values(ascending=False)
    n_haptic = int((contexts["enabled"] & (contexts["modality"] == "haptics")).sum())
    assert all(c.endswith("__haptics") for c in weights.index[:n_haptic])
    assert weights.iloc[0] > weights.iloc[n_haptic]
    assert behavior_weights(weights, inputs.context_behavior).idxmin() == "look"
    assert "rattles" in set(ispy32.predicates["predicate"]) and "rattles" not in norms.index
    assert estimator.falls_back("rattles")
    assert np.allclose(estimator.context_weights("rattles"), 1.0 / len(inputs.context_behavior))


def test_text_with_minilm_ranks_lift_above_look_for_heavy(ispy32, params):
    config = {"backend": "minilm", "device": "cpu"}
    descriptions = embeddings.check_descriptions(
        params["dataset"]["ispy32"]["descriptions"], list(ispy32.behaviors["behavior"]), "descriptions"
    )
    kv = embeddings.load_backend(config, words=["heavy"])
    vectors, _ = embeddings.predicate_vectors(kv, ["heavy"])
    cosines = similarity.description_cosines(
        vectors, ["heavy"], embeddings.description_vectors(config, descriptions, kv)
    )
    inputs = SurrogateInputs.from_tables(ispy32.contexts, behavior_similarity=cosines)
    wb = behavior_weights(make_estimator("text").fit(inputs).context_weights("heavy"), inputs.context_behavior)
    assert wb["lift"] > wb["look"]


def test_descriptions_must_cover_every_behavior():
    with pytest.raises(DataError, match=r"dataset.x.descriptions: behavior 'lift' has no description"):
        embeddings.check_descriptions({"look": "Look at it."}, ["look", "lift"], "dataset.x.descriptions")
    with pytest.raises(DataError, match="'shake' is not a behavior"):
        embeddings.check_descriptions(
            {"look": "a", "lift": "b", "shake": "c"}, ["look", "lift"], "dataset.x.descriptions"
        )


@pytest.fixture(scope="module")
def real(ispy32, params):
    """Behavior values of every Exp 2 test predicate for the estimators that need no
    annotator, with ba and uniform beside them (glove50 for lex and text)."""
    setup = exp2_setup.Setup.of(ispy32)
    spec = ClassifierSpec.from_params(params["protocol"]["exp2"]["classifier"])
    weights = exp2_contexts.context_weights(setup, spec, jobs=2)
    predicates = list(ispy32.predicates["predicate"])
    kv = embeddings.load_backend({"backend": "glove50"})
    vectors, _ = embeddings.predicate_vectors(kv, predicates)
    descriptions = embeddings.check_descriptions(
        params["dataset"]["ispy32"]["descriptions"], setup.behaviors, "descriptions"
    )
    cosines = similarity.description_cosines(
        vectors, predicates, embeddings.description_vectors({"backend": "glove50"}, descriptions, kv)
    )
    names = ["uniform", "lex", "ba", "prior", "lex_all", "norms", "text", "text+lex"]
    poscos = similarity.poscos_matrix(vectors, predicates)
    _, values = exp2_values.surrogate_values(setup, weights, poscos, names, 3, 0.001, "paper", 2, 0, None, cosines)
    return setup, names, values, weights, poscos


def test_agreement_on_the_real_test_predicates(ispy32, real):
    setup, names, values, _, _ = real
    result = priors.agreement(values, ispy32.behavior_annotations, names, seed=0)
    annotated = ispy32.behavior_annotations.pivot(index="predicate", columns="behavior", values="score").reindex(
        setup.test
    )
    n_annotated = int(annotated.notna().any(axis=1).sum())
    assert n_annotated == len(setup.test) == 48
    for name in names:
        cell = result[name]
        assert cell["n_predicates"] == n_annotated
        assert math.isfinite(cell["top_marked_rate"]) and 0 <= cell["top_marked_rate"] <= 1
        if name != "uniform":
            assert (
                math.isfinite(cell["spearman_mean"])
                and cell["spearman_ci_low"] <= cell["spearman_mean"] <= cell["spearman_ci_high"]
            )
    assert result["ba"]["spearman_mean"] == pytest.approx(1.0)  # ba's weights are A itself
    assert result["uniform"]["n_undefined"] == n_annotated
    # 28 of the 48 test predicates are in the norms: the others fall back and are counted.
    norms = norms_of(ispy32)
    assert result["norms"]["fallbacks"] == sum(p not in norms.index for p in setup.test) == 20
    assert set(result["norms"]["vs_lex"]) == {"spearman", "top_marked"}
    assert "| norms |" in priors.markdown(result)
    json.dumps(result, allow_nan=False)  # priors.json as it is


def test_the_paper_estimators_do_not_depend_on_the_new_ones(ispy32, real):
    """uniform, lex and ba give the same values run alone, without the description
    similarity, as beside the new estimators."""
    _, _, values, weights, poscos = real
    paper = ["uniform", "lex", "ba"]
    small = exp2_setup.Setup.of(ispy32, ["heavy", "red"])
    _, alone = exp2_values.surrogate_values(small, weights, poscos, paper, 3, 0.001, "paper", 2, 0)
    beside = values[values["estimator"].isin(paper) & values["predicate"].isin(["heavy", "red"])]
    key = ["estimator", "predicate", "behavior"]
    pd.testing.assert_frame_equal(
        alone.sort_values(key).reset_index(drop=True)[key + ["weight", "value"]],
        beside.sort_values(key).reset_index(drop=True)[key + ["weight", "value"]],
    )


# custom layout: modality_norms.csv ----------------------------------------------------
def test_custom_modality_norms(tmp_path):
    root = make_custom(tmp_path / "mine")
    (root / "modality_norms.csv").write_text("word,color,haptics\nred,4.0,1.0\nsquishy,0,2\n")
    norms = read_custom(root).modality_norms.set_index("word")
    assert norms.loc["red"].to_dict() == pytest.approx({"color": 0.8, "haptics": 0.2})
    assert norms.loc["squishy", "haptics"] == 1.0
    assert read_custom(make_custom(tmp_path / "none")).modality_norms is None


@pytest.mark.parametrize(
    "text,pattern",
    [
        ("word,color,sound\nred,1,1\n", r"row 1: column 'sound' is not a modality"),
        ("word,color\nred,x\n", r"row 2: column 'color': 'x' is not a number"),
        ("word,color\nred,1\nred,2\n", r"row 3: word 'red' listed twice \(first at row 2\)"),
        ("word,color\nred,-1\n", r"row 2: modality strengths of 'red' must be numbers >= 0"),
        ("word,color\nred,0\n", r"row 2: the modality strengths of 'red' sum to 0"),
    ],
)
def test_bad_custom_modality_norms(tmp_path, text, pattern):
    root = make_custom(tmp_path / "mine")
    (root / "modality_norms.csv").write_text(text)
    with pytest.raises(DataError, match=pattern) as info:
        read_custom(root)
    assert str(root / "modality_norms.csv") in str(info.value)


# Exp 1 (icra2014: no norms, no descriptions) ---------------------------------------------
def test_exp1_runs_prior_and_lex_all_and_skips_norms_and_text(tmp_path, monkeypatch, params, icra2014):
    from guided_exploration import protocols
    from guided_exploration.method.surrogate import values as count_values
    from guided_exploration.protocols.count import setup as count_setup

    monkeypatch.chdir(tmp_path)
    datasets.write(icra2014, tmp_path / "data" / "processed" / "icra2014")
    names = ["uniform", "lex", "prior", "lex_all", "norms", "text", "text+lex"]
    exp1 = protocols.load("exp1", {**params, "estimator": {**params["estimator"], "names": names}})
    assert exp1.estimators == ["uniform", "lex", "prior", "lex_all"]
    assert exp1.skipped == {
        "norms": "icra2014 has no modality norms",
        "text": "icra2014 has no behavior descriptions",
        "text+lex": "icra2014 has no behavior descriptions",
    }
    setup = count_setup.Setup.of(icra2014, 1, 12, 0)
    rng = np.random.default_rng(0)
    contexts = list(setup.context_behavior.index)
    weights = pd.DataFrame(
        [
            {"repetition": 0, "objects": o, "predicate": p, "context": c, "weight": float(rng.random())}
            for o in ("explored", "test")
            for p in setup.predicates
            for c in contexts
        ]
    )
    predicates = setup.predicates
    vectors, _ = embeddings.predicate_vectors(embeddings.load_backend({"backend": "glove50"}), predicates)
    values = count_values.behavior_value_table(
        setup,
        weights,
        {"glove50": similarity.poscos_matrix(vectors, predicates)},
        exp1.estimators,
        {**params["estimator"], "ties": "exact"},
    )
    assert set(values["estimator"]) == set(exp1.estimators)
    sums = values.groupby(["estimator", "predicate"])["weight"].sum()
    assert np.allclose(sums, 1.0)
    # prior is the same for every word but its own left out; lex_all differs from prior.
    prior = values[values["estimator"] == "prior"].set_index(["predicate", "behavior"])["weight"]
    lex_all = values[values["estimator"] == "lex_all"].set_index(["predicate", "behavior"])["weight"]
    assert not np.allclose(prior, lex_all)
