"""The behavior state graph the exploration policies walk: the behaviors with their times
t(b), the preconditions as transitions between states, the initial state and the cap on
uses of one behavior; and the codes of multisets of behavior uses (a policy's counts)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

# A behavior fits when t(b) <= remaining + TOLERANCE: the remaining time is a running
# difference of floats, and a budget spent exactly must not be refused by rounding.
TOLERANCE = 1e-9


@dataclass(frozen=True)
class BehaviorGraph:
    """Behaviors with their times t(b), the precondition graph as edges
    (behavior, from_state, to_state), the initial state and the per-behavior cap."""

    behaviors: tuple[str, ...]
    seconds: tuple[float, ...]
    edges: tuple[tuple[str, str, str], ...]
    initial_state: str
    max_uses: int
    states: tuple[str, ...] = field(init=False)
    _next: np.ndarray = field(init=False, repr=False, compare=False)
    _available: np.ndarray = field(init=False, repr=False, compare=False)
    _seconds: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        if not self.behaviors or len(set(self.behaviors)) != len(self.behaviors):
            raise ValueError(f"behaviors must be distinct and not empty, got {list(self.behaviors)}")
        seconds = np.asarray(self.seconds, dtype=float)
        if seconds.shape != (len(self.behaviors),) or not (np.isfinite(seconds) & (seconds > 0)).all():
            raise ValueError(f"each behavior needs one time in seconds > 0, got {list(self.seconds)}")
        if isinstance(self.max_uses, bool) or not isinstance(self.max_uses, (int, np.integer)) or self.max_uses < 1:
            raise ValueError(f"max_uses must be an integer >= 1, got {self.max_uses!r}")
        column = {b: i for i, b in enumerate(self.behaviors)}
        for behavior, _, _ in self.edges:
            if behavior not in column:
                raise ValueError(f"a transition names unknown behavior '{behavior}'")
        states = tuple(sorted({s for _, start, end in self.edges for s in (start, end)}))
        if self.initial_state not in states:
            raise ValueError(f"unknown initial state '{self.initial_state}'; states: {', '.join(states)}")
        without = set(self.behaviors) - {b for b, _, _ in self.edges}
        if without:
            raise ValueError(f"behaviors {sorted(without)} have no transition")
        row = {s: i for i, s in enumerate(states)}
        next_state = np.full((len(states), len(self.behaviors)), -1, dtype=np.intp)
        for behavior, start, end in self.edges:
            if next_state[row[start], column[behavior]] >= 0:
                raise ValueError(f"behavior '{behavior}' has two transitions from state '{start}'")
            next_state[row[start], column[behavior]] = row[end]
        object.__setattr__(self, "states", states)
        object.__setattr__(self, "_next", next_state)
        object.__setattr__(self, "_available", next_state >= 0)
        object.__setattr__(self, "_seconds", seconds)

    @classmethod
    def from_tables(
        cls, behaviors: pd.DataFrame, transitions: pd.DataFrame, initial_state: str, max_uses: int
    ) -> BehaviorGraph:
        """From the dataset's ``behaviors`` [behavior, seconds] and ``transitions``
        [behavior, from_state, to_state] tables."""
        edges = transitions[["behavior", "from_state", "to_state"]].itertuples(index=False, name=None)
        return cls(
            tuple(behaviors["behavior"]),
            tuple(float(s) for s in behaviors["seconds"]),
            tuple(edges),
            initial_state,
            int(max_uses),
        )

    def unreachable(self) -> list[str]:
        """The behaviors no walk can take: available in no state reachable from the
        initial state (budgets and the use cap aside)."""
        reached, frontier = set(), [self.states.index(self.initial_state)]
        while frontier:
            state = frontier.pop()
            if state not in reached:
                reached.add(state)
                frontier += [int(s) for s in self._next[state] if s >= 0]
        available = self._available[sorted(reached)].any(axis=0)
        return [b for b, ok in zip(self.behaviors, available) if not ok]

    def value_array(self, values) -> np.ndarray:
        """``values`` as a float array in the order of :attr:`behaviors`: a Series (or a
        DataFrame, one row per policy) or a mapping is aligned by behavior name, an
        array taken as is."""
        if isinstance(values, Mapping):
            values = pd.Series(values, dtype=float)
        if isinstance(values, pd.Series | pd.DataFrame):
            labels = values.index if isinstance(values, pd.Series) else values.columns
            position = labels.get_indexer(self.behaviors)
            if (position < 0).any():
                raise ValueError(f"no value for behaviors {[b for b, i in zip(self.behaviors, position) if i < 0]}")
            values = values.to_numpy()[..., position]
        array = np.asarray(values, dtype=float)
        if array.ndim not in (1, 2) or array.shape[-1] != len(self.behaviors):
            raise ValueError(f"values must have one entry per behavior ({len(self.behaviors)}), got {array.shape}")
        if not (np.isfinite(array) & (array >= 0)).all():
            raise ValueError("behavior values must be finite and >= 0")
        return array


def multiset_codes(counts: np.ndarray) -> tuple[np.ndarray, int]:
    """An integer per row of ``counts`` (>= 0), equal for equal rows and ordered as
    np.lexsort(counts.T) orders the rows (the last column first), and a bound above
    every code: the counts as digits of a number in base max + 1."""
    base = int(counts.max(initial=0)) + 1
    width = counts.shape[1]
    if width * np.log2(base) < 62:
        return counts @ (base ** np.arange(width, dtype=np.int64)), base**width
    order = np.lexsort(counts.T)  # too many digits for int64: dense ranks
    ordered = counts[order]
    new = np.ones(len(counts), dtype=bool)
    new[1:] = (ordered[1:] != ordered[:-1]).any(axis=1)
    key = np.empty(len(counts), dtype=np.intp)
    key[order] = np.cumsum(new) - 1
    return key, len(counts)
