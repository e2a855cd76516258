"""Figure 1: 2-D MDS projections of the predicates from a matrix of distances between
them (1a: word embeddings, distance 1 - poscos; 1b: sensorimotor)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from guided_exploration.common.plotting import pyplot, save

# Decimals kept of the MDS coordinates (:func:`mds`).
DIGITS = 9


def mds(distances: pd.DataFrame, seed: int, n_init: int = 4) -> pd.DataFrame:
    """Metric MDS of a square symmetric distance frame into 2-D: columns x, y indexed by
    its labels. Rows and columns with a missing distance are left out.

    The coordinates are rounded to :data:`DIGITS` decimals, far below a pixel: scikit-learn's
    SMACOF multiplies through BLAS, whose kernel the CPU picks, and moves them by about
    1e-15 from one machine to the next, which is enough to change the anti-aliased pixels
    of the figure's title (docs/embeddings.md)."""
    from sklearn.manifold import MDS

    distances = distances.dropna(how="all").dropna(axis=1, how="all")
    labels = [p for p in distances.index if p in distances.columns]
    d = distances.loc[labels, labels].to_numpy(dtype=float)
    if len(labels) < 3 or not np.nan_to_num(d).any():
        # MDS needs at least three points apart (all at distance 0, e.g. a small dataset's
        # weights all clipped to 0, coincide); two sit apart at their distance.
        xy = np.zeros((len(labels), 2))
        if len(labels) == 2:
            xy[1, 0] = d[0, 1]
    else:
        d = (d + d.T) / 2.0
        np.fill_diagonal(d, 0.0)
        xy = MDS(n_components=2, metric="precomputed", init="random", n_init=n_init, random_state=seed).fit_transform(d)
    return pd.DataFrame(np.round(xy, DIGITS), index=pd.Index(labels, name="predicate"), columns=["x", "y"])


def plot(coords: pd.DataFrame, path: str | Path, title: str, groups: dict[str, str] | None = None) -> None:
    """The labelled projection as a PNG; ``groups`` (predicate -> type) colours the points."""
    plt = pyplot()
    size = 6.0 if len(coords) <= 20 else 11.0
    fig, ax = plt.subplots(figsize=(size, size))
    groups = groups or {}
    kinds = sorted({groups[p] for p in coords.index if groups.get(p)})
    colours = dict(zip(kinds, plt.get_cmap("tab10").colors))
    for kind in [*kinds, None]:
        members = [p for p in coords.index if groups.get(p) == kind]
        if members:
            points = coords.loc[members]
            ax.scatter(points["x"], points["y"], s=18, color=colours.get(kind, "0.4"), label=kind)
    for predicate, row in coords.iterrows():
        ax.annotate(predicate, (row["x"], row["y"]), xytext=(3, 3), textcoords="offset points", fontsize=8)
    if kinds:
        ax.legend(loc="best", fontsize=8)
    ax.set_title(title, fontsize=10)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_aspect("equal", adjustable="datalim")
    fig.tight_layout()
    save(fig, path)
