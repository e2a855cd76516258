"""The 36 containers of Experiment 1 (Sinapov et al. 2014, in perception_pomdp): names
``weight_color_contents``, one feature file per context, 10 trials in order of appearance."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from guided_exploration.common.errors import DataError
from guided_exploration.datasets.dataset import Dataset, Observations, behaviors_from_config
from guided_exploration.datasets.features import check_trials, feature_matrix, read_rows

ROOT = "perception_pomdp/data/icra2014"


def read_objects(path: Path) -> pd.DataFrame:
    names = [cells[0].strip() for _, cells in read_rows(path)]
    for number, name in enumerate(names, start=1):
        if names.index(name) + 1 != number:
            raise DataError(path, f"object {name!r} listed twice", number)
    return pd.DataFrame({"object": np.arange(len(names)), "name": names, "split": None})


def labels_from_names(objects: pd.DataFrame, types: dict[str, list[str]]) -> tuple[pd.DataFrame, dict[str, str]]:
    """A predicate holds when its word is part of the object's name."""
    predicate_type = {word: kind for kind, words in types.items() for word in words}
    rows = []
    for obj, name in zip(objects["object"], objects["name"]):
        words = set(name.split("_"))
        rows += [
            {
                "predicate": p,
                "object": int(obj),
                "label": np.int8(1 if p in words else -1),
                "n_votes": 0,
                "n_positive_votes": 0,
            }
            for p in predicate_type
        ]
    return pd.DataFrame(rows), predicate_type


def read_observations(folder: Path, objects: pd.DataFrame, behaviors: list[str]) -> dict[str, Observations]:
    files = sorted(folder.glob("*.txt"))
    if not files:
        raise DataError(folder, "no BEHAVIOR-MODALITY.txt feature files found")
    index = dict(zip(objects["name"], objects["object"]))
    observations = {}
    for path in files:
        behavior, _, modality = path.stem.rpartition("-")
        if behavior not in behaviors:
            raise DataError(path, f"unknown behavior {behavior!r} (dataset config lists {behaviors})")
        rows = read_rows(path)
        matrix = feature_matrix(path, rows, id_columns=1)
        ids, trials, seen = [], [], {}
        for number, cells in rows:
            name = cells[0].strip()
            if name not in index:
                raise DataError(path, f"unknown object name {name!r}", number)
            seen.setdefault(name, []).append(number)
            ids.append(index[name])
            trials.append(len(seen[name]))
        counts = {name: len(r) for name, r in seen.items()}
        n_trials = max(counts.values())
        for name in objects["name"]:
            if counts.get(name, 0) != n_trials:
                raise DataError(path, f"object {name!r} has {counts.get(name, 0)} trials, others {n_trials}")
        for name, numbers in seen.items():
            check_trials(path, list(range(1, len(numbers) + 1)), numbers, n_trials)
        obs = Observations(behavior, modality, np.array(ids), np.array(trials), matrix)
        observations[obs.context] = obs
    return observations


def read(raw: Path, config: dict, name: str = "icra2014") -> Dataset:
    root = raw / ROOT
    objects = read_objects(root / "objects.txt")
    behaviors, transitions, initial = behaviors_from_config(config)
    observations = read_observations(root / "sensorimotor_features", objects, list(behaviors["behavior"]))
    labels, types = labels_from_names(objects, config["predicate_types"])
    return Dataset.configured(
        name,
        config,
        default_max_uses=1,
        objects=objects,
        observations=observations,
        behaviors=behaviors,
        transitions=transitions,
        labels=labels,
        predicate_types=types,
        initial_state=initial,
    )
