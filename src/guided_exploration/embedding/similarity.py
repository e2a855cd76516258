"""Lexical similarity between predicates: poscos (Eq. 2) and the neighbours P_q of Eq. 3.

On disk (``data/processed/embedding/<dataset>/similarity.parquet``) the square frame is
one row per predicate: a ``predicate`` column, then one column per predicate, in the
same order; :func:`read_similarity` gives the frame back. ``behavior_similarity.parquet``
(datasets that describe their behaviors) is one row per predicate too: a ``predicate``
column, then one column per behavior, the cosine between the word and the behavior's
description (:func:`description_cosines`), NaN for a word with no vector."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from guided_exploration.common.errors import DataError
from guided_exploration.common.floats import matmul

if TYPE_CHECKING:
    from gensim.models import KeyedVectors


TIES = ("exact", "isclose")
# The embed stage's predicate x behavior table: cos(v_p, v_desc(b)) (estimator ``text``).
BEHAVIOR_SIMILARITY = "behavior_similarity.parquet"


def top_k_neighbours(
    similarity: pd.DataFrame, query: str, candidates: list[str], k: int, ties: str = "exact"
) -> pd.Series:
    """P_q: the ``k`` candidates most similar to ``query`` (Eq. 3), neighbour -> poscos,
    sorted by decreasing poscos (then by name).

    ``similarity`` is a square poscos frame over predicates, NaN for a word with no
    vector. Every candidate tied with the k-th value is kept, so the result can hold
    more than ``k`` (the paper: "allowing more than k in the event of a tie"). The
    query is never its own neighbour; a candidate with no vector (or absent from the
    frame) is never a neighbour; a query with no vector has none (empty Series).

    ``ties="isclose"`` compares as the authors' code did (leave_one_out_predicate_exp.py,
    ``max_sims``/``top_k_sims``): take every candidate np.isclose to the largest value,
    then to the next largest, until there are at least ``k``."""
    if k < 1:
        raise ValueError(f"k must be >= 1, got {k}")
    if ties not in TIES:
        raise ValueError(f"ties must be one of {', '.join(TIES)}, got {ties!r}")
    if query not in similarity.index:
        return pd.Series(dtype=float, name=query)
    others = [c for c in dict.fromkeys(candidates) if c != query]
    row = similarity.loc[query].reindex(others).dropna()
    if row.empty:
        return row.astype(float).rename(query)
    order = sorted(row.index, key=lambda name: (-row[name], name))
    row = row[order].astype(float)
    if ties == "exact":
        return row[row >= row.iloc[min(k, len(row)) - 1]].rename(query)
    taken = np.zeros(len(row), dtype=bool)
    values = row.to_numpy()
    while taken.sum() < min(k, len(row)):
        top = values[~taken].max()
        taken |= ~taken & np.isclose(values, top)
    return row[taken].rename(query)


def poscos_matrix(kv: KeyedVectors, predicates: Sequence[str]) -> pd.DataFrame:
    """Eq. 2: poscos(p,q) = (1 + cos(v_p, v_q)) / 2 for every pair of ``predicates``
    (index = columns = predicates); NaN rows and columns for a predicate with no vector
    in ``kv`` (or a zero one). The cosines are the same floats on every machine
    (common.floats)."""
    predicates = list(dict.fromkeys(predicates))
    out = pd.DataFrame(np.nan, index=pd.Index(predicates, name="predicate"), columns=predicates)
    have = [p for p in predicates if p in kv]
    if have:
        vectors = np.asarray(kv[have], dtype=np.float64)
        norms = np.linalg.norm(vectors, axis=1)
        usable = np.isfinite(norms) & (norms > 0)
        have = [p for p, ok in zip(have, usable) if ok]
        unit = vectors[usable] / norms[usable, None]
        poscos = (1.0 + np.clip(matmul(unit, unit.T), -1.0, 1.0)) / 2.0
        np.fill_diagonal(poscos, 1.0)
        out.loc[have, have] = poscos
    return out


def similarity_table(similarity: pd.DataFrame) -> pd.DataFrame:
    """The square frame as stored: a ``predicate`` column first, then the columns."""
    return similarity.rename_axis("predicate").reset_index()


def read_similarity(path: str | Path) -> pd.DataFrame:
    """The square poscos frame stored by the embed stage."""
    try:
        table = pd.read_parquet(path)
    except (OSError, ValueError) as exc:
        raise DataError(path, f"cannot read the similarity matrix: run the embed stage ({exc})") from exc
    if "predicate" not in table.columns or list(table["predicate"]) != [c for c in table.columns if c != "predicate"]:
        raise DataError(path, "not a square similarity matrix (a predicate column, then one column per predicate)")
    return table.set_index("predicate")


def nearest_same_type(similarity: pd.DataFrame, types: dict[str, str]) -> float:
    """The fraction of typed predicates whose nearest neighbour among the other typed
    predicates has the same type; tied neighbours share the credit, and a predicate
    with no vector scores 0."""
    typed = [p for p in similarity.index if types.get(p)]
    if not typed:
        return float("nan")
    scores = []
    for p in typed:
        nearest = top_k_neighbours(similarity, p, typed, 1)
        scores.append(np.mean([types[n] == types[p] for n in nearest.index]) if len(nearest) else 0.0)
    return float(np.mean(scores))


def description_cosines(
    kv: KeyedVectors, predicates: Sequence[str], descriptions: dict[str, np.ndarray | None]
) -> pd.DataFrame:
    """predicate x behavior: cos(v_p, v_desc(b)), the raw cosine in [-1, 1] (the
    estimator decides how to read it); NaN for a predicate with no vector in ``kv`` and
    for a description with no vector (None)."""
    predicates = list(dict.fromkeys(predicates))
    behaviors = list(descriptions)
    out = pd.DataFrame(np.nan, index=pd.Index(predicates, name="predicate"), columns=behaviors)
    have = [p for p in predicates if p in kv]
    described = [b for b in behaviors if descriptions[b] is not None]
    if have and described:
        words = np.asarray(kv[have], dtype=np.float64)
        texts = np.vstack([np.asarray(descriptions[b], dtype=np.float64) for b in described])
        w_norm, t_norm = np.linalg.norm(words, axis=1), np.linalg.norm(texts, axis=1)
        usable = np.isfinite(w_norm) & (w_norm > 0)
        fine = np.isfinite(t_norm) & (t_norm > 0)
        cos = np.clip(matmul(words[usable] / w_norm[usable, None], (texts[fine] / t_norm[fine, None]).T), -1.0, 1.0)
        out.loc[[p for p, ok in zip(have, usable) if ok], [b for b, ok in zip(described, fine) if ok]] = cos
    return out


def read_behavior_similarity(path: str | Path) -> pd.DataFrame:
    """The predicate x behavior frame stored by the embed stage."""
    try:
        table = pd.read_parquet(path)
    except (OSError, ValueError) as exc:
        raise DataError(path, f"cannot read the behavior-description similarity: run the embed stage ({exc})") from exc
    if "predicate" not in table.columns:
        raise DataError(path, "not a behavior similarity table (a predicate column, then one column per behavior)")
    return table.set_index("predicate")
