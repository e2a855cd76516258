"""Repeated seeded O_E / O_U splits (issue 21, power): the paper's fixed split gives each
test predicate one score over 16 objects; drawing the split again, ``count`` times,
scores each predicate on every split where it is a test predicate (>= min_examples
positive and negative labels on that split's O_U) and averages its effect over them.

A budget protocol's ``splits: {count, seed}`` selects this (absent: the dataset's fixed
split). Each split keeps the fixed split's sizes; its objects come from a Generator of
(seed, "split", index) only, so a split does not depend on the count, the worker
processes or the order the splits are run in. The known and test predicates of a split
are those of the dataset with its objects' ``split`` column redrawn
(:attr:`Dataset.predicates`)."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from guided_exploration.common.errors import DataError
from guided_exploration.common.seeding import task_rng
from guided_exploration.datasets import EXPLORED, UNEXPLORED, Dataset

SPLIT = "split"  # the column every per-split table carries


@dataclass(frozen=True)
class Split:
    index: int
    explored: np.ndarray
    unexplored: np.ndarray
    # The seed of the split's own draws (surrogate, policies): the run's seed would give
    # every split the same random estimator and the same walks.
    seed: int


def check(config, where: str) -> None:
    """``splits``: absent/null, or {count: integer >= 1, seed: integer >= 0}."""
    if config is None:
        return
    if not isinstance(config, dict) or set(config) - {"count", "seed"}:
        raise DataError(
            "params.yaml", f"{where}.splits must be {{count: <int >= 1>, seed: <int >= 0>}}, got {config!r}"
        )
    for key, low in (("count", 1), ("seed", 0)):
        value = config.get(key, 0 if key == "seed" else None)
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            raise DataError("params.yaml", f"{where}.splits.{key} must be an integer >= {low}, got {value!r}")


def draw(objects, n_explored: int, count: int, seed: int) -> list[Split]:
    """``count`` splits of ``objects``: each a seeded permutation, its first ``n_explored``
    objects O_E, the rest O_U (both sorted)."""
    objects = np.sort(np.asarray(objects))
    if not 0 < n_explored < len(objects):
        raise ValueError(f"n_explored must be between 1 and {len(objects) - 1}, got {n_explored}")
    out = []
    for i in range(count):
        rng = task_rng(seed, SPLIT, i)
        order = rng.permutation(objects)
        out.append(Split(i, np.sort(order[:n_explored]), np.sort(order[n_explored:]), int(rng.integers(2**31 - 1))))
    return out


def of_dataset(ds: Dataset, config: dict) -> list[Split]:
    """The splits ``config`` ({count, seed}) draws over ``ds``'s objects, with O_E the size
    of the dataset's fixed O_E."""
    split = ds.objects["split"]
    return draw(ds.objects["object"], int((split == EXPLORED).sum()), int(config["count"]), int(config.get("seed", 0)))


def apply(ds: Dataset, split: Split) -> Dataset:
    """``ds`` with its objects' split column set to ``split``: its known and test predicates
    (:attr:`Dataset.predicates`) are that split's."""
    objects = ds.objects.copy()
    objects["split"] = np.where(
        objects["object"].isin(split.explored),
        EXPLORED,
        np.where(objects["object"].isin(split.unexplored), UNEXPLORED, None),
    )
    return replace(ds, objects=objects)


def tagged(tables: dict[str, pd.DataFrame], index: int) -> dict[str, pd.DataFrame]:
    """Each table with the ``split`` column first."""
    return {name: table.assign(**{SPLIT: np.int16(index)})[[SPLIT, *table.columns]] for name, table in tables.items()}


def part(tables: dict[str, pd.DataFrame], index: int) -> dict[str, pd.DataFrame]:
    """Each table's rows of split ``index``, without the ``split`` column."""
    return {
        name: table[table[SPLIT] == index].drop(columns=SPLIT).reset_index(drop=True) for name, table in tables.items()
    }


def concat(parts: list[dict[str, pd.DataFrame]]) -> dict[str, pd.DataFrame]:
    """The per-split tables of :func:`tagged`, one table per name."""
    return {name: pd.concat([p[name] for p in parts], ignore_index=True) for name in parts[0]}


def averaged(per_predicate: pd.DataFrame, keys: list[str]) -> pd.DataFrame:
    """One row per ``keys`` (estimator, budget, predicate): the per-split means averaged
    over the splits where the predicate was scored (a test predicate), the std columns
    too (the mean per-split spread over repetitions), with ``splits``, how many."""
    numbers = [c for c in per_predicate.columns if c not in {*keys, SPLIT, "repetitions"}]
    grouped = per_predicate.groupby(keys, observed=True, sort=False)
    table = grouped[numbers].mean()
    table["repetitions"] = grouped["repetitions"].max()
    table["splits"] = grouped[SPLIT].nunique()
    return table.reset_index()
