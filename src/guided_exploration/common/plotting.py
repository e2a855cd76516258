"""matplotlib, imported on first use with the Agg backend (no display), so that stages
which draw nothing do not pay for importing it; and the one way a figure is saved (a PNG
written atomically, then closed)."""

from __future__ import annotations

from pathlib import Path

from guided_exploration.common.io import atomic_file

# What a figure's bars show (``protocol.<name>.bands``).
BANDS = {
    "ci": "bars: 95% bootstrap interval of the mean over predicates",
    "spread": (
        "bars: the authors' error bar (per-predicate std over repetitions, averaged), clipped to the metric's range"
    ),
}


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig, path: str | Path, tight: bool = False, dpi: int = 120) -> None:
    """``fig`` as a PNG at ``path`` (``tight``: the bounding box of what is drawn), written
    atomically, and closed."""
    with atomic_file(path, "wb") as handle:
        fig.savefig(handle, format="png", dpi=dpi, **({"bbox_inches": "tight"} if tight else {}))
    pyplot().close(fig)
