"""The one error type for bad input: it names the file, the row and the problem."""

from __future__ import annotations

from pathlib import Path


class DataError(Exception):
    """Bad input data: ``file``, optional 1-based ``row`` and the ``problem``."""

    def __init__(self, file: str | Path, problem: str, row: int | None = None):
        self.file = str(file)
        self.row = row
        self.problem = problem
        super().__init__(str(self))

    def __str__(self) -> str:
        where = self.file if self.row is None else f"{self.file}, row {self.row}"
        return f"{where}: {self.problem}"
