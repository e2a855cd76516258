"""A user's own pre-extracted features in the documented generic layout (docs/data.md, "Your
own data"): ``contexts/<behavior>__<modality>.csv``, ``objects.csv``, ``labels.csv`` and
optional ``behavior_annotations.csv``, ``behaviors.yaml`` and ``modality_norms.csv``.

``modality_norms.csv`` (optional; estimator ``norms``): how strongly each word is
perceived through each modality, e.g. Lynott & Connell's modality norms mapped to your
modalities. Header ``word,<modality>,...``, each modality column named as in the
contexts' file names (``<behavior>__<modality>.csv``; a modality without a column gets
0), then one row per word with numbers >= 0, not all 0. Any word may be listed, not only
the dataset's predicates (``guided-exploration plan`` reads them). Strengths are
normalised per word at ingest."""

from __future__ import annotations

from array import array
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pandas as pd

from guided_exploration.common.errors import DataError
from guided_exploration.datasets.behaviors import read_behaviors
from guided_exploration.datasets.dataset import (
    EXPLORED,
    UNEXPLORED,
    Dataset,
    Observations,
    behaviors_from_config,
    majority_labels,
    normalised_norms,
)
from guided_exploration.datasets.features import (
    MAX_FILE_MIB,
    MAX_TRIALS,
    check_trials,
    feature_matrix,
    max_file_mib,
    rows,
)


def _table(
    path: Path, required: list[str], optional: list[str] | None, max_mib: float
) -> tuple[list[str], int, Iterator[tuple[int, list[str]]]]:
    """The header of a CSV file, its row and the body rows, streamed, each of the header's length.
    Every column must be named once; ``optional`` None allows columns beyond
    ``required``, otherwise a column outside both is an error."""
    stream = rows(path, max_mib=max_mib)
    try:
        number, cells = next(stream)
    except StopIteration:
        raise DataError(path, "file is empty") from None
    header = [c.strip() for c in cells]
    first: dict[str, int] = {}
    for position, column in enumerate(header, start=1):
        if not column:
            raise DataError(path, f"column {position} of the header has no name", number)
        if column in first:
            raise DataError(
                path, f"column {column!r} named twice in the header (columns {first[column]} and {position})", number
            )
        first[column] = position
    missing = [c for c in required if c not in header]
    if missing:
        raise DataError(path, f"header lacks column {missing[0]!r} (has {header})", number)
    if optional is not None:
        unknown = [c for c in header if c not in (*required, *optional)]
        if unknown:
            raise DataError(
                path, f"unknown column {unknown[0]!r} (the columns are {', '.join([*required, *optional])})", number
            )

    def body() -> Iterator[tuple[int, list[str]]]:
        for row, values in stream:
            if len(values) != len(header):
                raise DataError(path, f"expected {len(header)} columns, got {len(values)}", row)
            yield row, values

    return header, number, body()


def _records(header: list[str], body: Iterator[tuple[int, list[str]]]) -> Iterator[tuple[int, dict[str, str]]]:
    for number, cells in body:
        yield number, dict(zip(header, (c.strip() for c in cells)))


def read_objects(path: Path, seed: int, max_mib: float = MAX_FILE_MIB) -> pd.DataFrame:
    header, _, body = _table(path, ["object"], ["split"], max_mib)
    seen: dict[str, int] = {}
    first_unsplit, splits = None, []
    for number, record in _records(header, body):
        name = record["object"]
        if not name:
            raise DataError(path, "empty object name", number)
        if name in seen:
            raise DataError(path, f"object {name!r} listed twice (first at row {seen[name]})", number)
        split = record.get("split", "")
        if split not in ("", EXPLORED, UNEXPLORED):
            raise DataError(path, f"split must be '{EXPLORED}' or '{UNEXPLORED}', got {split!r}", number)
        if not split and first_unsplit is None:
            first_unsplit = number
        seen[name] = number
        splits.append(split or None)
    if not seen:
        raise DataError(path, "no objects listed")
    names = list(seen)
    given = [s is not None for s in splits]
    if any(given) and not all(given):
        raise DataError(path, "split given for some objects only: give it for all or none", first_unsplit)
    if not any(given):
        order = np.random.default_rng(seed).permutation(len(names))
        splits = [EXPLORED if rank < len(names) // 2 else UNEXPLORED for rank in np.argsort(order)]
    return pd.DataFrame({"object": np.arange(len(names)), "name": names, "split": splits})


def read_context(path: Path, index: dict[str, int], max_mib: float = MAX_FILE_MIB) -> Observations:
    """One ``<behavior>__<modality>.csv``, streamed: memory holds the feature matrix and
    a few integers per row, never the file's text."""
    behavior, _, modality = path.stem.partition("__")
    if not behavior or not modality:
        raise DataError(path, "file name must be <behavior>__<modality>.csv")
    header, header_row, body = _table(path, ["object", "trial"], None, max_mib)
    if header[:2] != ["object", "trial"] or len(header) < 3:
        raise DataError(path, "header must be 'object,trial,f0,...,fN'", header_row)
    objects, trials, numbers = array("q"), array("q"), array("q")

    def identified() -> Iterator[tuple[int, list[str]]]:
        for number, cells in body:
            name = cells[0].strip()
            if name not in index:
                raise DataError(path, f"unknown object name {name!r} (not in objects.csv)", number)
            try:
                trial = int(cells[1])
            except ValueError:
                raise DataError(path, f"trial must be an integer, got {cells[1]!r}", number) from None
            if not 1 <= trial <= MAX_TRIALS:
                raise DataError(path, f"trial number must be in 1..{MAX_TRIALS}, got {trial}", number)
            objects.append(index[name])
            trials.append(trial)
            numbers.append(number)
            yield number, cells

    matrix = feature_matrix(path, identified(), id_columns=2, dimension=len(header) - 2)
    objects, trials, numbers = (np.frombuffer(a, dtype=np.int64) for a in (objects, trials, numbers))
    n_trials = int(trials.max())
    order = np.argsort(objects, kind="stable")
    bounds = np.searchsorted(objects[order], np.arange(len(index) + 1))
    for name, obj in index.items():
        rows_of = order[bounds[obj] : bounds[obj + 1]]
        if not rows_of.size:
            raise DataError(path, f"object {name!r} has no observations")
        check_trials(path, trials[rows_of].tolist(), numbers[rows_of].tolist(), n_trials)
    return Observations(behavior, modality, objects.copy(), trials.copy(), matrix)


def read_labels(path: Path, index: dict[str, int], max_mib: float = MAX_FILE_MIB) -> pd.DataFrame:
    header, _, body = _table(path, ["predicate", "object", "label"], [], max_mib)
    votes = []
    for number, record in _records(header, body):
        if record["object"] not in index:
            raise DataError(path, f"unknown object name {record['object']!r}", number)
        if record["label"] not in ("0", "1"):
            raise DataError(path, f"label must be 0 or 1, got {record['label']!r}", number)
        if not record["predicate"]:
            raise DataError(path, "empty predicate", number)
        votes.append(
            {
                "annotator": len(votes),
                "object": index[record["object"]],
                "predicate": record["predicate"],
                "vote": record["label"] == "1",
            }
        )
    if not votes:
        raise DataError(path, "no labels")
    return pd.DataFrame(votes)


def read_behavior_marks(
    path: Path, predicates: set[str], behaviors: list[str], max_mib: float = MAX_FILE_MIB
) -> pd.DataFrame:
    header, _, body = _table(path, ["annotator", "predicate", "behavior"], [], max_mib)
    chosen: dict[tuple[str, str], set[str]] = {}
    for number, record in _records(header, body):
        if not record["annotator"]:
            raise DataError(path, "empty annotator", number)
        if record["predicate"] not in predicates:
            raise DataError(path, f"unknown predicate {record['predicate']!r}", number)
        if record["behavior"] not in behaviors:
            raise DataError(path, f"unknown behavior {record['behavior']!r}", number)
        chosen.setdefault((record["annotator"], record["predicate"]), set()).add(record["behavior"])
    if not chosen:
        raise DataError(path, "no behavior annotations (leave the file out to run without them)")
    return pd.DataFrame(
        [
            {"annotator": annotator, "predicate": predicate, "behavior": b, "marked": b in marked}
            for (annotator, predicate), marked in sorted(chosen.items())
            for b in behaviors
        ]
    )


def read_modality_norms(path: Path, modalities: list[str], max_mib: float = MAX_FILE_MIB) -> pd.DataFrame:
    """``modality_norms.csv``: ``word,<modality>,...`` (module doc)."""
    header, header_row, body = _table(path, ["word"], None, max_mib)
    columns = [c for c in header if c != "word"]
    unknown = [c for c in columns if c not in modalities]
    if unknown:
        raise DataError(
            path, f"column {unknown[0]!r} is not a modality of the dataset ({', '.join(modalities)})", header_row
        )
    if not columns:
        raise DataError(path, f"header names no modality (the dataset's: {', '.join(modalities)})", header_row)
    rows = []
    for number, record in _records(header, body):
        strengths = {}
        for column in columns:
            try:
                strengths[column] = float(record[column])
            except ValueError:
                raise DataError(path, f"column {column!r}: {record[column]!r} is not a number", number) from None
        rows.append((number, record["word"], strengths))
    return normalised_norms(path, rows, columns)


def read(root: Path, config: dict, name: str = "custom") -> Dataset:
    limit = max_file_mib(config, name)
    objects = read_objects(root / "objects.csv", int(config.get("split_seed", 0)), limit)
    index = dict(zip(objects["name"], objects["object"]))
    files = sorted(p for p in (root / "contexts").glob("*.csv") if p.is_file())
    if not files:
        raise DataError(root / "contexts", "no <behavior>__<modality>.csv files found")
    observations = {obs.context: obs for obs in (read_context(p, index, limit) for p in files)}
    behavior_names = sorted({obs.behavior for obs in observations.values()})
    behaviors, transitions, initial = behaviors_from_config(
        read_behaviors(root / "behaviors.yaml", behavior_names, max_mib=limit)
    )
    votes = read_labels(root / "labels.csv", index, limit)
    labels = majority_labels(votes)
    marks_path = root / "behavior_annotations.csv"
    marks = (
        read_behavior_marks(marks_path, set(labels["predicate"]), behavior_names, limit)
        if marks_path.exists()
        else None
    )
    norms_path = root / "modality_norms.csv"
    modalities = sorted({obs.modality for obs in observations.values()})
    norms = read_modality_norms(norms_path, modalities, limit) if norms_path.exists() else None
    return Dataset.configured(
        name,
        config,
        objects=objects,
        observations=observations,
        behaviors=behaviors,
        transitions=transitions,
        labels=labels,
        behavior_marks=marks,
        modality_norms=norms,
        notes={"n_label_rows": int(len(votes))},
        initial_state=initial,
    )
