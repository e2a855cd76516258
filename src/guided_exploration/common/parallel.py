"""How many worker processes a stage uses (results never depend on it)."""

from __future__ import annotations

import os


def n_jobs(configured: int | None = None) -> int:
    """Worker processes: GUIDED_EXPLORATION_JOBS, else ``configured`` (a protocol's
    ``jobs``), else every core. Results do not depend on it."""
    return int(os.environ.get("GUIDED_EXPLORATION_JOBS") or configured or os.cpu_count() or 1)
