"""A user's own pre-extracted features in the documented generic layout (README, "Your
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

from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from ..errors import DataError
from .dataset import EXPLORED, UNEXPLORED, Dataset, Observations, behaviors_from_config, majority_labels, normalised_norms
from .features import check_trials, feature_matrix, read_rows


def _table(path: Path, required: list[str]) -> tuple[list[str], list[tuple[int, list[str]]]]:
    rows = read_rows(path)
    header = [c.strip() for c in rows[0][1]]
    missing = [c for c in required if c not in header]
    if missing:
        raise DataError(path, f"header lacks column {missing[0]!r} (has {header})", rows[0][0])
    body = rows[1:]
    for number, cells in body:
        if len(cells) != len(header):
            raise DataError(path, f"expected {len(header)} columns, got {len(cells)}", number)
    return header, body


def read_objects(path: Path, seed: int) -> pd.DataFrame:
    header, body = _table(path, ["object"])
    names, splits = [], []
    for number, cells in body:
        record = dict(zip(header, (c.strip() for c in cells)))
        if not record["object"]:
            raise DataError(path, "empty object name", number)
        if record["object"] in names:
            raise DataError(path, f"object {record['object']!r} listed twice", number)
        split = record.get("split", "")
        if split not in ("", EXPLORED, UNEXPLORED):
            raise DataError(path, f"split must be '{EXPLORED}' or '{UNEXPLORED}', got {split!r}", number)
        names.append(record["object"])
        splits.append(split or None)
    if not names:
        raise DataError(path, "no objects listed")
    given = [s is not None for s in splits]
    if any(given) and not all(given):
        raise DataError(path, "split given for some objects only: give it for all or none", body[given.index(False)][0])
    if not any(given):
        order = np.random.default_rng(seed).permutation(len(names))
        splits = [EXPLORED if rank < len(names) // 2 else UNEXPLORED for rank in np.argsort(order)]
    return pd.DataFrame({"object": np.arange(len(names)), "name": names, "split": splits})


def read_context(path: Path, index: dict[str, int]) -> Observations:
    header, body = _table(path, ["object", "trial"])
    if header[:2] != ["object", "trial"] or len(header) < 3:
        raise DataError(path, "header must be 'object,trial,f0,...,fN'", 1)
    if not body:
        raise DataError(path, "no observations")
    matrix = feature_matrix(path, body, id_columns=2)
    objects, trials, rows_of = [], [], {}
    for number, cells in body:
        name = cells[0].strip()
        if name not in index:
            raise DataError(path, f"unknown object name {name!r} (not in objects.csv)", number)
        try:
            trial = int(cells[1])
        except ValueError:
            raise DataError(path, f"trial must be an integer, got {cells[1]!r}", number) from None
        objects.append(index[name])
        trials.append(trial)
        rows_of.setdefault(name, []).append((trial, number))
    n_trials = max(t for pairs in rows_of.values() for t, _ in pairs)
    for name in index:
        pairs = rows_of.get(name)
        if not pairs:
            raise DataError(path, f"object {name!r} has no observations")
        check_trials(path, [t for t, _ in pairs], [r for _, r in pairs], n_trials)
    behavior, _, modality = path.stem.partition("__")
    if not behavior or not modality:
        raise DataError(path, "file name must be <behavior>__<modality>.csv")
    return Observations(behavior, modality, np.array(objects), np.array(trials), matrix)


def read_labels(path: Path, index: dict[str, int]) -> pd.DataFrame:
    header, body = _table(path, ["predicate", "object", "label"])
    votes = []
    for number, cells in body:
        record = dict(zip(header, (c.strip() for c in cells)))
        if record["object"] not in index:
            raise DataError(path, f"unknown object name {record['object']!r}", number)
        if record["label"] not in ("0", "1"):
            raise DataError(path, f"label must be 0 or 1, got {record['label']!r}", number)
        if not record["predicate"]:
            raise DataError(path, "empty predicate", number)
        votes.append({"annotator": len(votes), "object": index[record["object"]], "predicate": record["predicate"], "vote": record["label"] == "1"})
    if not votes:
        raise DataError(path, "no labels")
    return pd.DataFrame(votes)


def read_behavior_marks(path: Path, predicates: set[str], behaviors: list[str]) -> pd.DataFrame:
    header, body = _table(path, ["annotator", "predicate", "behavior"])
    chosen: dict[tuple[str, str], set[str]] = {}
    for number, cells in body:
        record = dict(zip(header, (c.strip() for c in cells)))
        if record["predicate"] not in predicates:
            raise DataError(path, f"unknown predicate {record['predicate']!r}", number)
        if record["behavior"] not in behaviors:
            raise DataError(path, f"unknown behavior {record['behavior']!r}", number)
        chosen.setdefault((record["annotator"], record["predicate"]), set()).add(record["behavior"])
    return pd.DataFrame(
        [
            {"annotator": annotator, "predicate": predicate, "behavior": b, "marked": b in marked}
            for (annotator, predicate), marked in sorted(chosen.items())
            for b in behaviors
        ]
    )


def read_modality_norms(path: Path, modalities: list[str]) -> pd.DataFrame:
    """``modality_norms.csv``: ``word,<modality>,...`` (module doc)."""
    header, body = _table(path, ["word"])
    columns = [c for c in header if c != "word"]
    unknown = [c for c in columns if c not in modalities]
    if unknown:
        raise DataError(path, f"column {unknown[0]!r} is not a modality of the dataset ({', '.join(modalities)})", 1)
    if not columns:
        raise DataError(path, f"header names no modality (the dataset's: {', '.join(modalities)})", 1)
    if len(set(columns)) != len(columns):
        raise DataError(path, "a modality column is listed twice", 1)
    rows = []
    for number, cells in body:
        record = dict(zip(header, (c.strip() for c in cells)))
        strengths = {}
        for column in columns:
            try:
                strengths[column] = float(record[column])
            except ValueError:
                raise DataError(path, f"column {column!r}: {record[column]!r} is not a number", number) from None
        rows.append((number, record["word"], strengths))
    return normalised_norms(path, rows, columns)


def read_behaviors(path: Path, behaviors: list[str]) -> dict:
    if not path.is_file():
        return {"behaviors": {b: {"seconds": 1.0} for b in behaviors}}
    try:
        spec = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise DataError(path, f"not valid YAML: {exc}") from None
    if not isinstance(spec, dict) or not isinstance(spec.get("behaviors"), dict):
        raise DataError(path, "expected a mapping with a 'behaviors' mapping")
    unknown = sorted(set(spec["behaviors"]) - set(behaviors))
    if unknown:
        raise DataError(path, f"behavior {unknown[0]!r} has no observations in the dataset")
    missing = sorted(set(behaviors) - set(spec["behaviors"]))
    if missing:
        raise DataError(path, f"behavior {missing[0]!r} of contexts/ is not described")
    for name, b in spec["behaviors"].items():
        if not isinstance(b, dict) or not isinstance(b.get("seconds"), (int, float)) or b["seconds"] <= 0:
            raise DataError(path, f"behavior {name!r} needs a positive 'seconds'")
    return spec


def read(root: Path, config: dict, name: str = "custom") -> Dataset:
    objects = read_objects(root / "objects.csv", int(config.get("split_seed", 0)))
    index = dict(zip(objects["name"], objects["object"]))
    files = sorted((root / "contexts").glob("*.csv"))
    if not files:
        raise DataError(root / "contexts", "no <behavior>__<modality>.csv files found")
    observations = {obs.context: obs for obs in (read_context(p, index) for p in files)}
    behavior_names = sorted({obs.behavior for obs in observations.values()})
    behaviors, transitions, initial = behaviors_from_config(read_behaviors(root / "behaviors.yaml", behavior_names))
    votes = read_labels(root / "labels.csv", index)
    labels = majority_labels(votes)
    marks_path = root / "behavior_annotations.csv"
    marks = read_behavior_marks(marks_path, set(labels["predicate"]), behavior_names) if marks_path.is_file() else None
    norms_path = root / "modality_norms.csv"
    modalities = sorted({obs.modality for obs in observations.values()})
    norms = read_modality_norms(norms_path, modalities) if norms_path.is_file() else None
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
