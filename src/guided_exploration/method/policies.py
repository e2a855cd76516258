"""Exploration policies (Exp 2): weighted random walks over the behavior state graph
under a time budget, and the choice of one walk among many ("Choosing an Exploration
Policy"; docs/method.md).

A walk starts in the initial state; at each step it takes an available behavior (one
whose precondition holds in the current state, used fewer than ``max_uses`` times, whose
time fits the remaining budget) with probability proportional to its value v(b) (Eq. 4),
and it stops when no behavior is available. A behavior of value 0 is never taken, so a
walk also stops when every available behavior has value 0.

The walks of a call run in a compiled loop (walk_kernel.py, numba), a few nanoseconds
per step, with the draws and the floats of the numpy lockstep reference
(:func:`_walks_reference`: all walks step together as arrays, one column per walk), or in
that reference when the work is too small to pay for compiling the loop
(:func:`compiled_for`): the same walks and choices either way. Drawing many policies in one
call (:func:`choose_policies`) saves the per-call costs."""

from __future__ import annotations

import numpy as np

from guided_exploration.datasets.graph import TOLERANCE, BehaviorGraph, multiset_codes

# Steps of uniforms per block of the compiled walks (_walks): at most one block is drawn
# past the last step and then rewound.
BLOCK = 8
# The compiled loop costs numba's import (0.4 s) and, on its first call in a checkout, its
# compile (2.7 s; numba caches it in __pycache__ beside the code, 0.5 s to load after), then
# makes the walks 2.5-3.5x faster than the numpy reference: 2-3 us less per walk of a 316 s
# budget on exp2's graph (docs/speed.md). Work of fewer walks than this in all (a reduced
# profile, the synthetic data, one policy asked for by `plan`) takes the reference.
COMPILE_FROM = 1_000_000


def compiled_for(walks: int) -> bool:
    """Whether work of ``walks`` walks in all (one call's, or a whole stage's) takes the
    compiled loop rather than the numpy reference; both make the same walks and choices."""
    return walks >= COMPILE_FROM


def _walks(graph: BehaviorGraph, values: np.ndarray, budget: float, rng: np.random.Generator, n: int, group: int = 1):
    """``n`` walks; ``values`` is (B,), or (G, B) with each row serving ``group``
    consecutive walks (G x group = n). Returns the behavior taken at each step [step,
    walk] (B once the walk has stopped) and the use counts [walk, behavior]: those of
    :func:`_walks_reference` (with ``values`` repeated), bit for bit, from the same draws.

    The compiled loop (walk_kernel.advance) takes a few walks at a time through a block of
    :data:`BLOCK` steps of uniforms, drawn as the reference draws them: one per walk of
    the call at each step until the first step where no walk can move. The last block is
    drawn before that step is known, so the generator is then rewound to the draws used."""
    from guided_exploration.method import walk_kernel  # numba: imported when used

    _check_walks(budget, n)
    shared = values.ndim == 1
    table = np.ascontiguousarray(values[None, :] if shared else values)
    group = n if shared else group
    if len(table) * group != n:
        raise ValueError(f"{len(table)} rows of values x {group} walks each is not {n} walks")
    n_behaviors, max_steps = len(graph.behaviors), graph.max_uses * len(graph.behaviors)
    if not walk_kernel.compiles(n_behaviors, graph.max_uses):
        return _walks_reference(graph, values if shared else np.repeat(values, group, axis=0), budget, rng, n)
    step = np.zeros(n, dtype=np.intp)
    state = np.full(n, graph.states.index(graph.initial_state), dtype=np.intp)
    remaining = np.full(n, float(budget) + TOLERANCE)
    uses = np.zeros((n, n_behaviors), dtype=np.int8 if graph.max_uses < 127 else np.int64)
    # Filled with B (a stay) block by block: the rows past the last block are never read.
    history = np.empty((max_steps, n), dtype=np.int8 if n_behaviors < 127 else np.intp)
    uniforms = np.empty((min(BLOCK, max_steps), n))
    pending, drawn = np.arange(n), 0
    longest = walk_kernel.longest_first(graph._seconds)
    while len(pending):
        rows = min(BLOCK, max_steps - drawn)
        history[drawn : drawn + rows] = n_behaviors
        before = rng.bit_generator.state
        pending = walk_kernel.advance(
            graph._next,
            graph._available,
            graph._seconds,
            table,
            group,
            graph.max_uses,
            rng.random(out=uniforms[:rows]),  # the draws of rng.random((rows, n)), in one buffer
            longest,
            drawn,
            pending,
            step,
            state,
            remaining,
            uses,
            history,
        )
        drawn += rows
    steps = int(step.max())
    if steps < drawn:
        rng.bit_generator.state = before
        _skip(rng, steps - (drawn - rows), n)
    return history[:steps], uses.astype(np.int64)


def _skip(rng: np.random.Generator, rows: int, n: int) -> None:
    """Advance ``rng`` as ``rng.random((rows, n))`` does: PCG64 draws one 64-bit word per
    uniform and jumps ahead (advance) unless it holds a buffered 32-bit half-word."""
    bit_generator = rng.bit_generator
    if isinstance(bit_generator, np.random.PCG64 | np.random.PCG64DXSM) and not bit_generator.state["has_uint32"]:
        bit_generator.advance(rows * n)
    else:
        rng.random((rows, n))


def _check_walks(budget: float, n: int) -> None:
    if not (np.isfinite(budget) and budget >= 0):
        raise ValueError(f"budget must be a finite number of seconds >= 0, got {budget}")
    if n < 1:
        raise ValueError(f"the number of walks must be >= 1, got {n}")


def _walks_reference(graph: BehaviorGraph, values: np.ndarray, budget: float, rng: np.random.Generator, n: int):
    """The numpy reference of :func:`_walks` (the tests hold the compiled loop to it):
    ``n`` walks in lockstep, arrays laid out [behavior, walk]; ``values`` is (B,) or
    (n, B). Returns the behavior taken at each step [step, walk] (B once the walk has
    stopped: a "stay" that changes nothing) and the use counts [walk, behavior].

    A stopped walk (no available behavior of positive value) stays stopped, so the
    arrays are compacted to the walks still going once a fifth of them has stopped; each
    step still draws one uniform per walk of the call, so the draws do not depend on it."""
    _check_walks(budget, n)
    n_behaviors, n_states = len(graph.behaviors), len(graph.states)
    max_steps = graph.max_uses * n_behaviors
    # The states each behavior is available in, as masks of the walks' current state.
    where = [np.flatnonzero(graph._available[:, b]) for b in range(n_behaviors)]
    state_ids = np.arange(n_states)[:, None]
    shared = values[:, None] if values.ndim == 1 else None
    per_walk = np.ascontiguousarray(values.T) if values.ndim == 2 else None
    seconds = graph._seconds[:, None]
    step_seconds = np.append(graph._seconds, 0.0)
    next_state = np.vstack([graph._next.T, np.arange(n_states)]).ravel()
    state = np.full(n, graph.states.index(graph.initial_state))
    uses = np.zeros((n_behaviors + 1, n), dtype=np.int8 if graph.max_uses < 127 else np.int64)
    remaining = np.full(n, float(budget) + TOLERANCE)
    history = np.full((max_steps, n), n_behaviors, dtype=np.int8 if n_behaviors < 127 else np.intp)
    final_uses = np.zeros((n_behaviors, n), dtype=np.int64)
    going = None  # the walks (indices into n) the arrays hold, once compacted
    m = n
    steps = 0
    for step in range(max_steps):
        if step == 0 or m != len(state):
            m = len(state)
            walk = np.arange(m)
            cumulative = np.empty((n_behaviors, m))
            rows = list(cumulative)
            open_, fits, below = np.empty((3, n_behaviors, m), dtype=bool)
        # Available (precondition, cap, time left) behaviors keep their value, others 0:
        # value x 1 or value x 0, the same floats as value x availability x open.
        np.less(uses[:n_behaviors], graph.max_uses, out=open_)
        np.less_equal(seconds, remaining, out=fits)
        open_ &= fits
        in_state = np.equal(state, state_ids)
        for row, states in zip(open_, where):
            if len(states) == 1:
                row &= in_state[states[0]]
            elif len(states) < n_states:
                row &= in_state[states].any(axis=0)
        np.multiply(open_, shared if per_walk is None else per_walk, out=cumulative)
        # Row by row: np.cumsum along the short behavior axis is many times slower.
        for previous, row in zip(rows, rows[1:]):
            row += previous
        total = rows[-1]
        if not total.any():
            break
        steps = step + 1
        u = rng.random(n)
        # The first behavior whose cumulative value exceeds u * total (u < 1): one of
        # positive value, so available; a stopped walk (total 0) counts all B and stays.
        threshold = (u if going is None else u[going]) * total
        # u x total can round up to total (subnormal values): keep it below, so a walk
        # with a behavior of positive value takes one instead of staying until its steps run out.
        np.minimum(threshold, np.nextafter(total, 0), out=threshold)
        choice = np.less_equal(cumulative, threshold, out=below).sum(axis=0, dtype=np.intp)
        if going is None:
            history[step] = choice
        else:
            history[step, going] = choice
        uses.reshape(-1)[choice * m + walk] += 1
        remaining -= step_seconds[choice]
        state = next_state[choice * n_states + state]
        alive = total > 0
        if np.count_nonzero(alive) <= 0.8 * m:
            ids = walk if going is None else going
            stopped = ~alive
            final_uses[:, ids[stopped]] = uses[:n_behaviors, stopped]
            going, state, remaining = ids[alive], state[alive], remaining[alive]
            uses = np.ascontiguousarray(uses[:, alive])  # reshape(-1) above must be a view
            if per_walk is not None:
                per_walk = np.ascontiguousarray(per_walk[:, alive])
    final_uses[:, walk if going is None else going] = uses[:n_behaviors]
    return history[:steps], final_uses.T


def _sequences(graph: BehaviorGraph, history: np.ndarray, walks, text: bool = False) -> list:
    """The behaviors of each walk of ``walks`` in the order taken: its history without
    the stays (B), as a tuple (``text``: the names joined by commas). A stay is almost
    always the end of the walk, but with subnormal values u x total can round up to
    total: the walk stays once and goes on."""
    names, stop = graph.behaviors, len(graph.behaviors)
    columns = history[:, walks].T
    taken = columns < stop
    lengths = taken.sum(axis=1)
    leading = np.argmin(np.column_stack([taken, np.zeros(len(taken), dtype=bool)]), axis=1)
    join = ",".join if text else tuple
    out = []
    for row, k, prefix in zip(columns.tolist(), lengths.tolist(), (lengths == leading).tolist()):
        out.append(join(map(names.__getitem__, row[:k])) if prefix else join(names[i] for i in row if i < stop))
    return out


def _coded_sequences(graph: BehaviorGraph, history: np.ndarray, walks) -> tuple[list[str], np.ndarray]:
    """The texts of :func:`_sequences` (``text``) of each walk of ``walks``, coded: the
    distinct texts and each walk's index into them. Only one walk per distinct history is
    joined (a task's policies repeat their sequences: exp2, 8.3 million policies, 2.5
    million distinct per task); two histories that differ by a stay alone give one text."""
    n = len(walks)
    columns = np.ascontiguousarray(history[:, walks].T)
    if columns.shape[1] == 0:  # no walk took a step: every policy is the empty one
        return [""], np.zeros(n, dtype=np.intp)
    rows = columns.view(np.dtype((np.void, columns.shape[1] * columns.itemsize))).ravel()
    _, first, inverse = np.unique(rows, return_index=True, return_inverse=True)
    index: dict[str, int] = {}
    code = [index.setdefault(t, len(index)) for t in _sequences(graph, history, np.asarray(walks)[first], text=True)]
    return list(index), np.asarray(code, dtype=np.intp)[inverse.ravel()]


def draw_walks(
    graph: BehaviorGraph,
    values: np.ndarray,
    budget: float,
    rng: np.random.Generator,
    n: int,
    group: int,
    compiled: bool,
):
    """:func:`_walks` (``compiled``) or :func:`_walks_reference` on the same arguments:
    the same histories, use counts and generator state after."""
    if compiled:
        return _walks(graph, values, budget, rng, n, group)
    return _walks_reference(graph, values if values.ndim == 1 else np.repeat(values, group, axis=0), budget, rng, n)


def sample_walks(graph: BehaviorGraph, values, budget: float, rng: np.random.Generator, n_walks: int) -> list:
    """``n_walks`` independent walks, each a tuple of behaviors in the order taken."""
    history, _ = draw_walks(graph, graph.value_array(values), budget, rng, n_walks, n_walks, compiled_for(n_walks))
    return _sequences(graph, history, np.arange(n_walks))


def sample_walk(graph: BehaviorGraph, values, budget: float, rng: np.random.Generator) -> tuple[str, ...]:
    """One walk from the initial state (see the module docstring)."""
    return sample_walks(graph, values, budget, rng, 1)[0]


def choose_policies(
    graph: BehaviorGraph,
    values,
    budget: float,
    rng: np.random.Generator,
    n_policies: int,
    n_walks: int = 100,
    compiled: bool | None = None,
) -> list[tuple[str, ...]]:
    """``n_policies`` independent policies, each chosen from its own ``n_walks`` walks as
    :func:`choose_policy` does; ``values`` is shared (one per behavior) or one row per
    policy. Far faster per policy than calling :func:`choose_policy` in a loop."""
    return choose_policies_counted(graph, values, budget, rng, n_policies, n_walks, compiled=compiled)[0]


def choose_policies_counted(
    graph: BehaviorGraph,
    values,
    budget: float,
    rng: np.random.Generator,
    n_policies: int,
    n_walks: int = 100,
    text: bool = False,
    compiled: bool | None = None,
) -> tuple[list, np.ndarray]:
    """:func:`choose_policies` and the policies' use counts [policy, behavior] (int8);
    with ``text`` the policies are coded texts, each policy's behaviors joined by commas
    (the policy table's): the distinct texts and each policy's index into them.
    ``compiled``: the compiled loop or the numpy reference (the same policies); None lets
    this call's walks decide (:func:`compiled_for`), a caller drawing many calls' worth
    passes its total's."""
    if n_policies < 1 or n_walks < 1:
        raise ValueError("n_policies and n_walks must be >= 1")
    values = graph.value_array(values)
    if values.ndim == 2 and len(values) != n_policies:
        raise ValueError(f"values have {len(values)} rows for {n_policies} policies")
    if compiled is None:
        compiled = compiled_for(n_policies * n_walks)
    history, uses = draw_walks(graph, values, budget, rng, n_policies * n_walks, n_walks, compiled)
    # As floats once: the products with int64 counts cast them on every call (the same floats).
    counts = uses.reshape(n_policies, n_walks, -1).astype(np.float64)
    if values.ndim == 2:
        total_value = np.einsum("gwb,gb->gw", counts, values)
    else:
        total_value = counts @ values
    total_time = counts @ graph._seconds
    chosen = (_choose if compiled else _choose_reference)(total_value, total_time, uses, rng)
    sequences = _coded_sequences(graph, history, chosen) if text else _sequences(graph, history, chosen)
    return sequences, uses[chosen].astype(np.int8)


def _choose(total_value: np.ndarray, total_time: np.ndarray, uses: np.ndarray, rng: np.random.Generator):
    """The chosen walk of each policy (row of ``total_value``/``total_time`` [policy,
    walk]), indexed into ``uses``'s rows: the candidates (best value, then fastest, by
    np.isclose), one representative (the first walk) per distinct multiset in the order of
    its code, then one at random (walk_kernel.distinct_candidates; :func:`_choose_reference`
    gives the same walks in numpy)."""
    from guided_exploration.method import walk_kernel

    n_policies, n_walks = total_value.shape
    distinct, count = walk_kernel.distinct_candidates(total_value, total_time, multiset_codes(uses)[0])
    return distinct[np.arange(n_policies), rng.integers(count)] + np.arange(n_policies) * n_walks


def _choose_reference(total_value: np.ndarray, total_time: np.ndarray, uses: np.ndarray, rng: np.random.Generator):
    """The numpy reference of :func:`_choose` (the tests hold the compiled choice to it)."""
    n_policies, n_walks = total_value.shape
    best = np.isclose(total_value, total_value.max(axis=1, keepdims=True))
    fastest = np.where(best, total_time, np.inf).min(axis=1, keepdims=True)
    candidate = best & np.isclose(total_time, fastest)
    codes, none = multiset_codes(uses)
    key = np.where(candidate, codes.reshape(n_policies, n_walks), none)
    order = np.argsort(key, axis=1, kind="stable")
    ordered = np.take_along_axis(key, order, axis=1)
    first = np.ones_like(ordered, dtype=bool)
    first[:, 1:] = ordered[:, 1:] != ordered[:, :-1]
    first &= ordered < none
    pick = rng.integers(first.sum(axis=1))
    position = np.argmax(first & (np.cumsum(first, axis=1) - 1 == pick[:, None]), axis=1)
    return order[np.arange(n_policies), position] + np.arange(n_policies) * n_walks


def choose_policy(
    graph: BehaviorGraph, values, budget: float, rng: np.random.Generator, n_walks: int = 100
) -> tuple[str, ...]:
    """s*: sample ``n_walks`` walks, keep those of highest total value (np.isclose), of
    those the ones of lowest total time, drop duplicate multisets and pick one at random.

    The order of the returned sequence is the order taken: the k-th use of b reads
    observation k of b. A budget below the cheapest behavior gives the empty policy ()."""
    return choose_policies(graph, values, budget, rng, 1, n_walks)[0]
