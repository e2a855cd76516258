"""The ``budget`` protocol kind (Experiment 2): a fixed split (or seeded ones), time
budgets per object, the behaviors' preconditions, nested re-estimation.
:class:`BudgetProtocol` is its configuration and the glue its stages share; each stage's
work is in the module of its name (contexts, surrogate, policies, evaluate, report)
and the functions they call live in the method, beyond and results packages."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from guided_exploration.beyond import ablations, adaptive
from guided_exploration.common.errors import DataError
from guided_exploration.common.progress import progress
from guided_exploration.protocols import splits
from guided_exploration.protocols.base import PROCESSED, Protocol, register
from guided_exploration.protocols.budget.setup import BASE, Setup, check_protocol, paper_budgets

__all__ = ["BASE", "BudgetProtocol", "fits_folder"]

FITS_PREFIX = "fits/"


def fits_folder(value, dataset: str, where: str) -> Path | None:
    """A protocol's ``fits``: ``fits/<name>`` (a fit set's folder under data/processed,
    stage fits@<name>, protocols/budget/fits.py) or its dataset's name (it fits its own
    classifiers: None)."""
    if value == dataset:
        return None
    if not isinstance(value, str) or not value.startswith(FITS_PREFIX) or "/" in value[len(FITS_PREFIX) :]:
        raise DataError(
            "params.yaml", f"{where}.fits must be fits/<fit set> or the dataset's name {dataset!r}, got {value!r}"
        )
    return PROCESSED / value


@register("budget")
class BudgetProtocol(Protocol):
    """Exp 2: fixed split, time budgets, the state graph, nested re-estimation."""

    budget_label = "{budget} s"
    # The sequences: the evaluator reads the use counts (n_<behavior>); the sequences'
    # categories take most of the table's read time (11.6 of 12.4 s for exp2).
    unread_policy_columns = ("policy",)

    def __init__(self, name: str, params: dict):
        super().__init__(name, params)
        self.estimator = params["estimator"]
        c = self.config
        self.flags = {flag: c.get(flag, default) for flag, default in ablations.FLAGS.items()}
        unablated = Setup.of(self.ds, c.get("predicates"), self.fidelity, f"protocol.{name}")
        self.setup = unablated.variant(**self.flags)
        # null: the paper's rule, each behavior once, twice and three times.
        self.budgets = c.get("budgets") or paper_budgets(self.setup.seconds)
        # The budgets the ablation variants, the adaptive rules, Figure 8 and the claims
        # use (null: every budget); a sweep's other budgets get the fixed policies only.
        self.paper_budgets = [float(b) for b in (c.get("budgets") and c.get("paper_budgets")) or self.budgets]
        if self.flags["uniform_costs"] and c.get("budgets"):
            self.budgets = ablations.rescaled(self.budgets, unablated.graph, self.setup.graph)
            self.paper_budgets = ablations.rescaled(self.paper_budgets, unablated.graph, self.setup.graph)
        self.variants = self._variants(unablated)
        config = c.get("ablations") or {}
        self.ablation_estimators = [e for e in config.get("estimators") or [] if e in self.estimators]
        # Repeated seeded splits (splits.py): [(split, its setup, its variants)]; [] is the
        # dataset's fixed split (self.setup).
        self.splits = []
        if c.get("splits"):
            for split in splits.of_dataset(self.ds, c["splits"]):
                mine = Setup.of(self.ds, c.get("predicates"), self.fidelity, f"protocol.{name}", split)
                if mine.test:
                    self.splits.append((split, mine.variant(**self.flags), self._variants(mine)))
        self.reference = config.get("reference", "lex")
        # The fit set its contexts and evaluate stages read (protocols.fits), or None: it fits its own.
        self.fits = fits_folder(c.get("fits", self.dataset_name), self.dataset_name, f"protocol.{name}")
        # Test-time policies beside the fixed one (adaptive.RULES): adaptive, adaptive_authors, best_one.
        self.rules = tuple(c.get("adaptive") or ())

    def _variants(self, unablated: Setup) -> dict[str, tuple[Setup, list[float]]]:
        """The ablation variants (ablations.py) of a setup: {name: (setup, budgets)}, at the paper's budgets."""
        graph = unablated.variant(**self.flags).graph
        out = {}
        for variant, overrides in ((self.config.get("ablations") or {}).get("variants") or {}).items():
            setup = unablated.variant(**(self.flags | overrides))
            out[variant] = (setup, ablations.rescaled(self.paper_budgets, graph, setup.graph))
        return out

    def each_split(self, step, *tables: dict[str, pd.DataFrame], concat=splits.concat) -> dict[str, pd.DataFrame]:
        """``step(setup, variants, seed, *tables)`` on the fixed split or, with ``splits``,
        on each split's setup, variants, seed and rows of ``tables``, its tables tagged
        with the ``split`` column and concatenated (``concat``: the split's tables, a list
        of them, to one of each)."""
        if not self.splits:
            return step(self.setup, self.variants, self.seed, *tables)
        return concat(
            [
                splits.tagged(
                    step(setup, variants, split.seed, *(splits.part(t, split.index) for t in tables)), split.index
                )
                for split, setup, variants in progress(self.splits, desc="splits")
            ]
        )

    def check(self, config: dict) -> None:
        where = f"protocol.{self.name}"
        check_protocol(config.get("budgets"), config.get("repetitions"), config.get("n_walks"), where)
        paper = config.get("paper_budgets")
        # budgets null: the paper's rule gives the budgets and so the paper's budgets too.
        if (
            paper is not None
            and config.get("budgets")
            and (not isinstance(paper, list) or set(paper) - set(config["budgets"]))
        ):
            raise DataError(
                "params.yaml", f"{where}.paper_budgets must be a list of budgets of {where}.budgets, got {paper!r}"
            )
        splits.check(config.get("splits"), where)
        ablations.check_flags(config, where)
        ablations.check_ablations(
            config.get("ablations"), config.get("estimators") or self.params["estimator"]["names"], where
        )
        rules = config.get("adaptive") or []
        if not isinstance(rules, list) or set(rules) - set(adaptive.RULES):
            raise DataError(
                "params.yaml", f"{where}.adaptive must be a list of {', '.join(adaptive.RULES)}, got {rules!r}"
            )
