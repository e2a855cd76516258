"""Fit sets: the classifier fits of one (dataset, classifier) on the dataset's fixed split,
made once by stage fits@<name> (params ``fits.<name>``: ``dataset``, ``classifier``,
``predicates``, ``profiles``) and read by the budget protocols that name the folder in
their ``fits`` key and by the classifier study (docs/speed.md, "Shared classifier fits").

Sides: ``explored``, every known predicate on O_E with all observations (the contexts
stage's weights, the study's selection: nested counts too); ``unexplored``, the test
predicates on O_U with n = 1..N observations (the evaluator's tables, the oracle's and
oracle_upper's weights, the study's ceiling).

A reader takes a side only when it is what it would fit itself: the same dataset, fit
spec (classifiers.ClassifierSpec without its combination), objects, contexts, labels,
observations (their digest) and a superset of its predicates; otherwise it says why and
fits its own (so ``dvc exp run -S protocol.exp2.classifier.C=2`` gives exp2's own C = 2
fits, never the shared C = 1 table)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from guided_exploration.common.errors import DataError
from guided_exploration.common.profiles import with_profile
from guided_exploration.datasets import Dataset
from guided_exploration.method import fits
from guided_exploration.method.classifiers import ClassifierSpec
from guided_exploration.method.reliability import label_vector
from guided_exploration.protocols.base import PROCESSED
from guided_exploration.protocols.budget.setup import Setup

EXPLORED_SIDE, UNEXPLORED_SIDE = "explored", "unexplored"
FITS = PROCESSED / "fits"
KEYS = {"dataset", "classifier", "predicates", "explored_nested", "profiles"}


def fit_set_config(name: str, params: dict) -> dict:
    """``fits.<name>`` with the selected ``profile``'s overrides applied."""
    table = params.get("fits") or {}
    if name not in table:
        raise DataError("params.yaml", f"no fit set fits.{name}; configured: {', '.join(sorted(table)) or 'none'}")
    config = dict(table[name])
    unknown = sorted(set(config) - KEYS)
    if unknown:
        raise DataError("params.yaml", f"fits.{name}.{unknown[0]}: unknown key; known: {', '.join(sorted(KEYS))}")
    return with_profile(config, params.get("profile"))


def compute(name: str, params: dict, ds: Dataset, jobs: int = 1) -> tuple[dict, dict[str, fits.SideFits]]:
    """The fit set ``name`` on ``ds``: (its fits.json header, its sides)."""
    config = fit_set_config(name, params)
    if config.get("dataset") != ds.name:
        raise DataError("params.yaml", f"fits.{name}.dataset is {config.get('dataset')!r}, not {ds.name!r}")
    spec = fits.fit_spec(ClassifierSpec.from_params(config.get("classifier") or {}, where=f"fits.{name}.classifier"))
    setup = Setup.of(ds, config.get("predicates"), where=f"fits.{name}")
    contexts = list(setup.context_behavior.index)
    n_trials = next(iter(setup.cubes().values())).shape[1]
    sides = {
        EXPLORED_SIDE: fits.side_fits(
            ds,
            spec,
            setup.known,
            setup.explored,
            contexts,
            (n_trials,),
            bool(config.get("explored_nested", True)),
            jobs,
            f"fits@{name}: O_E, known predicates",
        ),
        UNEXPLORED_SIDE: fits.side_fits(
            ds,
            spec,
            setup.test,
            setup.unexplored,
            contexts,
            tuple(range(1, n_trials + 1)),
            True,
            jobs,
            f"fits@{name}: O_U, test predicates",
        ),
    }
    return {"name": name, "dataset": ds.name, "classifier": fits.spec_dict(spec)}, sides


def side_for(
    folder: Path,
    ds: Dataset,
    spec: ClassifierSpec,
    side: str,
    objects: np.ndarray,
    predicates: list[str],
    contexts: list[str],
    ns: tuple[int, ...],
    nested: bool,
) -> tuple[fits.SideFits | None, str]:
    """The fit set's ``side`` restricted to ``predicates`` when it is exactly what the
    reader would fit (else None), and why not."""
    if not (Path(folder) / fits.META).is_file():
        return None, f"{folder} holds no fit set"
    meta = fits.read_meta(folder)
    info = meta["sides"].get(side)
    mine = fits.spec_dict(spec)
    checks = (
        (meta["dataset"] == ds.name, f"it is fit on {meta['dataset']}, not {ds.name}"),
        (meta["classifier"] == mine, f"its classifier {meta['classifier']} is not {mine}"),
        (info is not None, f"it has no {side} side"),
        (meta["contexts"] == list(contexts), "its contexts differ"),
        (info is not None and info["objects"] == [int(x) for x in objects], f"its {side} objects differ"),
        (info is not None and set(predicates) <= set(info["predicates"]), f"it lacks some {side} predicates"),
        (info is not None and all(n in info["ns"] for n in ns), f"it lacks n in {list(ns)}"),
        (info is not None and (info["nested"] or not nested), f"its {side} side has no nested counts"),
    )
    for ok, why in checks:
        if not ok:
            return None, why
    if info["digest"] != fits.features_digest(ds, objects, contexts):
        return None, f"its {side} observations differ from {ds.name}'s"
    table = fits.read_side(folder, side)
    labels = np.stack([label_vector(ds, p, objects) for p in predicates]) if predicates else None
    rows = [table.index(p) for p in predicates]
    if labels is not None and not np.array_equal(table.labels[rows], labels):
        return None, f"its {side} labels differ from {ds.name}'s"
    at = [table.ns.index(n) for n in ns]
    return (
        replace(
            table,
            predicates=tuple(predicates),
            labels=table.labels[rows],
            ns=tuple(ns),
            outer=table.outer[rows][:, :, at],
            nested=None if table.nested is None else table.nested[rows][:, :, at],
        ),
        "",
    )


def for_setup(
    folder: Path | None, setup: Setup, spec: ClassifierSpec, who: str, explored: bool = True
) -> dict[str, fits.SideFits] | None:
    """The sides a budget protocol's stage reads from its fit set (``explored``: the known
    predicates on O_E too), or None (with a line saying why) when it fits its own."""
    if folder is None:
        return None
    contexts = list(setup.context_behavior.index)
    n_trials = next(iter(setup.cubes().values())).shape[1]
    needs = {UNEXPLORED_SIDE: (setup.unexplored, setup.test, tuple(range(1, n_trials + 1)), True)}
    if explored:
        needs[EXPLORED_SIDE] = (setup.explored, setup.known, (n_trials,), False)
    out = {}
    for side, (objects, predicates, ns, nested) in needs.items():
        table, why = side_for(folder, setup.ds, spec, side, objects, predicates, contexts, ns, nested)
        if table is None:
            print(f"{who}: fitting its own classifiers, not reading {folder}: {why}")
            return None
        out[side] = table
    return out
