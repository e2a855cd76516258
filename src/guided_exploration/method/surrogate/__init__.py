"""Surrogate reliability weights w_{q,c} for a novel predicate q (Eq. 3, 5, 6) and the
behavior values v(b) they give (Eq. 4).

Each estimator is one small class registered by name (``make_estimator("lex", k=3)``);
``fit`` takes the :class:`SurrogateInputs` and ``context_weights(q)`` gives w_{q,c}.
The behavior level follows the authors' code: the weights of a behavior's contexts are
summed and normalised over behaviors (:func:`behavior_weights`), then Eq. 4 adds
epsilon, optionally per second (:func:`behavior_values`). Fidelity ``paper``
(protocols.fidelity) runs the same estimators on behavior-level kappas instead, behaviors
standing for contexts (surrogate.values), but for those ``behavior_from_contexts``
(norms), whose behavior weights are always the sums of their context weights.

Beside the paper's estimators, some that need no behavior annotator: ``prior`` and
``lex_all`` (the authors' ``prior_kappa`` and ``cos_avg_kappa``), ``norms`` (modality
norms of the word), ``text`` and ``text+lex`` (the word's similarity to a description of
each behavior in place of A(q,b)); beyond.priors scores their agreement with A(p,b).

``base``: the interface and the behavior level; ``estimators``: the estimators;
``values``: the surrogate stage's tables for each protocol kind."""

from guided_exploration.method.surrogate import estimators  # noqa: F401  (registers the estimators)
from guided_exploration.method.surrogate.base import (
    ESTIMATORS,
    VALUES,
    SurrogateEstimator,
    SurrogateInputs,
    behavior_values,
    behavior_weights,
    build,
    check_estimators,
    long_table,
    make_estimator,
    needing,
    register,
)

__all__ = [
    "ESTIMATORS",
    "VALUES",
    "SurrogateEstimator",
    "SurrogateInputs",
    "behavior_values",
    "behavior_weights",
    "build",
    "check_estimators",
    "long_table",
    "make_estimator",
    "needing",
    "register",
]
