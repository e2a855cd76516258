"""A user's raw robot recordings (docs/raw_recordings.md): ``<object>/<behavior>/trial_<k>/``
folders holding ``audio.wav``, ``effort.csv``, ``image.png|jpg`` and ``cloud.pcd``, beside
the generic layout's ``objects.csv``, ``labels.csv`` and optional ``behaviors.yaml`` and
``behavior_annotations.csv``. The extractors named by ``modalities`` turn each file into
the observation of context ``<behavior>__<modality>``."""

from __future__ import annotations

import inspect
import logging
import re
import time
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

from guided_exploration.common.errors import DataError
from guided_exploration.common.progress import progress
from guided_exploration.datasets import extractors
from guided_exploration.datasets.behaviors import read_behaviors
from guided_exploration.datasets.custom import read_behavior_marks, read_labels, read_objects
from guided_exploration.datasets.dataset import (
    Dataset,
    Observations,
    behaviors_from_config,
    context_name,
    majority_labels,
)
from guided_exploration.datasets.features import max_file_mib

log = logging.getLogger(__name__)

TRIAL = re.compile(r"trial_([1-9][0-9]*)")
LAYOUT_FILES = ("objects.csv", "labels.csv", "behaviors.yaml", "behavior_annotations.csv")

# (behavior, modality) -> object -> trial -> file
Recordings = dict[tuple[str, str], dict[int, dict[int, Path]]]


def extractor_params(config: dict, name: str) -> dict[str, dict]:
    """Per selected modality its extractor's parameters: the function's defaults updated
    by ``extractors.<modality>`` of the config; an unknown modality or key is an error."""
    where = f"dataset.{name}"
    modalities = config.get("modalities") or list(extractors.EXTRACTORS)
    unknown = [m for m in modalities if m not in extractors.EXTRACTORS]
    if unknown:
        raise DataError(
            "params.yaml",
            f"{where}.modalities: unknown modality {unknown[0]!r}; known: {', '.join(extractors.EXTRACTORS)}",
        )
    given = config.get("extractors") or {}
    stray = sorted(set(given) - set(extractors.EXTRACTORS))
    if stray:
        raise DataError(
            "params.yaml",
            f"{where}.extractors: unknown modality {stray[0]!r}; known: {', '.join(extractors.EXTRACTORS)}",
        )
    chosen = {}
    for modality in modalities:
        function = extractors.EXTRACTORS[modality].function
        accepted = [p for p in inspect.signature(function).parameters if p != "path"]
        section = given.get(modality) or {}
        bad = sorted(set(section) - set(accepted))
        if bad:
            raise DataError(
                "params.yaml",
                f"{where}.extractors.{modality}: unknown parameter {bad[0]!r}; known: {', '.join(accepted)}",
            )
        chosen[modality] = {**extractors.EXTRACTORS[modality].defaults(), **section}
    return chosen


def scan(root: Path, names: list[str], modalities: list[str]) -> tuple[Recordings, Counter, set[str]]:
    """Every recording of a selected modality, the count of each file name skipped (files
    no extractor reads, files of modalities not selected) and every behavior folder name."""
    skipped: Counter = Counter()
    behaviors: set[str] = set()
    for path in sorted(root.iterdir()):
        if path.name.startswith("."):
            continue
        if path.is_dir() and path.name not in names:
            raise DataError(path, "folder names no object of objects.csv")
        if path.is_file() and path.name not in LAYOUT_FILES:
            skipped[path.name] += 1
    recordings: Recordings = defaultdict(dict)
    for index, name in enumerate(names):
        folder = root / name
        if not folder.is_dir():
            raise DataError(folder, f"folder of object {name!r} (objects.csv) is missing")
        for behavior_dir in sorted(p for p in folder.iterdir() if not p.name.startswith(".")):
            if not behavior_dir.is_dir():
                skipped[behavior_dir.name] += 1
                continue
            behaviors.add(behavior_dir.name)
            for trial_dir in sorted(p for p in behavior_dir.iterdir() if not p.name.startswith(".")):
                match = TRIAL.fullmatch(trial_dir.name)
                if not trial_dir.is_dir() or not match:
                    raise DataError(trial_dir, "expected only trial_<k> folders (k = 1, 2, ...) in a behavior folder")
                _scan_trial(trial_dir, behavior_dir.name, index, int(match.group(1)), modalities, recordings, skipped)
    return recordings, skipped, behaviors


def _scan_trial(
    folder: Path, behavior: str, obj: int, trial: int, modalities: list[str], recordings: Recordings, skipped: Counter
) -> None:
    for path in sorted(p for p in folder.iterdir() if not p.name.startswith(".")):
        chosen = [m for m in extractors.FILES.get(path.name, ()) if m in modalities]
        if not chosen:
            skipped[path.name] += 1
            continue
        for modality in chosen:
            trials = recordings[behavior, modality].setdefault(obj, {})
            if trial in trials:
                raise DataError(folder, f"holds both {trials[trial].name} and {path.name}: keep one")
            trials[trial] = path


def check_complete(root: Path, recordings: Recordings, names: list[str]) -> None:
    """Every object has trials 1..n of every context, n the most any object has."""
    for (behavior, modality), by_object in sorted(recordings.items()):
        n_trials = max(max(trials) for trials in by_object.values())
        usual = Counter(p.name for trials in by_object.values() for p in trials.values()).most_common(1)[0][0]
        for index, name in enumerate(names):
            trials = by_object.get(index, {})
            for k in range(1, n_trials + 1):
                if k not in trials:
                    raise DataError(
                        root / name / behavior / f"trial_{k}" / usual,
                        f"missing trial {k} of context {context_name(behavior, modality)} (expected trials "
                        f"1..{n_trials})",
                    )


def extract(recordings: Recordings, params: dict[str, dict]) -> tuple[dict[str, Observations], dict[str, list[float]]]:
    """The observations of every context and the seconds each extraction took, per modality."""
    seconds: dict[str, list[float]] = defaultdict(list)
    params = dict(params)
    for modality, values in params.items():
        infer = extractors.EXTRACTORS[modality].infer
        files = [
            t[k] for (_, m), by in sorted(recordings.items()) if m == modality for t in by.values() for k in sorted(t)
        ]
        if infer and files and any(v is None for v in values.values()):
            inferred = infer(files[0])
            params[modality] = {k: (inferred.get(k, v) if v is None else v) for k, v in values.items()}
    observations = {}
    jobs = [
        (key, obj, k, path)
        for key, by in sorted(recordings.items())
        for obj, t in sorted(by.items())
        for k, path in sorted(t.items())
    ]
    rows: dict[tuple[str, str], list] = defaultdict(list)
    for (behavior, modality), obj, k, path in progress(jobs, desc="extract", unit="file"):
        start = time.perf_counter()
        vector = np.asarray(extractors.EXTRACTORS[modality].function(path, **params[modality]), dtype=np.float64)
        seconds[modality].append(time.perf_counter() - start)
        if not np.isfinite(vector).all():
            raise DataError(path, f"{modality} features are not all finite numbers")
        rows[behavior, modality].append((obj, k, path, vector))
    for (behavior, modality), found in rows.items():
        dimension = len(found[0][3])
        for _, _, path, vector in found:
            if len(vector) != dimension:
                raise DataError(path, f"{len(vector)} {modality} features, the other trials give {dimension}")
        obs = Observations(
            behavior,
            modality,
            np.array([f[0] for f in found]),
            np.array([f[1] for f in found]),
            np.vstack([f[3] for f in found]),
        )
        observations[obs.context] = obs
    return observations, seconds


def read(root: Path, config: dict, name: str = "raw") -> Dataset:
    params = extractor_params(config, name)
    limit = max_file_mib(config, name)
    objects = read_objects(root / "objects.csv", int(config.get("split_seed", 0)), limit)
    names = list(objects["name"])
    index = dict(zip(names, objects["object"]))
    recordings, skipped, behavior_folders = scan(root, names, list(params))
    if not recordings:
        raise DataError(
            root, f"no recordings of the modalities {', '.join(params)} found in <object>/<behavior>/trial_<k>/"
        )
    check_complete(root, recordings, names)
    for file_name, count in sorted(skipped.items()):
        log.info("%s: skipped %d file(s) named %s (no selected modality reads them)", root, count, file_name)
    observations, seconds = extract(recordings, params)
    for modality, spent in seconds.items():
        log.info("%s: %d observation(s), %.1f ms each", modality, len(spent), 1000 * float(np.mean(spent)))
    behavior_names = sorted({obs.behavior for obs in observations.values()})
    unobserved = sorted(behavior_folders - set(behavior_names))
    if unobserved:
        log.info("%s: behaviors left out, no selected modality recorded them: %s", root, ", ".join(unobserved))
    spec = read_behaviors(root / "behaviors.yaml", sorted(behavior_folders), keep=behavior_names, max_mib=limit)
    behaviors, transitions, initial = behaviors_from_config(spec)
    votes = read_labels(root / "labels.csv", index, limit)
    labels = majority_labels(votes)
    marks_path = root / "behavior_annotations.csv"
    marks = None
    if marks_path.is_file():
        marks = read_behavior_marks(marks_path, set(labels["predicate"]), sorted(behavior_folders), limit)
        marks = marks[marks["behavior"].isin(behavior_names)].reset_index(drop=True)
    types = {word: kind for kind, words in (config.get("predicate_types") or {}).items() for word in words}
    return Dataset.configured(
        name,
        config,
        # Without a cap in the config, a behavior can be used as often as every object has trials.
        default_max_uses=min(int(obs.trials.max()) for obs in observations.values()),
        objects=objects,
        observations=observations,
        behaviors=behaviors,
        transitions=transitions,
        labels=labels,
        predicate_types={p: types[p] for p in labels["predicate"].unique() if p in types},
        behavior_marks=marks,
        notes={
            "n_label_rows": len(votes),
            "n_extracted": {m: len(s) for m, s in seconds.items()},
            "n_skipped_files": dict(sorted(skipped.items())),
        },
        initial_state=initial,
    )
