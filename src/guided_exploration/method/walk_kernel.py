"""The compiled loops of the exploration policies: the walks (policies._walks; numba, a few
walks at a time, each walk's step in registers instead of one numpy pass per step over all walks)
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
# Sets of behaviors are bits of an int64: policies._walks takes the numpy reference past it
# (and past use counts that do not fit 63 bits packed: :func:`compiles`).
MAX_BEHAVIORS = 62
# Walks under way at once in :func:`advance` (4 and 8 time alike; 1 is about 20% slower).
LANES = 4


def longest_first(seconds: np.ndarray) -> np.ndarray:
    """The behaviors from the longest (a stable sort): those that no longer fit the
    remaining time are a prefix of it, which grows as the time runs down. Sorted here,
    not in the compiled loop: numba's sort doubles the loop's compile time (about 3 of
    6.6 s, paid once per checkout, as each has its own cache)."""
    return np.argsort(-seconds, kind="mergesort")


def count_bits(max_uses: int) -> int:
    """The bits of one behavior's use count in a walk's packed counts (0..max_uses)."""
    return max(1, int(max_uses).bit_length())


def compiles(n_behaviors: int, max_uses: int) -> bool:
    """Whether :func:`advance` takes a graph: its sets of behaviors fit the bits of an
    int64 and so do its use counts, packed (:func:`count_bits` each); policies._walks
    takes the numpy reference otherwise."""
    return n_behaviors <= MAX_BEHAVIORS and n_behaviors * count_bits(max_uses) <= 63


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
    row w // ``group`` of ``values``. Returns the walks still going after the last row,
    in the order of ``pending``.

    :data:`LANES` walks are under way at a time, one step each in turn: a step waits on
    the one before it (the state, the set of behaviors, the choice), and the walks of the
    other lanes fill that wait. A walk's use counts are packed in one int64
    (:func:`count_bits` per behavior, :func:`compiles`). Each walk reads only its own
    column of the draws and writes only its own entries, so the order in which the walks
    advance changes nothing."""
    n_states, n_behaviors = available.shape
    end_row = first_row + uniforms.shape[0]
    memo = n_behaviors <= MEMO_BEHAVIORS
    bits = 1
    while (1 << bits) <= max_uses:
        bits += 1
    field = (1 << bits) - 1
    # in_state[s]: the behaviors whose precondition holds in state s, as bits.
    in_state = np.zeros(n_states, dtype=np.int64)
    for s in range(n_states):
        for b in range(n_behaviors):
            if available[s, b]:
                in_state[s] |= 1 << b
    # by_length[k]: the seconds of the k-th longest behavior (-inf past the last).
    by_length = np.full(n_behaviors + 1, -np.inf)
    for k in range(n_behaviors):
        by_length[k] = seconds[longest[k]]
    # cumulative[mask] of the values row row_of[mask] (-1: not summed yet).
    cumulative = np.empty(((1 << n_behaviors) if memo else 1, n_behaviors))
    row_of = np.full(cumulative.shape[0], -1, dtype=np.int64)
    # Each lane's walk (-1: none) and its step, state, remaining time, values row, open
    # behaviors (used fewer than max_uses times), behaviors that fit the time left, how
    # many of the longest do not, and use counts.
    walk = np.full(LANES, -1, dtype=np.int64)
    lane_step = np.zeros(LANES, dtype=np.int64)
    lane_state = np.zeros(LANES, dtype=np.int64)
    lane_left = np.zeros(LANES)
    lane_row = np.zeros(LANES, dtype=np.int64)
    lane_open = np.zeros(LANES, dtype=np.int64)
    lane_fits = np.zeros(LANES, dtype=np.int64)
    lane_too_long = np.zeros(LANES, dtype=np.int64)
    lane_uses = np.zeros(LANES, dtype=np.int64)
    still = np.zeros(step.shape[0], dtype=np.bool_)
    n_pending, taken = pending.shape[0], 0
    busy = True
    while busy:
        busy = False
        for k in range(LANES):
            w = walk[k]
            if w < 0:
                if taken == n_pending:
                    continue
                w = pending[taken]
                taken += 1
                open_, packed = 0, 0
                for b in range(n_behaviors):
                    packed |= np.int64(uses[w, b]) << (bits * b)
                    if uses[w, b] < max_uses:
                        open_ |= 1 << b
                walk[k], lane_step[k], lane_state[k], lane_left[k] = w, step[w], state[w], remaining[w]
                lane_row[k], lane_open[k], lane_fits[k], lane_too_long[k] = w // group, open_, (1 << n_behaviors) - 1, 0
                lane_uses[k] = packed
            busy = True
            s, here, left, row = lane_step[k], lane_state[k], lane_left[k], lane_row[k]
            fits, too_long = lane_fits[k], lane_too_long[k]
            while by_length[too_long] > left:
                fits &= ~(1 << longest[too_long])
                too_long += 1
            mask = in_state[here] & lane_open[k] & fits
            key = mask if memo else 0
            if row_of[key] != row or not memo:
                total = 0.0
                for b in range(n_behaviors):
                    if mask >> b & 1:
                        total += values[row, b]
                    cumulative[key, b] = total
                row_of[key] = row
            total = cumulative[key, n_behaviors - 1]
            if total == 0.0 or s == end_row:
                # Stopped (no available behavior of positive value) or out of draws.
                still[w] = total != 0.0
                packed = lane_uses[k]
                for b in range(n_behaviors):
                    uses[w, b] = (packed >> (bits * b)) & field
                step[w], state[w], remaining[w] = s, here, left
                walk[k] = -1
                continue
            # u x total <= total (u < 1); kept below total as the reference does, so
            # that the choice is a behavior of positive value.
            threshold = uniforms[s - first_row, w] * total
            if threshold >= total:
                threshold = np.nextafter(total, 0.0)
            choice = 0
            for b in range(n_behaviors):
                choice += cumulative[key, b] <= threshold
            history[s, w] = choice
            packed = lane_uses[k] + (np.int64(1) << (bits * choice))
            lane_uses[k] = packed
            lane_open[k] &= ~(np.int64((packed >> (bits * choice) & field) >= max_uses) << choice)
            lane_step[k], lane_state[k], lane_left[k] = s + 1, next_state[here, choice], left - seconds[choice]
            lane_fits[k], lane_too_long[k] = fits, too_long
    going = np.empty(n_pending, dtype=np.intp)
    n_going = 0
    for i in range(n_pending):
        if still[pending[i]]:
            going[n_going] = pending[i]
            n_going += 1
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
