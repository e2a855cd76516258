"""The count kind's setup (Experiment 1): the predicates, the contexts, and per repetition
the explored objects drawn at random (stratified: redrawn until every held-out word can
be learned) and the rest, on which the words are tested."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import pandas as pd

from guided_exploration.common.errors import DataError
from guided_exploration.common.seeding import task_rng
from guided_exploration.datasets import Dataset

# The estimators of ``estimator.names`` read as in Exp 1: lex (the paper's "guided") with
# each embedding; oracle: q's own weights on the run's explored objects (its training
# objects, full exploration); oracle_upper: q's kappas on the test objects themselves (an
# upper bound that reads the test objects, not a method); random: equal values, so N
# behaviors drawn uniformly (the paper's random baseline); uniform: Eq. 4 on uniform
# context weights. The majority baseline (no exploration: each test object gets the
# explored objects' majority label) is added at evaluation.
SAMPLINGS = ("stratified", "random")


MIN_EXAMPLES = 2


MAX_DRAWS = 10000


@dataclass(frozen=True)
class Setup:
    ds: Dataset
    predicates: list[str]
    context_behavior: pd.Series
    repetitions: int
    n_explored: int
    seed: int
    sampling: str = "stratified"

    @classmethod
    def of(
        cls,
        ds: Dataset,
        repetitions: int,
        n_explored: int,
        seed: int,
        predicates: list[str] | None = None,
        sampling: str = "stratified",
        where: str = "protocol.exp1",
    ) -> Setup:
        names = list(ds.predicates["predicate"])
        if predicates:
            unknown = sorted(set(predicates) - set(names))
            if unknown:
                raise DataError("params.yaml", f"{where}.predicates: {unknown[0]!r} is not a predicate of {ds.name}")
            names = [p for p in names if p in set(predicates)]
        if not 2 <= n_explored < len(ds.objects):
            raise DataError("params.yaml", f"{where}.n_explored must lie in 2..{len(ds.objects) - 1}, got {n_explored}")
        if repetitions < 1:
            raise DataError("params.yaml", f"{where}.repetitions must be >= 1, got {repetitions}")
        if sampling not in SAMPLINGS:
            raise DataError(
                "params.yaml", f"{where}.explored_sampling must be one of {', '.join(SAMPLINGS)}, got {sampling!r}"
            )
        contexts = ds.contexts[ds.contexts["enabled"]]
        return cls(ds, names, contexts.set_index("context")["behavior"], repetitions, n_explored, seed, sampling)

    @property
    def behaviors(self) -> list[str]:
        return list(self.ds.behaviors["behavior"])

    def split(self, repetition: int) -> tuple[np.ndarray, np.ndarray]:
        """The run's explored objects and the rest (see :meth:`draw`)."""
        explored, rest, _ = self.draws[repetition]
        return explored, rest

    @cached_property
    def draws(self) -> list[tuple[np.ndarray, np.ndarray, int]]:
        """:meth:`draw` of every run, drawn once."""
        return [self.draw(repetition) for repetition in range(self.repetitions)]

    def teachable(self, explored: np.ndarray) -> bool:
        """Whether every predicate has >= 2 positive and >= 2 negative labels among
        ``explored`` (the rule of Exp 2's known and test predicates)."""
        labels = self.ds.labels[
            self.ds.labels["object"].isin(explored) & self.ds.labels["predicate"].isin(self.predicates)
        ]
        positives = (
            labels.groupby("predicate")["label"]
            .apply(lambda x: int((x > 0).sum()))
            .reindex(self.predicates, fill_value=0)
        )
        negatives = len(explored) - positives
        return bool(((positives >= MIN_EXAMPLES) & (negatives >= MIN_EXAMPLES)).all())

    def draw(self, repetition: int) -> tuple[np.ndarray, np.ndarray, int]:
        """The run's explored objects, the rest, and how many draws were rejected. Each
        run samples from its own Generator; ``stratified`` draws again (from the same
        Generator) until every held-out word has >= 2 positives and >= 2 negatives among
        the explored objects, ``random`` keeps the first draw."""
        objects = self.ds.objects["object"].to_numpy()
        rng = task_rng(self.seed, "exp1-explored", repetition)
        for rejected in range(MAX_DRAWS):
            explored = np.sort(rng.choice(objects, self.n_explored, replace=False))
            if self.sampling == "random" or self.teachable(explored):
                return explored, np.setdiff1d(objects, explored), rejected
        raise DataError(
            "params.yaml",
            f"protocol.exp1: no {self.n_explored} explored objects in {MAX_DRAWS} draws give every "
            f"predicate {MIN_EXAMPLES} positives and {MIN_EXAMPLES} negatives; use explored_sampling: random",
        )

    def sampling_report(self) -> dict:
        """How the runs' explored objects were drawn: rejected draws, and under either
        sampling how many runs leave some held-out word with too few examples."""
        draws = self.draws
        return {
            "explored_sampling": self.sampling,
            "rejected_draws": int(sum(d[2] for d in draws)),
            "runs_redrawn": int(sum(d[2] > 0 for d in draws)),
            "runs_with_a_word_below_2_2": int(sum(not self.teachable(d[0]) for d in draws)),
            "runs": self.repetitions,
        }
