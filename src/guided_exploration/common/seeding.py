"""Deterministic per-task random generators from (seed, key): a task's draws depend only
on the run's seed and the task's own key, never on worker count, task order or Python's
hash seed."""

from __future__ import annotations

import hashlib
import json

import numpy as np


def task_rng(seed: int, *key: str | int) -> np.random.Generator:
    """A Generator that depends only on ``seed`` and the task ``key`` (strings and ints,
    e.g. ("lex", 108, "heavy", 3, 17)), never on worker count or task order."""
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    parts = []
    for part in key:
        if isinstance(part, str):
            parts.append(["s", part])
        elif isinstance(part, int | np.integer) and not isinstance(part, bool):
            parts.append(["i", int(part)])
        else:
            raise TypeError(f"task key parts must be str or int, got {part!r}")
    digest = hashlib.sha256(json.dumps(parts).encode()).digest()
    words = np.frombuffer(digest, dtype="<u4").tolist()
    return np.random.default_rng(np.random.SeedSequence([int(seed), *words]))
