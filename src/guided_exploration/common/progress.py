"""Progress bars for long work: tqdm on a terminal, silent otherwise (logs, CI)."""

from __future__ import annotations

import sys

from tqdm.auto import tqdm


def progress(iterable, **kwargs):
    return tqdm(iterable, disable=not sys.stderr.isatty(), **kwargs)
