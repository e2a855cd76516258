"""The ingested dataset: the tables every later stage reads, their Parquet schema, and
the derived tables (contexts, predicates, behavior annotations A(p,b))."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from guided_exploration.common.errors import DataError
from guided_exploration.common.io import atomic_dir, write_json, write_parquet
from guided_exploration.datasets import agreement

EXPLORED, UNEXPLORED = "explored", "unexplored"


def context_name(behavior: str, modality: str) -> str:
    return f"{behavior}__{modality}"


@dataclass
class Observations:
    """All observations of one context: row i is trial ``trials[i]`` on ``objects[i]``."""

    behavior: str
    modality: str
    objects: np.ndarray
    trials: np.ndarray
    features: np.ndarray

    @property
    def context(self) -> str:
        return context_name(self.behavior, self.modality)

    def cube(self, objects: np.ndarray) -> np.ndarray:
        """Features as an array [object, trial, dimension] in the order of ``objects``."""
        n_trials = int(self.trials.max())
        out = np.empty((len(objects), n_trials, self.features.shape[1]))
        position = {int(o): i for i, o in enumerate(objects)}
        rows = np.flatnonzero(np.isin(self.objects, objects))
        out[[position[int(o)] for o in self.objects[rows]], self.trials[rows] - 1] = self.features[rows]
        return out


@dataclass
class Dataset:
    """One dataset as the pipeline sees it, whatever layout it came from."""

    name: str
    objects: pd.DataFrame  # object, name, split
    observations: dict[str, Observations]
    behaviors: pd.DataFrame  # behavior, seconds, paper_name
    transitions: pd.DataFrame  # behavior, from_state, to_state
    labels: pd.DataFrame  # predicate, object, label (+1/-1), n_votes, n_positive_votes
    predicate_types: dict[str, str] = field(default_factory=dict)
    label_votes: pd.DataFrame | None = None  # annotator, object, predicate, vote
    behavior_marks: pd.DataFrame | None = None  # annotator, predicate, behavior, marked
    # word, then one column per modality: modality norms of words (every word of the
    # source, not only the predicates), mapped to the dataset's modalities and
    # normalised per word (:func:`normalised_norms`).
    modality_norms: pd.DataFrame | None = None
    initial_state: str = "start"
    max_uses: int = 5
    excluded_contexts: list[str] = field(default_factory=list)
    min_examples: int = 2
    min_annotator_kappa: float = 0.4
    notes: dict = field(default_factory=dict)

    @classmethod
    def configured(cls, name: str, config: dict, default_max_uses: int = 5, **tables) -> Dataset:
        """A Dataset with the protocol settings every layout takes from its config: the use
        cap, the excluded contexts and the thresholds for known/test predicates and
        for keeping behavior annotators."""

        def integer(key: str, default: int) -> int:
            value = config.get(key)
            if value is None:
                return default
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
                raise DataError("params.yaml", f"dataset.{name}.{key} must be an integer >= 1, got {value!r}")
            return int(value)

        kappa = config.get("min_annotator_kappa", 0.4)
        if isinstance(kappa, bool) or not isinstance(kappa, (int, float)) or not -1 <= kappa <= 1:
            raise DataError(
                "params.yaml", f"dataset.{name}.min_annotator_kappa must be a number in [-1, 1], got {kappa!r}"
            )
        excluded = config.get("exclude_contexts") or []
        if not isinstance(excluded, list) or not all(isinstance(c, str) for c in excluded):
            raise DataError(
                "params.yaml", f"dataset.{name}.exclude_contexts must be a list of context names, got {excluded!r}"
            )
        return cls(
            name=name,
            max_uses=integer("max_uses", default_max_uses),
            excluded_contexts=list(excluded),
            min_examples=integer("min_examples", 2),
            min_annotator_kappa=float(kappa),
            **tables,
        )

    # derived tables -----------------------------------------------------------------
    @property
    def contexts(self) -> pd.DataFrame:
        rows = [
            {
                "context": name,
                "behavior": obs.behavior,
                "modality": obs.modality,
                "dimension": obs.features.shape[1],
                "observations_per_object": int(obs.trials.max()),
                "enabled": name not in self.excluded_contexts,
            }
            for name, obs in sorted(self.observations.items())
        ]
        return pd.DataFrame(rows)

    @property
    def predicates(self) -> pd.DataFrame:
        split = self.objects.set_index("object")["split"]
        labels = self.labels.assign(split=self.labels["object"].map(split))
        rows = []
        for predicate, group in labels.groupby("predicate", sort=False):
            positive = group["label"] > 0
            row = {
                "predicate": predicate,
                "type": self.predicate_types.get(predicate),
                "n_positive": int(positive.sum()),
                "n_negative": int((~positive).sum()),
            }
            for part in (EXPLORED, UNEXPLORED):
                inside = group["split"] == part
                row[f"n_positive_{part}"] = int((positive & inside).sum())
                row[f"n_negative_{part}"] = int((~positive & inside).sum())
            rows.append(row)
        table = pd.DataFrame(rows)
        m = self.min_examples
        has_split = split.notna().any()
        if has_split:
            table["known"] = (table.n_positive_explored >= m) & (table.n_negative_explored >= m)
            table["test"] = (table.n_positive_unexplored >= m) & (table.n_negative_unexplored >= m)
        else:
            table["known"] = table["test"] = (table.n_positive >= m) & (table.n_negative >= m)
        return table

    # Computed once per Dataset (the annotators' choice takes a kappa per pair of them); the
    # tables they read are never reassigned (a split's dataset is a new one: splits.apply).
    @cached_property
    def behavior_annotators(self) -> pd.DataFrame | None:
        if self.behavior_marks is None:
            return None
        return agreement.behavior_annotators(self.behavior_marks, self.min_annotator_kappa)

    @cached_property
    def behavior_annotations(self) -> pd.DataFrame | None:
        """A(p,b): the fraction of kept annotators who marked behavior b for predicate p."""
        annotators = self.behavior_annotators
        if annotators is None:
            return None
        kept = annotators.loc[annotators["kept"], "annotator"]
        marks = self.behavior_marks[self.behavior_marks["annotator"].isin(kept)]
        grid = pd.MultiIndex.from_product(
            [sorted(self.labels["predicate"].unique()), list(self.behaviors["behavior"])],
            names=["predicate", "behavior"],
        )
        score = marks.groupby(["predicate", "behavior"])["marked"].sum().reindex(grid, fill_value=0)
        table = (score / max(len(kept), 1)).rename("score").reset_index()
        table["n_annotators"] = len(kept)
        return table


# Parquet --------------------------------------------------------------------------------
def _observations_table(obs: Observations) -> pa.Table:
    d = obs.features.shape[1]
    flat = pa.array(obs.features.reshape(-1), type=pa.float64())
    return pa.table(
        {
            "object": pa.array(obs.objects, type=pa.int32()),
            "trial": pa.array(obs.trials, type=pa.int16()),
            "features": pa.FixedSizeListArray.from_arrays(flat, d),
        },
        metadata={"behavior": obs.behavior, "modality": obs.modality},
    )


def write(dataset: Dataset, out: Path) -> None:
    """Write every table of ``dataset`` under ``out`` (replaced as a whole, atomically)."""
    with atomic_dir(out) as tmp:
        (tmp / "observations").mkdir()
        for name, obs in dataset.observations.items():
            pq.write_table(_observations_table(obs), tmp / "observations" / f"{name}.parquet")
        write_parquet(dataset.objects, tmp / "objects.parquet")
        write_parquet(dataset.contexts, tmp / "contexts.parquet")
        write_parquet(dataset.behaviors, tmp / "behaviors.parquet")
        write_parquet(dataset.transitions, tmp / "transitions.parquet")
        write_parquet(dataset.predicates, tmp / "predicates.parquet")
        write_parquet(dataset.labels, tmp / "labels.parquet")
        optional = {
            "label_votes": dataset.label_votes,
            "behavior_marks": dataset.behavior_marks,
            "behavior_annotators": dataset.behavior_annotators,
            "behavior_annotations": dataset.behavior_annotations,
            "modality_norms": dataset.modality_norms,
        }
        for name, table in optional.items():
            if table is not None:
                write_parquet(table, tmp / f"{name}.parquet")
        write_json(
            {
                "name": dataset.name,
                "initial_state": dataset.initial_state,
                "max_uses": dataset.max_uses,
                "excluded_contexts": dataset.excluded_contexts,
                "min_examples": dataset.min_examples,
                "min_annotator_kappa": dataset.min_annotator_kappa,
                "predicate_types": dataset.predicate_types,
                "notes": dataset.notes,
            },
            tmp / "dataset.json",
        )


def _read_observations(path: Path) -> Observations:
    table = pq.read_table(path)
    meta = {k.decode(): v.decode() for k, v in (table.schema.metadata or {}).items()}
    column = table.column("features").combine_chunks()
    d = column.type.list_size
    features = column.flatten().to_numpy().reshape(-1, d)
    return Observations(
        meta["behavior"],
        meta["modality"],
        table.column("object").to_numpy().astype(np.int64),
        table.column("trial").to_numpy().astype(np.int64),
        features,
    )


def load(folder: Path) -> Dataset:
    """Read a dataset written by :func:`write`."""
    folder = Path(folder)
    meta_path = folder / "dataset.json"
    if not meta_path.is_file():
        raise DataError(folder, "not an ingested dataset (dataset.json missing): run the ingest stage")
    meta = json.loads(meta_path.read_text())

    def optional(name: str) -> pd.DataFrame | None:
        path = folder / f"{name}.parquet"
        return pd.read_parquet(path) if path.is_file() else None

    observations = {p.stem: _read_observations(p) for p in sorted((folder / "observations").glob("*.parquet"))}
    ds = Dataset(
        name=meta["name"],
        objects=pd.read_parquet(folder / "objects.parquet"),
        observations=observations,
        behaviors=pd.read_parquet(folder / "behaviors.parquet"),
        transitions=pd.read_parquet(folder / "transitions.parquet"),
        labels=pd.read_parquet(folder / "labels.parquet"),
        predicate_types=meta["predicate_types"],
        label_votes=optional("label_votes"),
        behavior_marks=optional("behavior_marks"),
        modality_norms=optional("modality_norms"),
        initial_state=meta["initial_state"],
        max_uses=meta["max_uses"],
        excluded_contexts=meta["excluded_contexts"],
        min_examples=meta["min_examples"],
        min_annotator_kappa=meta["min_annotator_kappa"],
        notes=meta["notes"],
    )
    if ds.behavior_marks is not None:
        # The annotators' choice as :func:`write` stored it from these marks (the same
        # tables, bit for bit: tests/test_real_data.py), not chosen again by every reader.
        for name in ("behavior_annotators", "behavior_annotations"):
            table = optional(name)
            if table is not None:
                ds.__dict__[name] = table  # the cached_property's value
    return ds


# shared builders used by the layout readers -------------------------------------------
def majority_labels(votes: pd.DataFrame) -> pd.DataFrame:
    """L(p,o) = majority of the annotators' votes; a tie is negative."""
    grouped = votes.groupby(["predicate", "object"], sort=True)["vote"]
    table = pd.DataFrame({"n_votes": grouped.size(), "n_positive_votes": grouped.sum()}).reset_index()
    table["label"] = np.where(table["n_positive_votes"] * 2 > table["n_votes"], 1, -1).astype(np.int8)
    return table[["predicate", "object", "label", "n_votes", "n_positive_votes"]]


def normalised_norms(path: Path, rows: list[tuple[int, str, dict[str, float]]], modalities: list[str]) -> pd.DataFrame:
    """The ``modality_norms`` table from (row number, word, modality -> strength) rows:
    one row per word, strengths divided by their sum over the word's modalities (the
    authors' get_modalities_from_norms.py). A strength that is negative or not finite, a
    word listed twice or strengths that sum to 0 are errors naming ``path`` and the row."""
    seen: dict[str, int] = {}
    records = []
    for number, word, strengths in rows:
        if not word:
            raise DataError(path, "empty word", number)
        if word in seen:
            raise DataError(path, f"word {word!r} listed twice (first at row {seen[word]})", number)
        seen[word] = number
        values = np.array([strengths.get(m, 0.0) for m in modalities], dtype=float)
        if not (np.isfinite(values) & (values >= 0)).all():
            raise DataError(path, f"modality strengths of {word!r} must be numbers >= 0", number)
        if values.sum() <= 0:
            raise DataError(path, f"the modality strengths of {word!r} sum to 0", number)
        records.append([word, *(values / values.sum())])
    if not records:
        raise DataError(path, "no words")
    return pd.DataFrame(records, columns=["word", *modalities])


def behaviors_from_config(spec: dict, costs: dict[str, float] | None = None) -> tuple[pd.DataFrame, pd.DataFrame, str]:
    """Behavior times and the precondition state graph from a dataset config.

    ``spec`` maps behavior -> {seconds, from, to, paper_name}; ``from`` is a state or a
    list of states (absent: every state), ``to`` the next state (absent: stays)."""
    behaviors = spec.get("behaviors") or {}
    states = {s for b in behaviors.values() for s in _as_list(b.get("from"))}
    states |= {b["to"] for b in behaviors.values() if b.get("to")}
    initial = spec.get("initial_state") or (sorted(states)[0] if states else "start")
    states.add(initial)
    rows, edges = [], []
    for name, b in behaviors.items():
        seconds = b.get("seconds")
        if seconds is None and costs is not None:
            seconds = costs.get(name)
        if seconds is None:
            raise DataError("dataset config", f"behavior '{name}' has no time in seconds")
        rows.append({"behavior": name, "seconds": float(seconds), "paper_name": b.get("paper_name", name)})
        for start in _as_list(b.get("from")) or sorted(states):
            edges.append({"behavior": name, "from_state": start, "to_state": b.get("to") or start})
    return pd.DataFrame(rows), pd.DataFrame(edges), initial


def _as_list(value) -> list:
    if value is None:
        return []
    return [value] if isinstance(value, str) else list(value)
