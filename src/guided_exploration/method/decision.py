"""Eq. 1: d(p,o) = sign(sum_c w_{p,c} G_{p,c}(o)); a tie (0) counts as negative.

The vote sum_c w_{p,c} G_{p,c}(o) itself (:func:`vote`) is the decision's margin: a
continuous score of how sure the decision is, which the AUC ranks (scoring.py)."""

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
