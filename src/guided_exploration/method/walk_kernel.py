"""The compiled loops of the exploration policies: the walks (policies._walks; numba, one
walk at a time, each walk in registers instead of one numpy pass per step over all walks)
and the choice among a policy's walks up to its draw (:func:`distinct_candidates`, held to
policies._choose_reference: the same comparisons, integers and order, no sort).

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


def longest_first(seconds: np.ndarray) -> np.ndarray:
    """The behaviors from the longest (a stable sort): those that no longer fit the
    remaining time are a prefix of it, which grows as the time runs down. Sorted here,
    not in the compiled loop: numba's sort doubles the loop's compile time (about 3 of
    6.6 s, paid once per checkout, as each has its own cache)."""
    return np.argsort(-seconds, kind="mergesort")


@numba.njit(cache=True, nogil=True)
def advance(
    next_state,
    available,
    seconds,
    values,
    group,
    max_uses,
    uniforms,
    longest,
    first_row,
    pending,
    step,
    state,
    remaining,
    uses,
    history,
):
    """Walks ``pending`` (indices of walks) through rows ``first_row`` ..
    ``first_row + len(uniforms) - 1`` of the draws ``uniforms`` [row, walk], in place
    (``longest``: the behaviors from the longest, :func:`longest_first`):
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
    row_of = np.empty(cumulative.shape[0], dtype=np.int64)
    row_of[:] = -1
    mine = np.empty(n_behaviors, dtype=np.int64)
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


@numba.njit(cache=True, nogil=True)
def _close(x, y):
    # np.isclose(x, y) with its defaults (rtol 1e-05, atol 1e-08), the same floats.
    return (abs(x - y) <= 1e-08 + 1e-05 * abs(y) and np.isfinite(y)) or x == y


@numba.njit(cache=True, nogil=True)
def distinct_candidates(total_value, total_time, codes):
    """The choice of policies._choose (s*) up to its draw, per policy g (row of
    ``total_value`` and ``total_time`` [policy, walk]): the candidate walks (highest total
    value by np.isclose, of those the lowest total time by np.isclose), one per distinct
    multiset of uses (its first walk), in ascending order of the multiset's code
    (``codes`` [policy x walk], graph.multiset_codes). Returns the walks [policy, k] (-1
    past the last) and the number k of distinct candidates per policy."""
    n_policies, n_walks = total_value.shape
    out = np.full((n_policies, n_walks), -1, dtype=np.int64)
    count = np.zeros(n_policies, dtype=np.int64)
    keys = np.empty(n_walks, dtype=np.int64)
    for g in range(n_policies):
        top = total_value[g, 0]
        for w in range(1, n_walks):
            if total_value[g, w] > top:
                top = total_value[g, w]
        fastest = np.inf
        for w in range(n_walks):
            if _close(total_value[g, w], top) and total_time[g, w] < fastest:
                fastest = total_time[g, w]
        k = 0
        for w in range(n_walks):
            if not (_close(total_value[g, w], top) and _close(total_time[g, w], fastest)):
                continue
            code = codes[g * n_walks + w]
            # Insert into the sorted distinct codes; an equal code keeps its first walk.
            at = k
            while at > 0 and keys[at - 1] > code:
                at -= 1
            if at > 0 and keys[at - 1] == code:
                continue
            for i in range(k, at, -1):
                keys[i] = keys[i - 1]
                out[g, i] = out[g, i - 1]
            keys[at] = code
            out[g, at] = w
            k += 1
        count[g] = k
    return out, count
