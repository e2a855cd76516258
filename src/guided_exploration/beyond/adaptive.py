"""Adaptive exploration at test time (beyond the paper): the classifiers of q are trained
on the training objects from the training policy, as in the fixed protocol; the held-out
object is then explored one behavior at a time, choosing each next behavior from what
the trained classifiers are worth, and exploration stops once the decision is settled.

What the robot may do next: a behavior whose precondition holds in the current state,
used fewer than ``max_uses`` times, whose time fits the remaining budget. What it is
worth: a behavior b is worth the summed (re-estimated, nested) weights w_{q,c} of its
contexts while b has a trained observation left to read (the classifiers of b were
trained on n_b observations per object, n_b the training policy's count; the k-th use of
b reads the object's k-th observation), 0 otherwise. A behavior that is worth nothing
itself but opens others (grasp before lift) is valued by looking ahead: every path of
up to |states| behaviors from the current state is scored by its total worth per second,
and the first behavior of the best path is taken (ties: the shorter path, then the
behavior order).

Two stopping rules follow one such trajectory:

- ``adaptive``: stop as soon as the behaviors still affordable cannot change the sign of
  the Eq. 1 vote sum_c w_c m_c (m_c the mean prediction of c's observations read so far).
  The bound is conservative: each context may still read min(observations left, uses
  left, remaining // t(b)) observations, each +1 or -1, ignoring that they share the
  budget and the preconditions. Also stop when nothing affordable is worth anything. The
  decision is the sign of the vote (a tie negative), so it equals the decision at any
  continuation.
- ``adaptive_authors``: the authors' ``--resample_test`` (leave_one_out_predicate_exp.py):
  the weights normalised over the contexts of the training policy's behaviors (uniform
  when all are 0); each observation read adds w_c / n_b to ``pos`` or ``neg`` by its
  prediction's sign; stop once either passes 0.5, or nothing is worth reading. Decision:
  ``pos > neg``. Three simplifications of their code: the test order is this module's
  look-ahead order (theirs samples re-planned walks), the threshold is checked after each
  behavior (theirs after each context of it) and a ``pos <= neg`` vote is negative
  (theirs then answers the training majority label).

A third rule is the baseline the two are measured against:

- ``best_one``: read ONE observation (the first) of the single behavior worth most per
  second, its worth as above and its seconds those of the cheapest walk from the initial
  state that ends with it (lift: grasp, then lift), walks over the budget excluded; decide
  by the Eq. 1 vote over its contexts. The precondition moves are spent, not read. When
  nothing is worth anything (every training-fold weight 0) it spends 0 s and says "no".

Each rule also gives the vote its decision is the sign of (``margins``: sum_c w_c m_c for
``adaptive`` and ``best_one``, ``pos - neg`` for ``adaptive_authors``), and each trial says
whether every weight of its trained contexts is 0 (``unweighted``: no rule can then read
anything worth reading, and each decides "no" at 0 s).

Everything runs on the memoized evaluator's tables (evaluation.FoldTables: per-observation
predictions and nested weights), all trials of a predicate in lockstep as numpy arrays."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from guided_exploration.common.arrays import distinct_rows
from guided_exploration.datasets.graph import TOLERANCE, BehaviorGraph, multiset_codes

# The rules that explore step by step (``history``), and the one-observation baseline.
STEPWISE = ("adaptive", "adaptive_authors")
RULES = (*STEPWISE, "best_one")
THRESHOLD = 0.5  # the authors' stopping vote


@dataclass(frozen=True)
class Paths:
    """Per state, every path of 1..L behaviors from it: its first behavior, its use
    counts [path, behavior] and its time."""

    first: tuple[np.ndarray, ...]
    counts: tuple[np.ndarray, ...]
    seconds: tuple[np.ndarray, ...]


@lru_cache(maxsize=16)
def paths(graph: BehaviorGraph, length: int | None = None) -> Paths:
    """The look-ahead paths of ``graph`` (``length`` default: the number of states),
    shortest first, then in behavior order."""
    length = length or len(graph.states)
    n_b = len(graph.behaviors)
    firsts, counts, seconds = [], [], []
    for start in range(len(graph.states)):
        found: list[tuple[int, ...]] = []
        frontier: list[tuple[tuple[int, ...], int]] = [((), start)]
        for _ in range(length):
            grown = []
            for path, state in frontier:
                for b in range(n_b):
                    nxt = graph._next[state, b]
                    if nxt >= 0:
                        grown.append(((*path, b), int(nxt)))
            found += [p for p, _ in grown]
            frontier = grown
        c = np.zeros((len(found), n_b), dtype=np.int64)
        for i, p in enumerate(found):
            np.add.at(c[i], list(p), 1)
        firsts.append(np.array([p[0] for p in found], dtype=np.intp))
        counts.append(c)
        seconds.append(c @ graph._seconds)
    return Paths(tuple(firsts), tuple(counts), tuple(seconds))


@dataclass(frozen=True)
class Explored:
    """Per rule: the decision (+1/-1), the seconds spent and the vote (``margins``) of
    each trial; ``history`` [step, trial] the behavior the stepwise rules took at each
    step (len(behaviors) once stopped); ``unweighted`` [trial] every weight of a trained
    context 0."""

    decisions: dict[str, np.ndarray]
    seconds: dict[str, np.ndarray]
    margins: dict[str, np.ndarray]
    history: np.ndarray
    unweighted: np.ndarray


@lru_cache(maxsize=16)
def reach_seconds(graph: BehaviorGraph) -> np.ndarray:
    """[behavior] the seconds of the cheapest walk from the initial state that ends with
    b: t(b) plus the precondition moves it needs (inf if no walk reaches it)."""
    from scipy.sparse.csgraph import shortest_path

    n_s = len(graph.states)
    step = np.full((n_s, n_s), np.inf)
    for s, b in zip(*np.nonzero(graph._available)):
        t = graph._next[s, b]
        step[s, t] = min(step[s, t], graph._seconds[b])
    np.fill_diagonal(step, 0.0)
    to_state = shortest_path(np.where(np.isfinite(step), step, 0.0), directed=True)[
        graph.states.index(graph.initial_state)
    ]
    ready = np.where(graph._available, to_state[:, None], np.inf).min(axis=0)
    seconds = ready + graph._seconds
    seconds.setflags(write=False)  # cached: shared by every call
    return seconds


def best_one(
    graph: BehaviorGraph,
    context_behavior: np.ndarray,
    weights: np.ndarray,
    predictions: np.ndarray,
    trained: np.ndarray,
    budgets: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The ``best_one`` rule on :func:`explore`'s arguments: (decisions, seconds, margins,
    behavior [trial], -1 where nothing is worth reading). Ties: the first behavior."""
    n_t, n_c = weights.shape
    onehot = np.zeros((n_c, len(graph.behaviors)))
    onehot[np.arange(n_c), context_behavior] = 1.0
    worth = (weights @ onehot) * (np.asarray(trained) > 0)
    cost = reach_seconds(graph)
    fits = cost[None, :] <= np.asarray(budgets, dtype=float)[:, None] + TOLERANCE
    rate = np.where(fits & (worth > 0), worth / cost[None, :], -np.inf)
    behavior = rate.argmax(axis=1)
    found = np.isfinite(rate[np.arange(n_t), behavior])
    behavior = np.where(found, behavior, -1)
    mine = context_behavior[None, :] == behavior[:, None]
    margins = (weights * predictions[:, :, 0] * mine).sum(axis=1)
    seconds = np.where(found, cost[np.maximum(behavior, 0)], 0.0)
    return np.where(margins > 0, 1, -1).astype(np.int8), seconds, margins, behavior


def _best_moves(graph: BehaviorGraph, look: Paths, state, uses, remaining, worth, left) -> np.ndarray:
    """The behavior each trial takes next (-1: nothing affordable is worth anything)."""
    choice = np.full(len(state), -1, dtype=np.intp)
    for s in np.unique(state):
        rows = np.flatnonzero(state == s)
        counts, first, seconds = look.counts[s], look.first[s], look.seconds[s]
        if not len(first):
            continue
        worth_s, left_s = worth[rows], left[rows]
        # A path overruns the cap when it uses b more often than b has uses left; the
        # trials share a few patterns of uses left, each checked once.
        room = graph.max_uses - uses[rows]
        _, pattern, inverse = np.unique(multiset_codes(room)[0], return_index=True, return_inverse=True)
        over = (counts[None, :, :] > room[pattern][:, None, :]).any(axis=2)[inverse]
        value = np.zeros((len(rows), len(first)))
        # j-th uses along each path: 0/1 [behavior, path]; j past the path's counts adds 0.
        for j in range(1, int(counts.max(initial=0)) + 1):
            value += (worth_s * (left_s >= j)) @ (counts >= j).astype(float).T
        fits = (seconds[None, :] <= remaining[rows, None]) & ~over
        rate = np.where(fits & (value > 0), value / seconds[None, :], -np.inf)
        best = rate.argmax(axis=1)
        ok = np.isfinite(rate[np.arange(len(rows)), best])
        choice[rows[ok]] = first[best[ok]]
    return choice


def explore(
    graph: BehaviorGraph,
    context_behavior: np.ndarray,
    weights: np.ndarray,
    predictions: np.ndarray,
    trained: np.ndarray,
    budgets: np.ndarray,
) -> Explored:
    """Explore every trial's held-out object. ``context_behavior`` [context]: the behavior
    index of each context; ``weights`` [trial, context] w_c >= 0 (the nested weights for
    the training policy's counts, Eq. 1's transform applied); ``predictions`` [trial,
    context, observation] the +-1 prediction of the object's k-th observation by c's
    classifier; ``trained`` [trial, behavior] n_b, the observations per object c's
    classifiers were trained on (at most the observations there are); ``budgets``
    [trial] seconds.

    Trials of equal arguments (repetitions whose training policies agree: about one in ten
    is distinct on exp2) are explored once and their results copied, with the floats of
    the whole batch: numpy sums a row of an F-ordered array in another order than a row
    of a C-ordered one, and a single row is both. So the distinct trials keep the
    arrays' memory layout, and are at least two rows (a lone one twice); the loop
    compacts its arrays at the steps it would for every trial, each distinct trial
    counted as often as it occurs."""
    budgets = np.asarray(budgets, dtype=float)
    first, inverse = distinct_rows(weights, predictions, trained, budgets)
    if len(first) > 0.8 * len(inverse):
        return _explore(graph, context_behavior, weights, predictions, trained, budgets)
    occurs = np.bincount(inverse)
    if len(first) == 1:
        first, occurs = np.repeat(first, 2), np.array([occurs[0] - 1, 1])
    distinct = (_rows(a, first) for a in (weights, predictions, trained, budgets))
    once = _explore(graph, context_behavior, *distinct, occurs)
    tables = (once.decisions, once.seconds, once.margins)
    per_rule = ({rule: values[inverse] for rule, values in table.items()} for table in tables)
    return Explored(*per_rule, once.history[:, inverse], once.unweighted[inverse])


def _rows(a: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """``a[rows]`` in ``a``'s memory layout (its axes' order in memory)."""
    out = np.empty_like(a, shape=(len(rows), *a.shape[1:]))
    out[...] = a[rows]
    return out


def _explore(
    graph: BehaviorGraph,
    context_behavior: np.ndarray,
    weights: np.ndarray,
    predictions: np.ndarray,
    trained: np.ndarray,
    budgets: np.ndarray,
    occurs: np.ndarray | None = None,
) -> Explored:
    """:func:`explore` on every trial given, trial t standing for ``occurs[t]`` trials
    (default 1) where the loop counts them."""
    n_t, n_c = weights.shape
    n_b = len(graph.behaviors)
    onehot = np.zeros((n_c, n_b))
    onehot[np.arange(n_c), context_behavior] = 1.0
    trained = np.asarray(trained, dtype=np.int64)
    # The loop below compacts its arrays to the trials still exploring; best_one reads all.
    weights_all, predictions_all, trained_all = weights, predictions, trained
    occurs = np.ones(n_t, dtype=np.int64) if occurs is None else occurs
    look = paths(graph)
    t_b = graph._seconds
    state = np.full(n_t, graph.states.index(graph.initial_state))
    uses = np.zeros((n_t, n_b), dtype=np.int64)
    remaining = np.asarray(budgets, dtype=float) + TOLERANCE
    spent = np.zeros(n_t)
    sums = np.zeros((n_t, n_c))
    worth_all = weights @ onehot  # [trial, behavior]
    # The authors' weights: normalised over the contexts of the trained behaviors.
    in_policy = trained[:, context_behavior] > 0
    total = weights.sum(axis=1, keepdims=True)
    n_in = np.maximum(in_policy.sum(axis=1, keepdims=True), 1)
    normalised = np.where(total > 0, weights / np.where(total > 0, total, 1), in_policy / n_in)
    per_read = normalised / np.maximum(trained[:, context_behavior], 1)
    pos, neg = np.zeros(n_t), np.zeros(n_t)
    unweighted = ~(worth_all * (trained > 0) > 0).any(axis=1)
    decisions = {r: np.full(n_t, -1, dtype=np.int8) for r in STEPWISE}
    seconds = {r: np.zeros(n_t) for r in STEPWISE}
    margins = {r: np.zeros(n_t) for r in STEPWISE}
    stopped = {r: np.zeros(n_t, dtype=bool) for r in STEPWISE}
    max_steps = graph.max_uses * n_b
    history = np.full((max_steps, n_t), n_b, dtype=np.int16)
    # ids: the trials still exploring (index into n_t). A trial that stops moving is
    # stopped for both rules and never changes again, so the per-trial arrays below are
    # compacted to the others once enough have stopped (every computation is row by row).
    ids = np.arange(n_t)
    for step in range(max_steps + 1):
        left = np.maximum(trained - uses, 0)
        reads = np.minimum(uses, trained)[:, context_behavior]
        vote = (weights * np.where(reads > 0, sums / np.maximum(reads, 1), 0.0)).sum(axis=1)
        worth = worth_all * (left > 0)
        move = (
            _best_moves(graph, look, state, uses, remaining, worth, left) if step < max_steps else np.full(len(ids), -1)
        )
        # The reads each context may still make, and the vote's range over them.
        more = np.minimum(np.minimum(left, graph.max_uses - uses), np.floor(remaining[:, None] / t_b[None, :])).astype(
            np.int64
        )
        more_c = np.maximum(more[:, context_behavior], 0)
        denominator = np.maximum(reads + more_c, 1)
        high = np.where(reads + more_c > 0, (sums + more_c) / denominator, 0.0)
        low = np.where(reads + more_c > 0, (sums - more_c) / denominator, 0.0)
        settled = ((weights * low).sum(axis=1) > 0) | ((weights * high).sum(axis=1) <= 0)
        for rule, now in (
            ("adaptive", settled | (move < 0)),
            ("adaptive_authors", (pos > THRESHOLD) | (neg > THRESHOLD) | (move < 0)),
        ):
            new = now & ~stopped[rule]
            margin = vote if rule == "adaptive" else pos - neg
            decisions[rule][ids[new]] = np.where(margin[new] > 0, 1, -1)
            margins[rule][ids[new]] = margin[new]
            seconds[rule][ids[new]] = spent[new]
            stopped[rule] |= new
        going = ~(stopped["adaptive"] & stopped["adaptive_authors"]) & (move >= 0)
        if not going.any():
            break
        if occurs[going].sum() <= 0.8 * occurs.sum():
            keep = going
            ids, move, going, occurs = ids[keep], move[keep], going[keep], occurs[keep]
            weights, predictions, trained, worth_all, per_read = (
                a[keep] for a in (weights, predictions, trained, worth_all, per_read)
            )
            state, uses, remaining, spent, sums, pos, neg = (
                a[keep] for a in (state, uses, remaining, spent, sums, pos, neg)
            )
            stopped = {rule: flags[keep] for rule, flags in stopped.items()}
        rows = np.flatnonzero(going)
        b = move[rows]
        history[step, ids[rows]] = b
        # Read the object's next observation of b's contexts, if c's classifier has one.
        j = uses[rows, b]
        readable = (j < trained[rows, b])[:, None] & (context_behavior[None, :] == b[:, None])
        index = np.minimum(j, predictions.shape[2] - 1)
        read = predictions[rows[:, None], np.arange(n_c)[None, :], index[:, None]] * readable
        sums[rows] += read
        pos[rows] += (per_read[rows] * (read > 0)).sum(axis=1)
        neg[rows] += (per_read[rows] * (read < 0)).sum(axis=1)
        uses[rows, b] += 1
        remaining[rows] -= t_b[b]
        spent[rows] += t_b[b]
        state[rows] = graph._next[state[rows], b]
    one = best_one(graph, context_behavior, weights_all, predictions_all, trained_all, budgets)
    decisions["best_one"], seconds["best_one"], margins["best_one"], _ = one
    return Explored(decisions, seconds, margins, history[:step], unweighted)
