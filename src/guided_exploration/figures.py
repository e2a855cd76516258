"""Result figures (Figure 8 and its kin): one line per method with its spread band."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .io import atomic_file  # noqa: E402


def lines_with_bands(
    series: dict[str, list[tuple[float, float, float]]], path: str | Path, title: str, xlabel: str, ylabel: str = "Cohen's kappa"
) -> None:
    """``series`` maps a method to (x, mean, spread) points; the band is mean +- spread."""
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for name, points in series.items():
        x, mean, spread = (list(v) for v in zip(*sorted(points)))
        line = ax.plot(x, mean, marker="o", label=name)[0]
        ax.fill_between(x, [m - s for m, s in zip(mean, spread)], [m + s for m, s in zip(mean, spread)], color=line.get_color(), alpha=0.12)
        ax.plot(x, [m - s for m, s in zip(mean, spread)], ls=":", color=line.get_color(), lw=0.8)
        ax.plot(x, [m + s for m, s in zip(mean, spread)], ls=":", color=line.get_color(), lw=0.8)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    with atomic_file(path, "wb") as handle:
        fig.savefig(handle, format="png", dpi=120)
    plt.close(fig)


def panels(
    panels: dict[str, dict[str, list[tuple[float, float, float]]]], path: str | Path, title: str, xlabel: str, ylabel: str = "Cohen's kappa"
) -> None:
    """Side-by-side panels (e.g. one per predicate type), each like :func:`lines_with_bands`."""
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 4.0), sharey=True, squeeze=False)
    for ax, (name, series) in zip(axes[0], panels.items()):
        for method, points in series.items():
            x, mean, spread = (list(v) for v in zip(*sorted(points)))
            line = ax.plot(x, mean, marker="o", ms=3, label=method)[0]
            ax.fill_between(x, [m - s for m, s in zip(mean, spread)], [m + s for m, s in zip(mean, spread)], color=line.get_color(), alpha=0.12)
        ax.set_title(name, fontsize=10)
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel(ylabel)
    axes[0][-1].legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    with atomic_file(path, "wb") as handle:
        fig.savefig(handle, format="png", dpi=120)
    plt.close(fig)


def grouped_bars(values: dict[str, dict[str, float]], path: str | Path, title: str, ylabel: str = "Cohen's kappa") -> None:
    """One group of bars per category (e.g. predicate), one bar per series (e.g. method)."""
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
