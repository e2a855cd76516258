"""Eq. 1: d(p,o) = sign(sum_c w_{p,c} G_{p,c}(o)); a tie (0) counts as negative."""

from __future__ import annotations

import numpy as np


def decide(weights: np.ndarray, means: np.ndarray) -> np.ndarray:
    """Decisions (+1/-1) from reliability weights and mean context predictions, both
    shaped (..., contexts); contexts a policy did not explore carry weight 0."""
    score = (weights * means).sum(axis=-1)
    return np.where(score > 0, 1, -1).astype(np.int8)
