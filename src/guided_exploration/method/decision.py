"""Eq. 1: d(p,o) = sign(sum_c w_{p,c} G_{p,c}(o)); a tie (0) counts as negative.

The vote sum_c w_{p,c} G_{p,c}(o) itself (:func:`vote`) is the decision's margin: a
continuous score of how sure the decision is, which the AUC ranks (results.scoring).

The combinations (``classifier.combine``; Eq. 1 stays the default) keep Eq. 1's form,
sign(sum_c w'_c G_c(o)) with a tie negative, and only transform the reliability weights
w_c of the explored contexts:

- ``eq1``: w'_c = w_c (the paper).
- ``power``: w'_c = w_c ** p (p = ``combine_param``; p > 1 sharpens towards the strong contexts).
- ``threshold``: w'_c = w_c if w_c >= t else 0 (t = ``combine_param``).
- ``top``: w'_c = w_c for the m heaviest contexts of the object (ties at the m-th weight
  included), 0 for the others (m = ``combine_param``)."""

from __future__ import annotations

import numpy as np


def vote(weights: np.ndarray, means: np.ndarray) -> np.ndarray:
    """The Eq. 1 vote sum_c w_c G_c(o) from reliability weights and mean context
    predictions, both shaped (..., contexts); contexts a policy did not explore carry
    weight 0."""
    return (weights * means).sum(axis=-1)


def sign(votes: np.ndarray) -> np.ndarray:
    """Decisions (+1/-1) from votes: positive above 0, a tie (0) negative."""
    return np.where(votes > 0, 1, -1).astype(np.int8)


def decide(weights: np.ndarray, means: np.ndarray) -> np.ndarray:
    """Decisions (+1/-1) from reliability weights and mean context predictions (:func:`vote`)."""
    return sign(vote(weights, means))


def transform_weights(weights: np.ndarray, combine: str = "eq1", param: float | None = None) -> np.ndarray:
    """w' from w (shaped (..., contexts), >= 0)."""
    if combine == "eq1":
        return weights
    if combine == "power":
        return np.where(weights > 0, np.power(weights, param), 0.0)
    if combine == "threshold":
        return np.where(weights >= param, weights, 0.0)
    if combine == "top":
        m = int(param)
        if m >= weights.shape[-1]:
            return weights
        kth = -np.sort(-weights, axis=-1)[..., m - 1 : m]
        return np.where(weights >= kth, weights, 0.0)
    raise ValueError(f"unknown combine {combine!r}")


def combine_vote(
    weights: np.ndarray, means: np.ndarray, combine: str = "eq1", param: float | None = None
) -> np.ndarray:
    """The vote (the decision's margin) as :func:`guided_exploration.method.decision.vote` on transformed weights."""
    return vote(transform_weights(weights, combine, param), means)


def combine_decide(
    weights: np.ndarray, means: np.ndarray, combine: str = "eq1", param: float | None = None
) -> np.ndarray:
    """Decisions (+1/-1): the sign of :func:`combine_vote` (a tie negative)."""
    return sign(combine_vote(weights, means, combine, param))
