"""The compiled loop of the exploration walks (policies._walks): numba, one walk at a
time, each walk in registers instead of one numpy pass per step over all walks.

It makes the same walks as the numpy lockstep reference (policies._walks_reference),
bit for bit: the same uniforms (step s of walk w reads row s, column w of the draws), the
same floats (the values of the available behaviors summed in behavior order, the
threshold u x total kept below total, the first behavior whose cumulative value exceeds
it, the remaining time a running difference) and no fast-math; tests/test_walk_kernel.py
holds it to the reference on random graphs.

The cumulative values of a step depend only on the walk's row of values and on the set of
available behaviors, a bit mask: with at most :data:`MEMO_BEHAVIORS` behaviors they are
summed once per (row, mask) and looked up after, so a step costs a few comparisons
instead of a chain of additions (the walks of one policy share a row)."""

from __future__ import annotations

import numba
import numpy as np

MEMO_BEHAVIORS = 12
# Sets of behaviors are bits of an int64: policies._walks takes the numpy reference past it.
MAX_BEHAVIORS = 62


@numba.njit(cache=True, nogil=True)
def advance(
    next_state,
    available,
    seconds,
    values,
    group,
    max_uses,
    uniforms,
    first_row,
    pending,
    step,
    state,
    remaining,
    uses,
    history,
):
    """Walks ``pending`` (indices of walks) through rows ``first_row`` ..
    ``first_row + len(uniforms) - 1`` of the draws ``uniforms`` [row, walk], in place:
    ``step`` (the walk's next step, its length once stopped), ``state``, ``remaining``,
    ``uses`` [walk, behavior] and ``history`` [step, walk]. Walk w reads the values of
    row w // ``group`` of ``values``. Returns the walks still going after the last row."""
    n_states, n_behaviors = available.shape
    end_row = first_row + uniforms.shape[0]
    memo = n_behaviors <= MEMO_BEHAVIORS
    # in_state[s]: the behaviors whose precondition holds in state s, as bits.
    in_state = np.zeros(n_states, dtype=np.int64)
    for s in range(n_states):
        for b in range(n_behaviors):
            if available[s, b]:
                in_state[s] |= 1 << b
    # cumulative[mask] of the values row row_of[mask] (-1: not summed yet).
    cumulative = np.empty(((1 << n_behaviors) if memo else 1, n_behaviors))
    row_of = np.full(cumulative.shape[0], -1, dtype=np.int64)
    mine = np.empty(n_behaviors, dtype=np.int64)
    # The behaviors from the longest: those that no longer fit the remaining time are a
    # prefix of it, which grows as the time runs down.
    longest = np.argsort(-seconds, kind="mergesort")
    going = np.empty(pending.shape[0], dtype=np.intp)
    n_going = 0
    for i in range(pending.shape[0]):
        w = pending[i]
        s, here, left, row = step[w], state[w], remaining[w], w // group
        open_ = 0  # the behaviors used fewer than max_uses times, as bits
        for b in range(n_behaviors):
            mine[b] = uses[w, b]
            if mine[b] < max_uses:
                open_ |= 1 << b
        fits, too_long = (1 << n_behaviors) - 1, 0  # the behaviors with seconds <= left
        while True:
            while too_long < n_behaviors and seconds[longest[too_long]] > left:
                fits &= ~(1 << longest[too_long])
                too_long += 1
            mask = in_state[here] & open_ & fits
            key = mask if memo else 0
            if row_of[key] != row or not memo:
                total = 0.0
                for b in range(n_behaviors):
                    if mask >> b & 1:
                        total += values[row, b]
                    cumulative[key, b] = total
                row_of[key] = row
            total = cumulative[key, n_behaviors - 1]
            if total == 0.0:
                break
            if s == end_row:
                going[n_going] = w
                n_going += 1
                break
            # u x total <= total (u < 1); kept below total as the reference does, so
            # that the choice is a behavior of positive value.
            threshold = uniforms[s - first_row, w] * total
            if threshold >= total:
                threshold = np.nextafter(total, 0.0)
            choice = 0
            for b in range(n_behaviors):
                choice += cumulative[key, b] <= threshold
            history[s, w] = choice
            mine[choice] += 1
            if mine[choice] >= max_uses:
                open_ &= ~(1 << choice)
            left -= seconds[choice]
            here = next_state[here, choice]
            s += 1
        for b in range(n_behaviors):
            uses[w, b] = mine[b]
        step[w], state[w], remaining[w] = s, here, left
    return going[:n_going]
