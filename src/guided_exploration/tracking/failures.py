"""How a failing store is told (tracking.store): one :class:`TrackingWarning` line naming
sqlite's own cause, the store's loggers silenced meanwhile (no traceback), and MLflow's
migration logs kept out of the stage's output."""

from __future__ import annotations

import contextlib
import logging
import sqlite3
import warnings
from collections.abc import Iterator


class TrackingWarning(UserWarning):
    """The run could not be (fully) tracked; the stage's outputs are unaffected."""


def _one_line(exc: BaseException) -> str:
    """The cause of a store failure in one line: the error at the bottom of the chain
    (MLflow wraps SQLAlchemy, which wraps sqlite3: 'attempt to write a readonly
    database', 'database is locked', 'file is not a database'), not a wrapper's advice."""
    chain = [exc]
    while (inner := chain[-1].__cause__ or chain[-1].__context__) is not None and inner not in chain:
        chain.append(inner)
    root = next((e for e in reversed(chain) if isinstance(e, (sqlite3.Error, OSError))), chain[-1])
    text = str(root).strip().splitlines()
    return f"{type(root).__name__}: {text[0][:300] if text else ''}"


# Loggers that print a failing store's traceback (MLflow's session wrapper logs every
# SQLAlchemy error with its stack): the failure is told once, by the TrackingWarning.
_STORE_LOGGERS = ("sqlalchemy", "alembic", "mlflow.store")


@contextlib.contextmanager
def _store_logs_silenced() -> Iterator[None]:
    loggers = [logging.getLogger(name) for name in _STORE_LOGGERS]
    levels = [named.level for named in loggers]
    for named in loggers:
        named.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        for named, level in zip(loggers, levels):
            named.setLevel(level)


def _warn(message: str) -> None:
    # One line on stderr: no source line to show (the cause is the store, not the code).
    warnings.warn_explicit(f"MLflow tracking: {message}", TrackingWarning, "guided_exploration/tracking/store.py", 0)


def _quiet_store_logs() -> None:
    # The store's first use logs its schema migrations at INFO; stage logs stay readable.
    for name in ("alembic", "mlflow"):
        logging.getLogger(name).setLevel(logging.WARNING)
