"""The two fidelity modes (fidelity.py) on hand cases, and the oracle that does not see
the held-out object on the real data (three contexts of one predicate)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from sklearn.metrics import confusion_matrix

from guided_exploration.common.errors import DataError
from guided_exploration.common.kappa import weight_counts
from guided_exploration.config.params import compose
from guided_exploration.method.classifiers import ClassifierSpec, KernelCache
from guided_exploration.method.evaluation import heldout_counts
from guided_exploration.method.reliability import (
    behavior_kappas,
    label_vector,
    loo_counts,
    loo_counts_many,
    with_weights,
)
from guided_exploration.protocols.budget import setup as exp2_setup
from guided_exploration.protocols.fidelity import Fidelity

from .conftest import ROOT


# the weight formula ---------------------------------------------------------------------
def test_authors_weights_are_their_formula_on_a_hand_case():
    # 16 observations: 1 true positive, 3 missed, 12 true negatives: accuracy 13/16.
    counts = pd.DataFrame(
        {"predicate": ["p", "p"], "context": ["a__x", "b__x"], "tp": [1, 0], "fp": [0, 8], "fn": [3, 8], "tn": [12, 0]}
    )
    authors = with_weights(counts, Fidelity("authors").weight_metric)["weight"].tolist()
    # (13/16 - 1/16) / (1 - 1/16) = 12/15; all wrong: (0 - 1/16)/(15/16) < 0, clipped to 0.
    assert authors == pytest.approx([12 / 15, 0.0])
    # Cohen's kappa of the first: p_o = 13/16, p_e = (1/16)(4/16) + (15/16)(12/16) = 184/256.
    paper = with_weights(counts, Fidelity("paper").weight_metric)["weight"].tolist()
    assert paper == pytest.approx([(13 / 16 - 184 / 256) / (1 - 184 / 256), 0.0])


def test_behavior_kappa_is_cohen_of_the_weighted_confusion_matrices():
    """Paper mode: b's confusion matrix is sum_c w_{p,c} CM_{p,c} over b's contexts."""
    table = pd.DataFrame(
        {
            "predicate": ["p"] * 4,
            "context": ["a__x", "a__y", "b__x", "b__y"],
            "weight": [0.5, 0.25, 0.0, 0.0],
            "tp": [4, 2, 5, 1],
            "fp": [1, 0, 0, 1],
            "fn": [1, 3, 0, 1],
            "tn": [4, 5, 5, 1],
        }
    )
    context_behavior = pd.Series({"a__x": "a", "a__y": "a", "b__x": "b", "b__y": "b"})
    kappas = behavior_kappas(table, context_behavior, ["predicate"])
    # a: tp 2.5, fp 0.5, fn 1.25, tn 3.25 of 7.5: p_o = 5.75/7.5, p_e = 0.5*0.4 + 0.5*0.6 = 0.5.
    assert kappas.loc["p", "a"] == pytest.approx((5.75 / 7.5 - 0.5) / 0.5)
    assert kappas.loc["p", "b"] == 0.0  # every weight of b is 0
    alone = behavior_kappas(table.assign(weight=[0.5, 0, 0, 0]), context_behavior, ["predicate"])
    assert alone.loc["p", "a"] == pytest.approx(float(weight_counts(4, 1, 1, 4)))  # one context: its kappa


# the settings -----------------------------------------------------------------------------
def test_a_bad_fidelity_names_the_key():
    with pytest.raises(DataError, match=r"protocol\.exp2\.fidelity must be one of paper, authors, got 'author'"):
        Fidelity.of("author", "protocol.exp2.fidelity")
    assert Fidelity.of(None).mode == "paper"


def test_fidelity_override_composes(tmp_path):
    import yaml

    config = yaml.safe_load(compose(ROOT, ["protocol.exp2.fidelity=authors"], output=tmp_path / "p.yaml").read_text())
    assert config["protocol"]["exp2"]["fidelity"] == "authors"
    assert config["protocol"]["exp2_authors"]["fidelity"] == "authors"


def test_authors_settings():
    authors, paper = Fidelity("authors"), Fidelity("paper")
    behaviors = pd.DataFrame({"behavior": ["look", "press", "push"], "seconds": [0.8, 21.6, 20.3]})
    assert authors.behaviors(behaviors)["seconds"].tolist() == [0.8, 22.0, 22.0]
    assert paper.behaviors(behaviors) is behaviors
    similarity = pd.DataFrame([[1.0, np.nan], [np.nan, np.nan]], index=["red", "oov"], columns=["red", "oov"])
    assert authors.similarity(similarity).to_numpy().tolist() == [[1.0, 0.0], [0.0, 1.0]]
    assert authors.value("paper") == "per_second" and paper.value("paper") == "paper"
    assert authors.primary_metric == "kappa_reference" and paper.primary_metric == "kappa"


# the oracle does not see the held-out object --------------------------------------------
def test_oracle_weights_ignore_the_held_out_objects_features(ispy32):
    setup = exp2_setup.Setup.of(ispy32, ["heavy"])
    contexts = ["drop__audio", "lift__haptics", "push__haptics"]
    cubes = {c: ispy32.observations[c].cube(setup.unexplored) for c in contexts}
    labels = label_vector(ispy32, "heavy", setup.unexplored)
    spec = ClassifierSpec()
    o = 0
    other = int(np.flatnonzero(labels != labels[o])[0])
    changed = {c: cube.copy() for c, cube in cubes.items()}
    for cube in changed.values():
        cube[o] = cube[other]  # o now looks like an object of the other class
    before, after = heldout_counts(cubes, labels, spec), heldout_counts(changed, labels, spec)
    np.testing.assert_array_equal(before[:, :, o], after[:, :, o])  # oracle: fold o unchanged

    # oracle_upper reads o's own predictions: its counts may change (here they do).
    def upper(observations):
        return [
            loo_counts(
                KernelCache(spec, observations[c].reshape(-1, observations[c].shape[2])),
                labels,
                observations[c].shape[1],
            )
            for c in contexts
        ]

    assert upper(cubes) != upper(changed)


@pytest.mark.parametrize("kernel", ["rbf", "linear"])
def test_one_fold_per_held_out_object_serves_every_predicate(ispy32, kernel):
    """reliability.loo_counts_many builds each held-out object's kernel once for all
    predicates: its counts are those of fitting every (predicate, object) on its own, the
    way reliability.loo_counts did, a predicate with one class among the objects included."""
    objects = ispy32.objects["object"].to_numpy()[:10]
    spec = ClassifierSpec(kernel=kernel)
    predicates = ["heavy", "red", "empty", "tall"]
    labels = np.stack([label_vector(ispy32, p, objects) for p in predicates])
    labels[3] = 1  # one class only: every fit is the constant answer
    for context in ["drop__audio", "look__color"]:
        cube = ispy32.observations[context].cube(objects)
        n_trials = cube.shape[1]
        cache = KernelCache(spec, cube.reshape(-1, cube.shape[2]))
        rows = np.arange(len(objects) * n_trials).reshape(len(objects), n_trials)
        together = loo_counts_many(cache, labels, n_trials)
        for p, y in enumerate(labels):
            predicted = [
                cache.fit_predict(np.delete(rows, o, axis=0).ravel(), np.repeat(np.delete(y, o), n_trials), rows[o])
                for o in range(len(objects))
            ]
            tn, fp, fn, tp = confusion_matrix(np.repeat(y, n_trials), np.concatenate(predicted), labels=[-1, 1]).ravel()
            expected = [int(tp), int(fp), int(fn), int(tn)]
            assert together[p].tolist() == expected
            assert list(loo_counts(cache, y, n_trials)) == expected
