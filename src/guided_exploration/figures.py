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
