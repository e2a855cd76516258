"""Result figures (Figure 8 and its kin): one line per method with its spread band."""

from __future__ import annotations

from pathlib import Path


from .io import atomic_file
from .plotting import pyplot


BANDS = {
    "ci": "band: 95% bootstrap interval of the mean over predicates",
    "spread": "dotted: the authors' error bar (per-predicate std over repetitions, averaged), clipped to the metric's range",
}


def _band(ax, x, low, high, color, bands: str) -> None:
    ax.fill_between(x, low, high, color=color, alpha=0.12)
    if bands == "spread":
        ax.plot(x, low, ls=":", color=color, lw=0.8)
        ax.plot(x, high, ls=":", color=color, lw=0.8)


def band_limits(mean: float, low: float, high: float, limits: tuple[float, float] = (-1.0, 1.0)) -> tuple[float, float]:
    """A band's ends kept inside the metric's range ``limits``."""
    return max(limits[0], min(low, limits[1])), min(limits[1], max(high, limits[0]))


def band_series(
    rows, method: str, x: str, metric: str = "kappa", bands: str = "ci", limits: tuple[float, float] = (-1.0, 1.0)
) -> dict[str, list[tuple[float, float, float, float]]]:
    """(x, mean, low, high) points per method from a metrics series (columns ``method``,
    ``x``, ``metric``, ``ci_low``/``ci_high`` and ``<metric>_spread``): ``ci`` bands are
    the 95% interval of the mean over predicates, ``spread`` bands the authors' error bar
    (mean +- the per-predicate std, averaged); either is kept inside ``limits``."""
    if bands not in BANDS:
        raise ValueError(f"bands must be one of {sorted(BANDS)}, got {bands!r}")
    out = {}
    for name, group in rows.groupby(method, sort=False):
        points = []
        for _, row in group.sort_values(x).iterrows():
            mean = float(row[metric])
            if bands == "ci":
                low, high = float(row["ci_low"]), float(row["ci_high"])
            else:
                spread = float(row[f"{metric}_spread"])
                low, high = mean - spread, mean + spread
            points.append((float(row[x]), mean, *band_limits(mean, low, high, limits)))
        out[str(name)] = points
    return out


def lines_with_bands(
    series: dict[str, list[tuple[float, float, float, float]]], path: str | Path, title: str, xlabel: str,
    ylabel: str = "Cohen's kappa", bands: str = "ci",
) -> None:
    """``series`` maps a method to (x, mean, low, high) points: a line through the means
    and a band from low to high, drawn as given (:func:`band_series` and
    :func:`band_limits` already keep it inside the metric's range); ``bands`` says what
    the band is (``ci`` or ``spread``, :data:`BANDS`) in the caption."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.7))
    for name, points in series.items():
        x, mean, low, high = (list(v) for v in zip(*sorted(points)))
        line = ax.plot(x, mean, marker="o", label=name, ls="--" if name.endswith("_upper") else "-")[0]
        _band(ax, x, low, high, line.get_color(), bands)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(f"{title}\n{BANDS[bands]}", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    with atomic_file(path, "wb") as handle:
        fig.savefig(handle, format="png", dpi=120)
    plt.close(fig)


def panels(
    panels: dict[str, dict[str, list[tuple[float, float, float, float]]]], path: str | Path, title: str, xlabel: str,
    ylabel: str = "Cohen's kappa", bands: str = "ci",
) -> None:
    """Side-by-side panels (e.g. one per predicate type), each like :func:`lines_with_bands`
    (bands drawn as given, already kept inside the metric's range)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 4.2), sharey=True, squeeze=False)
    for ax, (name, series) in zip(axes[0], panels.items()):
        for method, points in series.items():
            x, mean, low, high = (list(v) for v in zip(*sorted(points)))
            line = ax.plot(x, mean, marker="o", ms=3, label=method, ls="--" if method.endswith("_upper") else "-")[0]
            _band(ax, x, low, high, line.get_color(), bands)
        ax.set_title(name, fontsize=10)
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel(ylabel)
    axes[0][-1].legend(fontsize=8)
    fig.suptitle(f"{title}\n{BANDS[bands]}", fontsize=9)
    fig.tight_layout()
    with atomic_file(path, "wb") as handle:
        fig.savefig(handle, format="png", dpi=120)
    plt.close(fig)


def grouped_bars(values: dict[str, dict[str, float]], path: str | Path, title: str, ylabel: str = "Cohen's kappa") -> None:
    """One group of bars per category (e.g. predicate), one bar per series (e.g. method)."""
    plt = pyplot()
    series = list(values)
    categories = list(dict.fromkeys(c for v in values.values() for c in v))
    width = 0.8 / max(len(series), 1)
    fig, ax = plt.subplots(figsize=(max(6.0, 0.9 * len(categories) + 2), 4.0))
    for i, name in enumerate(series):
        xs = [j + (i - (len(series) - 1) / 2) * width for j in range(len(categories))]
        ax.bar(xs, [values[name].get(c, float("nan")) for c in categories], width, label=name)
    ax.set_xticks(range(len(categories)), categories, rotation=30, ha="right")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    with atomic_file(path, "wb") as handle:
        fig.savefig(handle, format="png", dpi=120)
    plt.close(fig)
