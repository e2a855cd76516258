"""Two readings of Exp 2, ``protocol.<exp>.fidelity`` (docs/protocols.md, "Fidelity modes"):

- ``paper``, the paper as written: reliability weights are Cohen's kappa (clipped at 0);
  Eq. 5 is A(q,b)/|C_b|; v(b) = w_(q,b) + epsilon (``estimator.value``); w_(q,b) is read
  as the authors' ``--use_behavior_decisions`` path does: each known predicate's
  behavior-level kappa on O_E (reliability.behavior_kappas), carried to q as each
  estimator carries context weights.
- ``authors``, the authors' code (thomason-jesse/object_exploration, default flags):
  weights (acc - 1/n)/(1 - 1/n) clipped at 0, for the known predicates and for the
  nested re-estimation in the evaluator; A(q,b) without 1/|C_b|; v(b) = (w + epsilon)/t(b)
  whatever ``estimator.value`` says; press and push cost 22 s; a word without a vector
  has similarity 0 to every other word; top-k ties compared with np.isclose; w_(q,b) = the
  sum of q's context weights in b, normalised. The report's primary metric is their
  formula, Cohen's kappa beside it.

Decisions stay Eq. 1 over contexts in both modes. Not carried over from the authors'
code, as they change no behavior value and no decision: their poscos divided by its sum
over all predicates (a constant factor per q, gone when w_(q,b) is normalised), and
their tie search over every predicate rather than the known ones (an untrainable
predicate, weight 0, tied at the k-th poscos up to np.isclose)."""

from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from guided_exploration.common.errors import DataError

MODES = ("paper", "authors")
# The authors' behavior times that differ from the dataset's action_costs.txt (docs/method.md).
AUTHORS_SECONDS = {"press": 22.0, "push": 22.0}


@dataclass(frozen=True)
class Fidelity:
    mode: str = "paper"

    @classmethod
    def of(cls, value, key: str = "protocol.exp2.fidelity") -> Fidelity:
        """The mode named in params.yaml at ``key`` (default paper when unset)."""
        value = "paper" if value is None else value
        if value not in MODES:
            raise DataError("params.yaml", f"{key} must be one of {', '.join(MODES)}, got {value!r}")
        return cls(value)

    @property
    def authors(self) -> bool:
        return self.mode == "authors"

    @property
    def weight_metric(self) -> str:
        """kappa.weight_counts' metric for every reliability weight."""
        return "reference" if self.authors else "cohen"

    @property
    def primary_metric(self) -> str:
        """The per-predicate column the report leads with."""
        return "kappa_reference" if self.authors else "kappa"

    @property
    def behavior_level(self) -> bool:
        """w_(q,b) from behavior-level kappas (paper) or from q's context weights (authors)."""
        return not self.authors

    @property
    def annotation_share(self) -> bool:
        """Eq. 5 divides A(q,b) among b's contexts (paper) or not (authors)."""
        return not self.authors

    @property
    def ties(self) -> str:
        """How top_k_neighbours compares poscos values at the k-th place."""
        return "isclose" if self.authors else "exact"

    def value(self, configured: str) -> str:
        return "per_second" if self.authors else configured

    def behaviors(self, behaviors: pd.DataFrame) -> pd.DataFrame:
        """The dataset's [behavior, seconds] table, with the authors' times in that mode."""
        if not self.authors:
            return behaviors
        seconds = behaviors["behavior"].map(AUTHORS_SECONDS).fillna(behaviors["seconds"])
        return behaviors.assign(seconds=seconds.astype(float))

    def similarity(self, similarity: pd.DataFrame | None) -> pd.DataFrame | None:
        """The poscos frame; in the authors' mode a word without a vector has 0 to the
        others (1 to itself) instead of no neighbours."""
        if similarity is None or not self.authors:
            return similarity
        filled = similarity.fillna(0.0)
        common = similarity.index.intersection(similarity.columns)
        for word in common:
            filled.loc[word, word] = 1.0
        return filled
