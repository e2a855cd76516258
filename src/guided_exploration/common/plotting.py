"""matplotlib, imported on first use with the Agg backend (no display), so that stages
which draw nothing do not pay for importing it."""

from __future__ import annotations


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
