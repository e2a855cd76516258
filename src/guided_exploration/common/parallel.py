"""How many worker processes a stage uses (results never depend on it), and how they keep
the memory they free."""

from __future__ import annotations

import ctypes
import os

# glibc's malloc hands a block of 128 KiB or more back to the system when it is freed and
# maps it again, zeroed page by page, on the next request; the walks of a policy task
# allocate and free about 35 MB of arrays per call (method/policies._walks), thousands of
# times. Kept instead (blocks up to 32 MiB from the heap, its free top returned past
# 1 GiB), the exp2 policies of 8 predicates took 21.0 s instead of 24.7 s (system time
# 1.6 s instead of 7.0 s). But a process then holds up to 1 GiB it no longer uses: the
# full exp2 protocol of make bench peaked at 4482 MiB (parent and 2 workers) against
# 3349 MiB before. Past 64 MiB the free top is returned: the same protocol's policies took
# 138.7 s against 142.9 s with 1 GiB, one after the other, at the same 3558 MiB peak.
# Other C libraries ignore it.
MALLOC = {"MALLOC_MMAP_THRESHOLD_": (-3, 32 << 20), "MALLOC_TRIM_THRESHOLD_": (-1, 64 << 20)}  # (glibc's M_*, value)


def n_jobs(configured: int | None = None) -> int:
    """Worker processes: GUIDED_EXPLORATION_JOBS, else ``configured`` (a protocol's
    ``jobs``), else every core. Results do not depend on it."""
    return int(os.environ.get("GUIDED_EXPLORATION_JOBS") or configured or os.cpu_count() or 1)


def keep_freed_memory() -> None:
    """:data:`MALLOC` for this process (glibc's mallopt) and, through the environment,
    for the processes it starts (the workers); a setting already in the environment is
    left as it is. Changes no result, only how often memory is mapped again."""
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):  # not glibc
        mallopt = None
    for name, (number, value) in MALLOC.items():
        if name in os.environ:
            continue
        os.environ[name] = str(value)
        if mallopt is not None:
            mallopt(number, value)
