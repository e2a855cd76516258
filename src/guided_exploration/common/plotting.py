"""matplotlib, imported on first use with the Agg backend (no display), so that stages
which draw nothing do not pay for importing it."""

from __future__ import annotations

# What a figure's bars show (``protocol.<name>.bands``).
BANDS = {
    "ci": "bars: 95% bootstrap interval of the mean over predicates",
    "spread": "bars: the authors' error bar (per-predicate std over repetitions, averaged), clipped to the metric's range",
}


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
