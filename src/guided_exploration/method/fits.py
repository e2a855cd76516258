"""Classifier fits shared across protocols (docs/speed.md, "Shared classifier fits"): the
per-(dataset, classifier) leave-one-object-out work, fit once and read by every protocol
and the classifier study that needs it, whatever its weight formula.

A :class:`SideFits` holds one side of a split (its objects and predicates) for numbers of
observations ``ns``: the outer predictions (each object's observations predicted by
G_{p,c} trained on the other objects) and the nested confusion counts (per held-out
object o, the leave-one-object-out over the others, as evaluation._nested_counts). The
weight formula (kappa.weight_counts) is applied where they are read, so Cohen's kappa
(fidelity paper) and the authors' formula (fidelity authors) read the same table.

Fits are made as :class:`~.classifiers.KernelCache` makes them elsewhere (fold + predict,
a constant training set predicting its class without a fit), one fold shared by every
predicate: the predictions of evaluation.fold_tables, reliability.loo_counts_many and
the classifier study, bit for bit (tests/test_fits.py)."""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd
from joblib import Parallel, delayed

from guided_exploration.common.errors import DataError
from guided_exploration.common.io import write_json, write_parquet
from guided_exploration.common.kappa import confusion_counts, weight_counts
from guided_exploration.common.progress import progress
from guided_exploration.common.records import stage_address
from guided_exploration.datasets import Dataset
from guided_exploration.method.classifiers import ClassifierSpec, KernelCache
from guided_exploration.method.evaluation import FoldTables
from guided_exploration.method.reliability import COUNTS, label_vector, observation_rows


def fit_spec(spec: ClassifierSpec) -> ClassifierSpec:
    """The part of a spec the fits depend on: the combination of context decisions reset."""
    return replace(spec, combine="eq1", combine_param=None)


def features_digest(ds: Dataset, objects: np.ndarray, contexts: list[str]) -> str:
    """sha256 of the observations the fits are made on (the cubes of ``objects``, in order)."""
    digest = hashlib.sha256()
    for c in contexts:
        cube = np.ascontiguousarray(ds.observations[c].cube(objects), dtype=np.float64)
        digest.update(c.encode() + str(cube.shape).encode() + cube.tobytes())
    return digest.hexdigest()


@dataclass(frozen=True)
class SideFits:
    """One side of a split: ``outer`` int8 [predicate, context, n index, object, k] (the
    prediction of the object's k-th observation, k < n; 0 beyond), ``nested`` int64
    [predicate, context, n index, object, (tp, fp, fn, tn)] (None when not fit)."""

    predicates: tuple[str, ...]
    contexts: tuple[str, ...]
    objects: np.ndarray
    labels: np.ndarray  # [predicate, object] in +-1
    ns: tuple[int, ...]
    outer: np.ndarray
    nested: np.ndarray | None
    digest: str

    def index(self, predicate: str) -> int:
        return self.predicates.index(predicate)

    def loo_counts(self) -> np.ndarray:
        """[predicate, context, (tp, fp, fn, tn)]: leave-one-object-out with every object's
        ``ns[-1]`` observations (reliability.loo_counts)."""
        n = self.ns[-1]
        predicted = self.outer[:, :, -1, :, :n]  # [p, c, o, k]
        truth = np.broadcast_to(self.labels[:, None, :, None], predicted.shape)
        shape = (*predicted.shape[:2], -1)
        return np.stack(confusion_counts(truth.reshape(shape), predicted.reshape(shape)), axis=-1).astype(np.int64)

    def outer_mean(self) -> np.ndarray:
        """[predicate, context, n index, object]: the mean prediction over the first n."""
        ns = np.array(self.ns)
        return self.outer.sum(axis=-1, dtype=np.float64) / ns[None, None, :, None]

    def fold_tables(self, predicate: str, metric: str = "cohen") -> FoldTables:
        """evaluation.fold_tables of one test predicate (``ns`` = 1..N), ``metric`` applied here."""
        n_trials = self.ns[-1]
        if self.ns != tuple(range(1, n_trials + 1)) or self.nested is None:
            raise ValueError(f"fold tables need n = 1..{n_trials} with nested counts, got {self.ns}")
        p = self.index(predicate)
        shape = (len(self.contexts), n_trials + 1, len(self.objects))
        outer_mean, nested = np.zeros(shape), np.zeros(shape)
        outer_mean[:, 1:] = self.outer_mean()[p]
        nested[:, 1:] = weight_counts(*np.moveaxis(self.nested[p], -1, 0), metric=metric)
        predictions = np.zeros((*shape, n_trials), dtype=np.int8)
        predictions[:, 1:] = self.outer[p]
        return FoldTables(self.contexts, outer_mean, nested, predictions)


def _context_fits(
    spec: ClassifierSpec,
    cube: np.ndarray,
    labels: np.ndarray,
    ns: tuple[int, ...],
    nested: bool,
    known: np.ndarray | None = None,
    outer_fits: bool = True,
):
    """One context, every predicate (``labels`` [predicate, object]): outer predictions
    [p, n index, o, k] (0 without ``outer_fits``) and nested counts [p, n index, o, 4] (or
    None); ``known`` [p, o, 4]: the nested counts with ``ns[-1]`` observations, read
    instead of fit."""
    n_objects, n_trials, _ = cube.shape
    n_predicates = len(labels)
    cache = KernelCache(spec, cube.reshape(n_objects * n_trials, -1))
    others = ~np.eye(n_objects, dtype=bool)
    outer = np.zeros((n_predicates, len(ns), n_objects, n_trials), dtype=np.int8)
    counts = np.zeros((n_predicates, len(ns), n_objects, 4), dtype=np.int64) if nested else None

    def predict_all(train, test, keep, n):
        """Every predicate's predictions of rows ``test`` (KernelCache.predict_each)."""
        return cache.predict_each(train, test, labels[:, keep], n)

    for j, n in enumerate(ns):
        rows = observation_rows((n_objects, n_trials), n)
        for o in range(n_objects if outer_fits else 0):
            outer[:, j, o, :n] = predict_all(rows[others[o]].ravel(), rows[o], others[o], n)
        if not nested:
            continue
        if known is not None and n == ns[-1]:
            counts[:, j] = known
            continue
        pair = np.zeros((n_predicates, n_objects, n_objects, n), dtype=np.int8)
        for o in range(n_objects):
            for i in range(o + 1, n_objects):
                keep = others[o] & others[i]
                predicted = predict_all(rows[keep].ravel(), np.concatenate([rows[o], rows[i]]), keep, n)
                pair[:, i, o], pair[:, o, i] = predicted[:, :n], predicted[:, n:]
        positive = (labels > 0)[:, None, :, None]  # [p, o, i, k]
        said = pair > 0
        inside = others[None, :, :, None]
        for x, cell in enumerate(
            (positive & said, ~positive & said, positive & ~said, ~positive & ~said)
        ):  # tp, fp, fn, tn
            counts[:, j, :, x] = (cell & inside).sum(axis=(2, 3))
    return outer, counts


def side_fits(
    ds: Dataset,
    spec: ClassifierSpec,
    predicates: list[str],
    objects: np.ndarray,
    contexts: list[str],
    ns: tuple[int, ...],
    nested: bool = True,
    jobs: int = 1,
    desc: str = "fits",
    known: np.ndarray | None = None,
    outer_fits: bool = True,
) -> SideFits:
    """:class:`SideFits` of ``predicates`` on ``objects``: one task per context; results do
    not depend on ``jobs``. ``known`` [predicate, context, object, (tp, fp, fn, tn)]: the
    nested counts with ``ns[-1]`` observations when they are at hand (the contexts stage's
    held-out table), read instead of fit; without ``outer_fits`` the outer predictions are
    not fit (left 0: :func:`nested_counts`)."""
    spec = fit_spec(spec)
    labels = np.stack([label_vector(ds, p, objects) for p in predicates]).reshape(len(predicates), len(objects))
    cubes = {c: ds.observations[c].cube(objects) for c in contexts}
    tasks = (
        delayed(_context_fits)(
            spec, cubes[c], labels, tuple(ns), nested, None if known is None else known[:, i], outer_fits
        )
        for i, c in enumerate(contexts)
    )
    parts = list(progress(Parallel(n_jobs=jobs, return_as="generator")(tasks), total=len(contexts), desc=desc))
    return SideFits(
        predicates=tuple(predicates),
        contexts=tuple(contexts),
        objects=np.asarray(objects),
        labels=labels,
        ns=tuple(ns),
        outer=np.stack([p[0] for p in parts], axis=1),
        nested=np.stack([p[1] for p in parts], axis=1) if nested else None,
        digest=features_digest(ds, objects, contexts),
    )


def nested_counts(
    ds: Dataset, spec: ClassifierSpec, predicates: list[str], objects: np.ndarray, contexts: list[str], jobs: int = 1
) -> np.ndarray:
    """[predicate, context, object, (tp, fp, fn, tn)]: per held-out object o, the
    leave-one-object-out over ``objects`` - {o} with every observation: a side's nested
    counts at its last n, without its outer fits (evaluation.heldout_counts of each
    predicate, predicates of the same training labels sharing fits)."""
    n_trials = int(ds.observations[contexts[0]].trials.max())  # cube()'s trial axis
    side = side_fits(
        ds, spec, predicates, objects, contexts, (n_trials,), jobs=jobs, desc="held-out weights", outer_fits=False
    )
    return side.nested[:, :, -1]


# Parquet --------------------------------------------------------------------------------
META = "fits.json"


def _long(side: SideFits, name: str) -> tuple[pd.DataFrame, pd.DataFrame | None]:
    p, c, j, o, k = np.indices(side.outer.shape).reshape(5, -1)
    ns = np.array(side.ns)
    keep = k < ns[j]
    outer = pd.DataFrame(
        {
            "objects": name,
            "predicate": np.array(side.predicates)[p[keep]],
            "context": np.array(side.contexts)[c[keep]],
            "n": ns[j[keep]].astype(np.int8),
            "object": side.objects[o[keep]].astype(np.int16),
            "k": k[keep].astype(np.int8),
            "prediction": side.outer.reshape(-1)[keep],
        }
    )
    if side.nested is None:
        return outer, None
    p, c, j, o = np.indices(side.nested.shape[:4]).reshape(4, -1)
    nested = pd.DataFrame(
        {
            "objects": name,
            "predicate": np.array(side.predicates)[p],
            "context": np.array(side.contexts)[c],
            "n": ns[j].astype(np.int8),
            "object": side.objects[o].astype(np.int16),
        }
        | {column: side.nested[..., x].reshape(-1) for x, column in enumerate(COUNTS)}
    )
    return outer, nested


def write(folder: Path, meta: dict, sides: dict[str, SideFits]) -> None:
    """``outer.parquet``, ``nested.parquet`` and ``fits.json`` (``meta`` with each side's
    objects, predicates, ns and feature digest) into ``folder``."""
    outers, nesteds, side_meta = [], [], {}
    for name, side in sides.items():
        outer, nested = _long(side, name)
        outers.append(outer)
        if nested is not None:
            nesteds.append(nested)
        side_meta[name] = {
            "objects": [int(x) for x in side.objects],
            "predicates": list(side.predicates),
            "ns": list(side.ns),
            "nested": side.nested is not None,
            "digest": side.digest,
        }
    write_parquet(pd.concat(outers, ignore_index=True), folder / "outer.parquet")
    write_parquet(pd.concat(nesteds, ignore_index=True), folder / "nested.parquet")
    contexts = list(next(iter(sides.values())).contexts)
    labels = {name: side.labels.tolist() for name, side in sides.items()}
    write_json(meta | {"contexts": contexts, "sides": side_meta, "labels": labels}, folder / META)


def read_meta(folder: Path) -> dict:
    path = Path(folder) / META
    if not path.is_file():
        raise DataError(path, f"no fit set here: run `dvc repro {stage_address('fits', '<name>')}`")
    return json.loads(path.read_text())


def read_side(folder: Path, name: str) -> SideFits:
    """One side of the fit set in ``folder`` back into arrays; a missing row raises DataError."""
    folder = Path(folder)
    meta = read_meta(folder)
    info = meta["sides"].get(name)
    if info is None:
        raise DataError(folder / META, f"no side {name!r} (has {', '.join(meta['sides'])})")
    predicates, contexts, objects, ns = info["predicates"], meta["contexts"], np.array(info["objects"]), info["ns"]
    n_trials = max(ns)
    filters = [("objects", "==", name)]

    def positions(frame: pd.DataFrame) -> tuple[np.ndarray, ...]:
        return (
            pd.Index(predicates).get_indexer(frame["predicate"]),
            pd.Index(contexts).get_indexer(frame["context"]),
            pd.Index(ns).get_indexer(frame["n"].astype(int)),
            pd.Index(objects).get_indexer(frame["object"].astype(int)),
        )

    outer_frame = pd.read_parquet(folder / "outer.parquet", filters=filters)
    shape = (len(predicates), len(contexts), len(ns), len(objects))
    expected = len(predicates) * len(contexts) * len(objects) * sum(ns)
    if len(outer_frame) != expected:
        raise DataError(folder / "outer.parquet", f"side {name!r} has {len(outer_frame)} rows, expected {expected}")
    outer = np.zeros((*shape, n_trials), dtype=np.int8)
    outer[(*positions(outer_frame), outer_frame["k"].to_numpy(int))] = outer_frame["prediction"].to_numpy(np.int8)
    nested = None
    if info["nested"]:
        frame = pd.read_parquet(folder / "nested.parquet", filters=filters)
        if len(frame) != np.prod(shape):
            expected = int(np.prod(shape))
            raise DataError(folder / "nested.parquet", f"side {name!r} has {len(frame)} rows, expected {expected}")
        nested = np.zeros((*shape, 4), dtype=np.int64)
        nested[positions(frame)] = frame[COUNTS].to_numpy(np.int64)
    labels = np.array(meta["labels"][name], dtype=np.int8).reshape(len(predicates), len(objects))
    return SideFits(tuple(predicates), tuple(contexts), objects, labels, tuple(ns), outer, nested, info["digest"])


def spec_dict(spec: ClassifierSpec) -> dict:
    return asdict(fit_spec(spec))
