"""The protocol engine's interface: every protocol kind (``protocol.<name>.kind``)
subclasses :class:`Protocol` in its own package and registers itself with
:func:`register`; each stage script loads the protocol (:func:`load`) and calls the
``run`` of its kind's module of the stage's name. Both kinds speak one column vocabulary, :data:`TRIAL`:
``estimator`` (an estimator of ``estimator.names``, or a baseline), ``budget`` (seconds
per object for ``budget``, the number of distinct behaviors for ``count``),
``predicate`` and ``repetition``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import ClassVar

import pandas as pd
import pyarrow.parquet as pq

from guided_exploration import datasets
from guided_exploration.common import plotting
from guided_exploration.common.errors import DataError
from guided_exploration.common.parallel import n_jobs
from guided_exploration.common.profiles import with_profile
from guided_exploration.common.records import stage_address
from guided_exploration.common.registry import registering
from guided_exploration.embedding import similarity
from guided_exploration.method import surrogate
from guided_exploration.method.classifiers import ClassifierSpec
from guided_exploration.protocols.fidelity import Fidelity

PROCESSED = Path("data/processed")
# Each protocol's tables (contexts, surrogate, policies, results), apart from the datasets.
PROTOCOLS = PROCESSED / "protocols"
TRIAL = ["estimator", "budget", "predicate", "repetition"]
KINDS: dict[str, type[Protocol]] = {}
# How a skipped estimator's missing need reads in the report.
NEED_NAMES = {"annotations": "behavior annotations", "norms": "modality norms", "descriptions": "behavior descriptions"}
# The paper's claims are tested across protocols by the claims stage, from the declared plan.
CLAIMS_NOTE = (
    "\n## The paper's claims\n\nTested by the claims stage from the declared analysis plan "
    "(params.yaml `analysis`): reports/claims.md.\n"
)


# Class decorator: ``@register("<kind>")`` makes a Protocol subclass that kind.
register = registering(KINDS, "kind", "protocol kind")


def protocol_table(params: dict) -> dict:
    """``protocol``: the table of the selected datasets' protocols."""
    protocols = params.get("protocol") or {}
    if not isinstance(protocols, dict):
        raise DataError(
            "params.yaml",
            f"protocol is {protocols!r}, not a table of protocols: each dataset brings its own "
            f"protocols now (`-S dataset=<name>`), and `-S profile=quick` reduces them",
        )
    return protocols


def protocol_config(name: str, params: dict) -> dict:
    """``protocol.<name>`` with the selected ``profile``'s overrides applied (e.g.
    ``-S profile=quick``: the protocol's ``profiles.quick``)."""
    protocols = protocol_table(params)
    if name not in protocols:
        datasets_ = ", ".join(sorted(params.get("dataset") or {})) or "none"
        raise DataError(
            "params.yaml",
            f"no protocol {name!r}; the selected datasets ({datasets_}) configure: "
            f"{', '.join(sorted(protocols)) or 'none'} (a dataset is selected with `dvc exp run -S dataset=<name>`)",
        )
    return with_profile(protocols[name], params.get("profile"))


def kind_of(name: str, params: dict) -> type[Protocol]:
    kind = protocol_config(name, params).get("kind")
    if kind not in KINDS:
        raise DataError("params.yaml", f"protocol.{name}.kind must be one of {sorted(KINDS)}, got {kind!r}")
    return KINDS[kind]


def load(name: str, params: dict) -> Protocol:
    return kind_of(name, params)(name, params)


def read_tables(folder: Path) -> dict[str, pd.DataFrame]:
    return {p.stem: pd.read_parquet(p) for p in sorted(Path(folder).glob("*.parquet"))}


def ingested(name: str, params: dict) -> datasets.Dataset:
    """The ingested dataset ``name``, or a message naming it and the command that makes it."""
    if name not in (params.get("dataset") or {}):
        raise DataError(
            "params.yaml",
            f"dataset {name!r} is not selected (selected: {', '.join(sorted(params.get('dataset') or {})) or 'none'}); "
            f"select it with `dvc exp run -S dataset={name}`",
        )
    folder = PROCESSED / name
    if not (folder / "dataset.json").is_file():
        stage = stage_address("ingest", name)
        raise DataError(folder, f"dataset {name!r} is not ingested yet: run `dvc repro {stage}`")
    return datasets.load(folder)


class Protocol:
    """A protocol's configuration and what its stages share; outputs land under
    data/processed/protocols/<name>/ and reports/<name>/. A kind subclasses it in its own
    package, whose modules contexts, surrogate, policies, evaluate and report hold each
    stage's work (each a ``run(protocol, ...)``)."""

    kind: ClassVar[str]
    # How a budget reads in labels: "{budget} s" (seconds) or "N={budget}" (behaviors).
    budget_label: ClassVar[str] = "{budget}"

    def __init__(self, name: str, params: dict):
        self.name = name
        self.params = params
        self.config = protocol_config(name, params)
        self.dataset_name = self.config.get("dataset")
        # The configuration is checked before any data is read: errors name the parameter
        # (the estimator settings with the estimators this protocol runs, below).
        e = params["estimator"]
        names = self.config.get("estimators") or e["names"]
        surrogate.check_estimators(list(dict.fromkeys([*e["names"], *names])), e["k"], e["epsilon"], e["value"])
        self.check(self.config)
        self.spec = ClassifierSpec.from_params(self.config.get("classifier") or {}, where=f"protocol.{name}.classifier")
        self.seed = int(params["seed"])
        # Worker processes (results do not depend on them): the protocol's `jobs` or every core.
        self.jobs = n_jobs(self.config.get("jobs"))
        self.out = PROTOCOLS / name
        self.reports = Path("reports") / name
        # fidelity.py: the paper as written, or the authors' code path; in the latter their
        # formula is the primary metric, Cohen's kappa beside it (both columns are kept).
        self.fidelity = Fidelity.of(self.config.get("fidelity"), f"protocol.{name}.fidelity")
        self.primary = self.fidelity.primary_metric
        # Figure bands: the 95% interval of the mean over predicates, or the authors' error bar.
        self.bands = self.config.get("bands", "ci")
        if self.bands not in plotting.BANDS:
            raise DataError(
                "params.yaml", f"protocol.{name}.bands must be one of {', '.join(plotting.BANDS)}, got {self.bands!r}"
            )
        self.ds = ingested(self.dataset_name, params)
        # The estimators it runs: the protocol's own list, or every one of estimator.names.
        self.estimators, self.skipped = self.applicable(names)

    def check(self, config: dict) -> None:
        """Raise DataError naming ``protocol.<name>.<key>`` for a bad value (before any data is read)."""

    def provides(self) -> set[str]:
        """What this protocol's dataset gives the estimators (see ``SurrogateEstimator.needs``):
        ``norms`` when it carries a ``modality_norms`` table, ``descriptions`` when the
        embed stage wrote its behavior-description similarity."""
        provides = {"similarity", "labels"}
        # The marks, not the annotations: those choose the annotators by their kappas
        # (sklearn and 91 kappas, 3 s of every stage's start), and exist exactly when marks do.
        if self.ds.behavior_marks is not None:
            provides.add("annotations")
        if self.ds.modality_norms is not None:
            provides.add("norms")
        if self.behavior_similarity_path.is_file():
            provides.add("descriptions")
        return provides

    def applicable(self, names: list[str]) -> tuple[list[str], dict[str, str]]:
        """The estimators of ``names`` this protocol runs, and those it skips with why."""
        provides = self.provides()
        run, skipped = [], {}
        for name in names:
            missing = sorted(surrogate.ESTIMATORS[name].needs - provides)
            if missing:
                skipped[name] = f"{self.dataset_name} has no {' or '.join(NEED_NAMES.get(m, m) for m in missing)}"
            else:
                run.append(name)
        return run, skipped

    def skipped_markdown(self) -> str:
        """The estimators not run and the side analyses skipped (the contexts stage's
        Mantel test on too few predicates), with why."""
        lines = []
        if self.skipped:
            lines.append("Not run: " + "; ".join(f"`{n}` ({why})" for n, why in self.skipped.items()) + ".")
        path = self.reports / "contexts.json"
        structure = json.loads(path.read_text()).get("structure", {}) if path.is_file() else {}
        if "skipped" in structure:
            lines.append(f"Skipped: the Mantel test of Figure 1b against the embedding ({structure['skipped']}).")
        return "".join(f"\n{line}\n" for line in lines)

    # Columns of the policy table the evaluate stage does not read.
    unread_policy_columns: tuple[str, ...] = ()

    def read_policies(self, path: Path) -> pd.DataFrame:
        """The policy table as the evaluate stage reads it: without
        :attr:`unread_policy_columns`."""
        names = pq.read_schema(path).names
        return pd.read_parquet(path, columns=[c for c in names if c not in self.unread_policy_columns])

    @classmethod
    def cell_label(cls) -> str:
        """The MLflow name of one nested run (estimator x budget)."""
        return "{estimator} @ " + cls.budget_label

    @property
    def sensorimotor_figure(self) -> Path:
        """Figure 1b of this protocol (its weights depend on the protocol's classifier and
        fidelity): ``reports/<protocol>/sensorimotor_mds.png``, written by the contexts stage."""
        return self.reports / "sensorimotor_mds.png"

    @property
    def figures(self) -> Path:
        """The report stage's figures (one folder per protocol, a declared DVC output)."""
        return self.reports / "figures"

    def similarity(self) -> pd.DataFrame:
        return similarity.read_similarity(PROCESSED / "embedding" / self.dataset_name / "similarity.parquet")

    @property
    def behavior_similarity_path(self) -> Path:
        return PROCESSED / "embedding" / self.dataset_name / similarity.BEHAVIOR_SIMILARITY

    def behavior_similarity(self) -> pd.DataFrame | None:
        """predicate x behavior: the cosine of each word and each behavior's description
        (the embed stage's, when the dataset configures descriptions), or None."""
        path = self.behavior_similarity_path
        return similarity.read_behavior_similarity(path) if path.is_file() else None
