"""Agreement of binary decisions with the truth: Cohen's kappa (the metric and the
reliability weight w_{p,c}) and the authors' rescaled accuracy (to compare with the
published figures only).

Labels are booleans or numbers in {-1, 0, +1}; only +1 (True) is positive, so a tie
(0, Eq. 1) counts as negative. Negative kappas are returned as they are: a caller that
wants a reliability weight clips at 0 itself."""

from __future__ import annotations

import numpy as np


def _positive(y, name: str) -> np.ndarray:
    y = np.asarray(y)
    if y.dtype == bool:
        return y
    if not np.isin(y, (-1, 0, 1)).all():
        raise ValueError(f"{name}: labels must be bool or in {{-1, 0, +1}}, got {np.unique(y)[:5].tolist()}")
    return y == 1


def _pair(y_true, y_pred) -> tuple[np.ndarray, np.ndarray]:
    t, p = _positive(y_true, "y_true"), _positive(y_pred, "y_pred")
    if t.ndim != 1 or t.shape != p.shape:
        raise ValueError(f"y_true and y_pred must be 1-D of equal length, got {t.shape} and {p.shape}")
    if not len(t):
        raise ValueError("kappa of no decisions is undefined")
    return t, p


def cohen_kappa(y_true, y_pred) -> float:
    """Cohen's kappa of ``y_pred`` against ``y_true``.

    Degenerate case: when truth and predictions are one and the same class everywhere,
    chance agreement is 1 and the formula is 0/0 (sklearn returns nan). We return 1.0:
    the agreement is perfect, and it is the limit of kappa for perfect agreement. It
    cannot happen when the truth holds both classes, which our selection of predicates
    guarantees for every kappa the pipeline reports. A constant prediction that is
    wrong somewhere is not degenerate: it scores 0 (e.g. a constant "no" on 12
    negatives and 4 positives)."""
    from sklearn.metrics import cohen_kappa_score

    t, p = _pair(y_true, y_pred)
    if (t == p).all() and (t == t[0]).all():
        return 1.0
    return float(cohen_kappa_score(t, p, labels=[False, True]))


def reference_kappa(y_true, y_pred) -> float:
    """The authors' "kappa": (acc - 1/n) / (1 - 1/n) with n the number of decisions.

    Their code took chance agreement as 1/n, so this is a rescaled accuracy, not Cohen's
    kappa (a constant "no" on 12 negatives and 4 positives scores 0.73, Cohen's 0)."""
    t, p = _pair(y_true, y_pred)
    tp, fp, fn, tn = confusion_counts(t, p)
    return float(reference_kappa_counts(tp, fp, fn, tn))


def confusion_counts(y_true, y_pred, axis: int = -1) -> tuple[np.ndarray, ...]:
    """(tp, fp, fn, tn) counted along ``axis``; the arrays broadcast, so decisions of
    shape (repetitions, objects) against labels of shape (objects,) give one confusion
    matrix per repetition."""
    t, p = np.broadcast_arrays(_positive(y_true, "y_true"), _positive(y_pred, "y_pred"))
    return (
        np.sum(t & p, axis=axis),
        np.sum(~t & p, axis=axis),
        np.sum(t & ~p, axis=axis),
        np.sum(~t & ~p, axis=axis),
    )


def cohen_kappa_counts(tp, fp, fn, tn) -> np.ndarray:
    """Cohen's kappa of many confusion matrices at once, elementwise over the arrays;
    the same values as :func:`cohen_kappa` (1.0 in its degenerate case). Integer counts
    are exact; float counts (a weighted sum of confusion matrices) are accepted too."""
    tp, fp, fn, tn = (_counts(x) for x in (tp, fp, fn, tn))
    n = _total(tp, fp, fn, tn)
    # kappa = (n * agreements - E) / (n^2 - E), E = n^2 * chance agreement: exact in integers.
    chance = (tp + fp) * (tp + fn) + (fn + tn) * (fp + tn)
    numerator = n * (tp + tn) - chance
    denominator = n * n - chance
    degenerate = denominator == 0
    return np.where(degenerate, 1.0, numerator / np.where(degenerate, 1, denominator))


def reference_kappa_counts(tp, fp, fn, tn) -> np.ndarray:
    """The authors' rescaled accuracy (see :func:`reference_kappa`), elementwise."""
    tp, fp, fn, tn = (np.asarray(x, dtype=np.int64) for x in (tp, fp, fn, tn))
    n = _total(tp, fp, fn, tn)
    if (n < 2).any():
        raise ValueError("the reference kappa needs at least 2 decisions (1 - 1/n > 0)")
    return ((tp + tn) / n - 1 / n) / (1 - 1 / n)


WEIGHT_METRICS = ("cohen", "reference")


def weight_counts(tp, fp, fn, tn, metric: str = "cohen") -> np.ndarray:
    """A reliability weight from confusion counts: Cohen's kappa (``cohen``) or the
    authors' formula (``reference``), clipped at 0, elementwise."""
    if metric == "cohen":
        value = cohen_kappa_counts(tp, fp, fn, tn)
    elif metric == "reference":
        value = reference_kappa_counts(tp, fp, fn, tn)
    else:
        raise ValueError(f"unknown weight metric {metric!r}; known: {', '.join(WEIGHT_METRICS)}")
    return np.maximum(0.0, value)


def _counts(x) -> np.ndarray:
    x = np.asarray(x)
    return x.astype(np.float64) if np.issubdtype(x.dtype, np.floating) else x.astype(np.int64)


def _total(tp, fp, fn, tn) -> np.ndarray:
    counts = np.stack(np.broadcast_arrays(tp, fp, fn, tn))
    if (counts < 0).any():
        raise ValueError("confusion counts must be non-negative")
    n = counts.sum(axis=0)
    if (n == 0).any():
        raise ValueError("kappa of no decisions is undefined")
    return n
