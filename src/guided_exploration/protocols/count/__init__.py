"""The ``count`` protocol kind, Experiment 1 (docs/method.md, 36 containers): leave one
predicate out; in each repetition the known predicates' reliability weights come from 12
explored objects sampled at random;
the held-out predicate q is learned on those 12 objects with N distinct behaviors
(N = 1..|B|, the same N at training and test time) and tested on the other 24.

Which objects train and test q (the paper is silent): q is trained on the run's 12
explored objects, all their observations of the N chosen behaviors, its weights
w_{q,c} re-estimated by leave-one-object-out over those 12 (as for the known
predicates), and tested on the 24 unexplored objects (Eq. 1 with the mean prediction
over each test object's observations).

No classifier depends on which behaviors are chosen, so every G_{p,c} of a run is fit
once (count.contexts.run_tables) and each (estimator, N) is a lookup. The columns speak the
engine's vocabulary (protocols.base.TRIAL): ``estimator``, ``budget`` (= N, distinct
behaviors), ``predicate``, ``repetition`` (a draw of the explored objects, which the paper calls a run).

:class:`CountProtocol` is the kind's configuration; each stage's work is in the module of
its name (contexts, surrogate, policies, evaluate, report)."""

from __future__ import annotations

from guided_exploration.common.errors import DataError
from guided_exploration.protocols.base import Protocol, register
from guided_exploration.protocols.count.setup import Setup

__all__ = ["CountProtocol"]


@register("count")
class CountProtocol(Protocol):
    """Exp 1: random explored sets per run, N distinct behaviors, no time budget."""

    budget_label = "N={budget}"

    def __init__(self, name: str, params: dict):
        super().__init__(name, params)
        if self.fidelity.authors:
            raise DataError(
                "params.yaml", f"protocol.{name}.fidelity: 'authors' is defined for Exp 2 (kind budget) only"
            )
        c = self.config
        self.setup = Setup.of(
            self.ds,
            c["repetitions"],
            c["n_explored"],
            self.seed,
            c.get("predicates"),
            c.get("explored_sampling", "stratified"),
            f"protocol.{name}",
        )
        self.counts = c.get("behavior_counts") or list(range(1, len(self.setup.behaviors) + 1))
        if any(not 1 <= n <= len(self.setup.behaviors) for n in self.counts):
            raise DataError(
                "params.yaml",
                f"protocol.{name}.behavior_counts must lie in 1..{len(self.setup.behaviors)}, got {self.counts}",
            )
