"""Cohen's kappa (the metric) and the authors' rescaled accuracy (the published one)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn.metrics import cohen_kappa_score

from guided_exploration.common.kappa import (
    cohen_kappa,
    cohen_kappa_counts,
    confusion_counts,
    reference_kappa,
    reference_kappa_counts,
)


def vectors(tp: int, fp: int, fn: int, tn: int) -> tuple[np.ndarray, np.ndarray]:
    """Truth and predictions in {-1, +1} with the given confusion matrix."""
    truth = np.array([1] * tp + [-1] * fp + [1] * fn + [-1] * tn)
    pred = np.array([1] * tp + [1] * fp + [-1] * fn + [-1] * tn)
    return truth, pred


CONFUSIONS = [(5, 1, 2, 8), (3, 3, 3, 3), (0, 4, 4, 0), (10, 0, 0, 6), (1, 0, 9, 6), (7, 2, 0, 1), (0, 0, 4, 12)]


@pytest.mark.parametrize("counts", CONFUSIONS)
def test_cohen_kappa_matches_sklearn(counts):
    truth, pred = vectors(*counts)
    expected = cohen_kappa_score(truth, pred)
    assert cohen_kappa(truth, pred) == pytest.approx(expected)
    assert cohen_kappa_counts(*counts) == pytest.approx(expected)


def test_counts_are_vectorised():
    tp, fp, fn, tn = (np.array(column) for column in zip(*CONFUSIONS))
    kappas = cohen_kappa_counts(tp, fp, fn, tn)
    assert kappas.shape == (len(CONFUSIONS),)
    assert kappas == pytest.approx([cohen_kappa_score(*vectors(*c)) for c in CONFUSIONS])


def test_method_case_constant_no():
    """METHOD.md: a constant "no" on 12 negatives and 4 positives."""
    truth, pred = vectors(tp=0, fp=0, fn=4, tn=12)
    assert cohen_kappa(truth, pred) == 0.0
    assert reference_kappa(truth, pred) == pytest.approx((0.75 - 1 / 16) / (1 - 1 / 16))
    assert round(reference_kappa(truth, pred), 2) == 0.73
    assert reference_kappa_counts(0, 0, 4, 12) == pytest.approx(0.7333, abs=1e-4)


def test_negative_kappa_is_not_clipped():
    truth, pred = vectors(tp=0, fp=8, fn=8, tn=0)
    assert cohen_kappa(truth, pred) == pytest.approx(-1.0)
    assert cohen_kappa_counts(0, 8, 8, 0) == pytest.approx(-1.0)
    assert reference_kappa(truth, pred) < 0


@pytest.mark.filterwarnings("ignore:.*label")  # sklearn warns on the degenerate case we define
@pytest.mark.parametrize("label", [1, -1])
def test_degenerate_one_class_everywhere_is_full_agreement(label):
    y = np.full(6, label)
    assert np.isnan(cohen_kappa_score(y, y))  # what sklearn does, and why we define it
    assert cohen_kappa(y, y) == 1.0
    tp, fp, fn, tn = confusion_counts(y, y)
    assert cohen_kappa_counts(tp, fp, fn, tn) == 1.0


def test_constant_truth_with_a_wrong_prediction_is_not_degenerate():
    truth = np.ones(4, dtype=int)
    pred = np.array([1, 1, 1, -1])
    assert cohen_kappa(truth, pred) == pytest.approx(0.0)
    assert cohen_kappa_counts(*confusion_counts(truth, pred)) == pytest.approx(0.0)


def test_label_encodings_agree():
    truth, pred = vectors(5, 1, 2, 8)
    as_bool = cohen_kappa(truth > 0, pred > 0)
    as_zero_one = cohen_kappa((truth > 0).astype(int), (pred > 0).astype(int))
    assert cohen_kappa(truth, pred) == as_bool == as_zero_one


def test_tie_counts_as_negative():
    truth = np.array([1, 1, -1, -1])
    assert cohen_kappa(truth, [1, 0, -1, 0]) == cohen_kappa(truth, [1, -1, -1, -1])


@pytest.mark.parametrize(
    "y_true, y_pred",
    [([1, 2], [1, -1]), ([1, -1], [1]), ([], []), ([0.5, 1], [1, 1])],
)
def test_bad_input_raises(y_true, y_pred):
    with pytest.raises(ValueError):
        cohen_kappa(y_true, y_pred)


def test_reference_kappa_needs_two_decisions():
    with pytest.raises(ValueError, match="at least 2"):
        reference_kappa([1], [1])


def test_counts_reject_empty_and_negative():
    with pytest.raises(ValueError):
        cohen_kappa_counts(0, 0, 0, 0)
    with pytest.raises(ValueError):
        cohen_kappa_counts(1, -1, 2, 3)


def test_confusion_counts_broadcast_over_repetitions():
    truth = np.array([1, 1, -1, -1])
    decisions = np.array([[1, 1, -1, -1], [1, -1, 1, -1], [-1, -1, 1, 1]])
    tp, fp, fn, tn = confusion_counts(truth, decisions)
    assert tp.tolist() == [2, 1, 0] and fp.tolist() == [0, 1, 2]
    assert fn.tolist() == [0, 1, 2] and tn.tolist() == [2, 1, 0]
    assert cohen_kappa_counts(tp, fp, fn, tn) == pytest.approx([1.0, 0.0, -1.0])


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.booleans(), st.booleans()), min_size=1, max_size=40))
def test_counts_agree_with_vectors(pairs):
    truth, pred = (np.array(v) for v in zip(*pairs))
    kappa = cohen_kappa(truth, pred)
    assert cohen_kappa_counts(*confusion_counts(truth, pred)) == pytest.approx(kappa)
    assert -1.0 <= kappa <= 1.0
    if len(np.unique(np.concatenate([truth, pred]))) == 2:
        assert kappa == pytest.approx(cohen_kappa_score(truth, pred))
    if len(truth) >= 2:
        accuracy = np.mean(truth == pred)
        n = len(truth)
        assert reference_kappa(truth, pred) == pytest.approx((accuracy - 1 / n) / (1 - 1 / n))
