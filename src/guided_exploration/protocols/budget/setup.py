"""The budget kind's setup (Experiment 2): the fixed O_E / O_U split (or a seeded one),
the known and test predicates, the contexts and the behavior graph, with the ablation
flags applied; the paper's budgets and the check of the protocol's numbers."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd

from guided_exploration.beyond import ablations
from guided_exploration.common.errors import DataError
from guided_exploration.datasets import EXPLORED, UNEXPLORED, Dataset
from guided_exploration.datasets.graph import BehaviorGraph
from guided_exploration.protocols import splits
from guided_exploration.protocols.fidelity import Fidelity


@dataclass(frozen=True)
class Setup:
    """What the protocol fixes before any estimator runs."""

    ds: Dataset
    explored: np.ndarray
    unexplored: np.ndarray
    known: list[str]
    test: list[str]
    context_behavior: pd.Series  # enabled context -> behavior
    graph: BehaviorGraph
    fidelity: Fidelity = field(default_factory=Fidelity)

    @classmethod
    def of(
        cls,
        ds: Dataset,
        predicates: list[str] | None = None,
        fidelity: Fidelity | None = None,
        where: str = "protocol.exp2",
        split: splits.Split | None = None,
    ) -> Setup:
        """The fixed split's setup, or with ``split`` that split's: its known and test
        predicates by the >= min_examples rule on its O_E and O_U; a listed predicate that
        is not a test predicate of that split is left out of it (it is one on others)."""
        if split is not None:
            ds = splits.apply(ds, split)
        objects = ds.objects
        table = ds.predicates
        test = list(table.loc[table["test"], "predicate"])
        if predicates:
            unknown = sorted(set(predicates) - set(test if split is None else table["predicate"]))
            if unknown:
                raise DataError(
                    "params.yaml", f"{where}.predicates: {unknown[0]!r} is not a test predicate of {ds.name}"
                )
            test = [p for p in test if p in set(predicates)]
        contexts = ds.contexts[ds.contexts["enabled"]]
        fidelity = fidelity or Fidelity()
        return cls(
            ds=ds,
            explored=objects.loc[objects["split"] == EXPLORED, "object"].to_numpy(),
            unexplored=objects.loc[objects["split"] == UNEXPLORED, "object"].to_numpy(),
            known=list(table.loc[table["known"], "predicate"]),
            test=test,
            context_behavior=contexts.set_index("context")["behavior"],
            graph=BehaviorGraph.from_tables(
                fidelity.behaviors(ds.behaviors), ds.transitions, ds.initial_state, ds.max_uses
            ),
            fidelity=fidelity,
        )

    def variant(self, uniform_costs: bool = False, preconditions: bool = True) -> Setup:
        """This setup with an ablation of ablations.py applied to its graph."""
        return replace(self, graph=ablations.variant_graph(self.graph, uniform_costs, preconditions))

    @property
    def behaviors(self) -> list[str]:
        return list(self.graph.behaviors)

    @property
    def seconds(self) -> pd.Series:
        """t(b) as this fidelity mode reads them."""
        return pd.Series(self.graph.seconds, index=self.graph.behaviors, name="seconds")

    def cubes(self) -> dict[str, np.ndarray]:
        """O_U observations per enabled context, [object, trial, dimension]."""
        return {c: self.ds.observations[c].cube(self.unexplored) for c in self.context_behavior.index}


# policies ------------------------------------------------------------------------------
BASE = "base"  # the protocol as configured, beside its ablation variants


def paper_budgets(seconds) -> list[float]:
    """The paper's rule for a dataset without configured budgets: time for each behavior
    once, twice and three times (the sum of the behavior times ``seconds``, x1 x2 x3)."""
    total = float(np.sum(np.asarray(seconds, dtype=float)))
    return [round(total * m, 6) for m in (1, 2, 3)]


def check_protocol(budgets, repetitions, n_walks, where: str = "protocol.exp2") -> None:
    """``budgets`` None: the paper's rule, checked once computed."""
    if budgets is not None and (
        not budgets or not all(isinstance(b, (int, float)) and not isinstance(b, bool) and b >= 0 for b in budgets)
    ):
        raise DataError("params.yaml", f"{where}.budgets must be numbers of seconds >= 0, got {budgets!r}")
    for key, number in (("repetitions", repetitions), ("n_walks", n_walks)):
        if isinstance(number, bool) or not isinstance(number, int) or number < 1:
            raise DataError("params.yaml", f"{where}.{key} must be an integer >= 1, got {number!r}")
