"""The 32 "I Spy" objects of Experiment 2: features from perception_classifiers, labels,
behavior annotations and Lynott & Connell's modality norms from object_exploration,
behavior times from perception_pomdp."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd

from guided_exploration.common.errors import DataError
from guided_exploration.datasets.dataset import (
    EXPLORED,
    UNEXPLORED,
    Dataset,
    Observations,
    behaviors_from_config,
    majority_labels,
    normalised_norms,
)
from guided_exploration.datasets.features import check_trials, feature_matrix, read_rows

FEATURES = "perception_classifiers/data"
ANNOTATIONS = "object_exploration/data"
_TRIAL = re.compile(r"^(?:pics/)?(?P<name>.*?)_(?P<trial>\d*)(?:\.[A-Za-z]+)?$")


def read_objects(path: Path) -> pd.DataFrame:
    """``object_list.csv``: ``name,N`` per object; object id (oidx) = N - 1."""
    rows, seen = [], {}
    for number, cells in read_rows(path):
        if len(cells) != 2 or not cells[1].strip().isdigit():
            raise DataError(path, f"expected 'name,number', got {','.join(cells)!r}", number)
        name, index = cells[0].strip(), int(cells[1]) - 1
        if index in seen:
            raise DataError(path, f"object number {index + 1} listed twice (first at row {seen[index]})", number)
        seen[index] = number
        rows.append({"object": index, "name": name})
    return pd.DataFrame(rows).sort_values("object", ignore_index=True)


def _trials(path: Path, name: str, rows: list[tuple[int, list[str]]]) -> list[int]:
    """Trial numbers from row ids ``name_k``, ``pics/name_k.JPG`` or ``name_`` (row order)."""
    trials = []
    for order, (number, cells) in enumerate(rows, start=1):
        match = _TRIAL.match(cells[0].strip())
        if match is None or match["name"] != name:
            raise DataError(path, f"row id {cells[0]!r} names an unknown object (expected {name!r})", number)
        trials.append(int(match["trial"]) if match["trial"] else order)
    return trials


def read_observations(root: Path, objects: pd.DataFrame, behaviors: list[str]) -> dict[str, Observations]:
    folders = {int(o): root / f"obj{int(o) + 1}" for o in objects["object"]}
    known = set(folders.values())
    for folder in sorted(root.glob("obj*")):
        if folder.is_dir() and folder not in known:
            raise DataError(folder, "folder of an object not listed in etc/object_list.csv")
    contexts = sorted(
        {(p.parent.parent.name, p.parent.name) for f in folders.values() for p in f.glob("*/*/features.csv")}
    )
    if not contexts:
        raise DataError(root, "no features files found (expected objN/BEHAVIOR/MODALITY/features.csv)")
    observations = {}
    names = objects.set_index("object")["name"]
    for behavior, modality in contexts:
        if behavior not in behaviors:
            raise DataError(
                root / "obj1" / behavior, f"unknown behavior '{behavior}' (dataset config lists {behaviors})"
            )
        blocks, dimension, n_trials = [], None, None
        for obj, folder in folders.items():
            path = folder / behavior / modality / "features.csv"
            rows = read_rows(path)
            matrix = feature_matrix(path, rows, id_columns=1, dimension=dimension)
            dimension = matrix.shape[1]
            trials = _trials(path, names[obj], rows)
            check_trials(path, trials, [r for r, _ in rows], n_trials)
            n_trials = len(trials)
            blocks.append((np.full(len(trials), obj), np.array(trials), matrix))
        obs = Observations(behavior, modality, *(np.concatenate(parts) for parts in zip(*blocks)))
        observations[obs.context] = obs
    return observations


def read_label_votes(path: Path, objects: set[int]) -> pd.DataFrame:
    """``sparse_annotation_format.csv``: per (annotator, object) the predicates marked TRUE."""
    rows = read_rows(path)
    header_row, header = rows[0]
    if header[:2] != ["sidx", "oidx"] or len(header) < 3:
        raise DataError(path, "header must be 'sidx,oidx,<predicates...>'", header_row)
    predicates = [p.strip() for p in header[2:]]
    votes, seen = [], {}
    for number, cells in rows[1:]:
        try:
            annotator, obj = int(cells[0]), int(cells[1])
        except (ValueError, IndexError):
            raise DataError(path, "sidx and oidx must be integers", number) from None
        if obj not in objects:
            raise DataError(path, f"unknown object {obj}", number)
        if (annotator, obj) in seen:
            raise DataError(
                path, f"annotator {annotator} labels object {obj} twice (first at row {seen[annotator, obj]})", number
            )
        seen[annotator, obj] = number
        marked = {c.strip() for c in cells[2:] if c.strip()}
        unknown = sorted(marked - set(predicates))
        if unknown:
            raise DataError(path, f"unknown predicate {unknown[0]!r}", number)
        votes += [{"annotator": annotator, "object": obj, "predicate": p, "vote": p in marked} for p in predicates]
    return pd.DataFrame(votes)


def read_behavior_marks(path: Path, predicates: set[str], behaviors: list[str]) -> pd.DataFrame:
    """``behavior_annotations.csv``: ``subject;predicate;behaviors`` (comma separated)."""
    rows = read_rows(path, delimiter=";")
    if [c.strip() for c in rows[0][1]] != ["subject", "predicate", "behaviors"]:
        raise DataError(path, "header must be 'subject;predicate;behaviors'", rows[0][0])
    marks, seen = [], {}
    for number, cells in rows[1:]:
        if len(cells) != 3:
            raise DataError(path, f"expected 3 fields separated by ';', got {len(cells)}", number)
        try:
            annotator = int(cells[0])
        except ValueError:
            raise DataError(path, f"subject must be an integer, got {cells[0]!r}", number) from None
        predicate = cells[1].strip()
        if predicate not in predicates:
            raise DataError(path, f"unknown predicate {predicate!r}", number)
        if (annotator, predicate) in seen:
            raise DataError(path, f"subject {annotator} annotates {predicate!r} twice", number)
        seen[annotator, predicate] = number
        chosen = {b.strip() for b in cells[2].split(",") if b.strip()}
        unknown = sorted(chosen - set(behaviors))
        if unknown:
            raise DataError(path, f"unknown behavior {unknown[0]!r}", number)
        marks += [
            {"annotator": annotator, "predicate": predicate, "behavior": b, "marked": b in chosen} for b in behaviors
        ]
    return pd.DataFrame(marks)


def read_costs(path: Path, column: int) -> dict[str, float]:
    costs = {}
    for number, cells in read_rows(path):
        try:
            costs[cells[0].strip()] = float(cells[column])
        except (ValueError, IndexError):
            raise DataError(
                path, f"expected 'behavior,seconds,...' with a number in column {column + 1}", number
            ) from None
    return costs


# A word the norms list twice (Lynott & Connell's adjectives and nouns: "faint") keeps
# the row of this class, the predicates being properties.
PREFERRED_CLASS = "Adjective"


def read_lynott_norms(
    path: Path, mapping: dict, modalities: list[str], where: str = "dataset.ispy32.modality_norms"
) -> pd.DataFrame:
    """``lynott_modality_norms.csv`` (a ``Word`` column, a ``Class`` column and the norms'
    ``<Sense>StrengthMean`` columns) as the ``modality_norms`` table: each norm column of
    ``mapping`` (column -> the dataset modalities it stands for) split equally among its
    modalities, then normalised per word, as the authors' get_modalities_from_norms.py
    did. A modality no column maps to is absent (the estimator gives its contexts 0)."""
    if not isinstance(mapping, dict) or not mapping:
        raise DataError(
            "params.yaml", f"{where}.modalities must map norm columns to lists of modalities, got {mapping!r}"
        )
    targets = {
        column: [mapping[column]] if isinstance(mapping[column], str) else list(mapping[column] or [])
        for column in mapping
    }
    unknown = sorted({m for ms in targets.values() for m in ms} - set(modalities))
    if unknown:
        raise DataError(
            "params.yaml",
            f"{where}.modalities: {unknown[0]!r} is not a modality of the dataset ({', '.join(modalities)})",
        )
    if any(not ms for ms in targets.values()):
        raise DataError("params.yaml", f"{where}.modalities: every norm column needs at least one modality")
    mapped = list(dict.fromkeys(m for ms in targets.values() for m in ms))
    rows = read_rows(path)
    header_row, header = rows[0]
    header = [c.strip() for c in header]
    missing = [c for c in ["Word", *targets] if c not in header]
    if missing:
        raise DataError(path, f"header lacks column {missing[0]!r}", header_row)
    word_at, class_at = header.index("Word"), header.index("Class") if "Class" in header else None
    columns = [header.index(c) for c in targets]
    kept: dict[str, tuple[int, str, dict[str, float]]] = {}
    classes: dict[str, str] = {}
    for number, cells in rows[1:]:
        if len(cells) != len(header):
            raise DataError(path, f"expected {len(header)} columns, got {len(cells)}", number)
        word = cells[word_at].strip()
        strengths = dict.fromkeys(mapped, 0.0)
        for column, at in zip(targets, columns):
            try:
                value = float(cells[at])
            except ValueError:
                raise DataError(path, f"column {column!r}: non-numeric value {cells[at]!r}", number) from None
            for modality in targets[column]:
                strengths[modality] += value / len(targets[column])
        word_class = cells[class_at].strip() if class_at is not None else ""
        if word in kept and (classes[word] == PREFERRED_CLASS or word_class != PREFERRED_CLASS):
            if classes[word] == word_class:
                raise DataError(
                    path,
                    f"word {word!r} listed twice as {word_class or 'the same class'} (first at row {kept[word][0]})",
                    number,
                )
            continue
        kept[word] = (number, word, strengths)
        classes[word] = word_class
    return normalised_norms(path, sorted(kept.values()), mapped)


def read(raw: Path, config: dict, name: str = "ispy32") -> Dataset:
    objects = read_objects(raw / FEATURES / "etc" / "object_list.csv")
    split = config["split"]
    membership = {**{o: EXPLORED for o in split[EXPLORED]}, **{o: UNEXPLORED for o in split[UNEXPLORED]}}
    unknown = sorted(set(membership) - set(objects["object"]))
    if unknown:
        raise DataError("dataset config", f"split names unknown object {unknown[0]}")
    objects["split"] = objects["object"].map(membership)
    costs = read_costs(raw / config["costs"]["file"], config["costs"]["column"])
    behaviors, transitions, initial = behaviors_from_config(config, costs)
    names = list(behaviors["behavior"])
    observations = read_observations(raw / FEATURES, objects, names)
    votes = read_label_votes(raw / ANNOTATIONS / "sparse_annotation_format.csv", set(objects["object"]))
    labels = majority_labels(votes)
    marks = read_behavior_marks(raw / ANNOTATIONS / "behavior_annotations.csv", set(labels["predicate"]), names)
    norms = None
    if config.get("modality_norms"):
        spec = config["modality_norms"]
        if not isinstance(spec, dict) or not spec.get("file"):
            raise DataError(
                "params.yaml", f"dataset.{name}.modality_norms needs a file (under the dataset's path) and modalities"
            )
        modalities = sorted({obs.modality for obs in observations.values()})
        norms = read_lynott_norms(
            raw / spec["file"], spec.get("modalities"), modalities, f"dataset.{name}.modality_norms"
        )
    return Dataset.configured(
        name,
        config,
        objects=objects,
        observations=observations,
        behaviors=behaviors,
        transitions=transitions,
        labels=labels,
        label_votes=votes,
        behavior_marks=marks,
        modality_norms=norms,
        initial_state=initial,
    )
