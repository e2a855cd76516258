"""Stage policies of the budget kind: one exploration policy per (estimator, budget,
predicate, repetition, held-out object), drawn by the policy sampler (method.policies)
with the behavior values of its repetition and object."""

from __future__ import annotations

import numpy as np
import pandas as pd
from joblib import Parallel, delayed

from guided_exploration.common.arrays import text_column
from guided_exploration.common.progress import progress
from guided_exploration.common.seeding import task_rng
from guided_exploration.method.policies import choose_policies_counted, compiled_for
from guided_exploration.protocols.budget.setup import BASE, Setup, check_protocol

# The categorical columns; the sequences (policy) are text, one distinct sequence for
# about 4 policies (exp2: 8.3 million policies, 1.8 million distinct), as Parquet strings.
TEXT_COLUMNS = ("variant", "estimator", "predicate")
POLICY = "policy"


def _value_rows(values: pd.DataFrame, behaviors: list[str], repetitions: int, objects: np.ndarray) -> np.ndarray:
    """[repetition x object, behavior] values of one (estimator, predicate), in the
    policy table's row order (repetition-major); a row with repetition or object -1
    serves every repetition or object (when every row of the group has -1 there).

    In numpy, not a pandas pivot: a stage has thousands of groups (exp2: 576 at each
    budget's task), and the pivot and its reindex took 20 ms each before any walk ran."""
    n_objects, n_behaviors = len(objects), len(behaviors)
    behavior = pd.Index(behaviors).get_indexer(values["behavior"])
    repetition = values["repetition"].to_numpy()
    obj = values["object"].to_numpy() if "object" in values else np.full(len(values), -1)
    value = values["value"].to_numpy(dtype=np.float64)
    per_repetition, per_object = bool((repetition != -1).any()), bool((obj != -1).any())
    r = repetition if per_repetition else np.zeros_like(repetition)
    o = pd.Index(objects).get_indexer(obj) if per_object else np.zeros(len(obj), dtype=np.intp)
    n_r, n_o = (repetitions if per_repetition else 1), (n_objects if per_object else 1)
    # Rows of another repetition, object or behavior than the policy table's are not read.
    keep = (behavior >= 0) & (r >= 0) & (r < n_r) & (o >= 0)
    cell = (r[keep] * n_o + o[keep]) * n_behaviors + behavior[keep]
    if len(np.unique(cell)) < len(cell):
        raise ValueError("behavior values repeat a (repetition, object, behavior)")
    rows = np.full(n_r * n_o * n_behaviors, np.nan)
    rows[cell] = value[keep]
    rows = np.broadcast_to(rows.reshape(n_r, n_o, n_behaviors), (repetitions, n_objects, n_behaviors))
    if np.isnan(rows).any():
        raise ValueError("behavior values miss a repetition or a held-out object")
    return rows.reshape(-1, n_behaviors)


def sorted_categorical(labels, codes: np.ndarray) -> pd.Categorical:
    """``pd.Categorical(np.asarray(labels)[codes])`` with its categories sorted, as
    ``astype("category")`` sorts a text column's (pyarrow's sort), without making the
    text of every row: the policy table has millions of rows (exp2: 8.3 million) and a
    label per task."""
    ids, distinct = pd.factorize(np.asarray(labels, dtype=object))
    categories = pd.Index(distinct, dtype="str")
    order = categories.argsort()
    rank = np.empty(len(order), dtype=np.int64)
    rank[order] = np.arange(len(order))
    return pd.Categorical.from_codes(rank[ids][codes], categories=categories[order])


def _policy_task(graph, rows: np.ndarray, budget: float, n_walks: int, seed: int, key: tuple, compiled: bool):
    """One task's policies: their distinct texts, each policy's index into them, and the use counts."""
    rng = task_rng(seed, "policy", *key)
    (distinct, ids), uses = choose_policies_counted(
        graph, rows, budget, rng, len(rows), n_walks, text=True, compiled=compiled
    )
    return distinct, ids, uses


def sample_policies(
    setup: Setup,
    values: pd.DataFrame,
    budgets: list[float],
    repetitions: int,
    n_walks: int,
    seed: int,
    jobs: int = 1,
    variant: str = BASE,
) -> pd.DataFrame:
    """One policy per (estimator, budget, predicate, repetition, held-out object), each
    drawn with the values of its repetition and object (:func:`_value_rows`). Each
    (estimator, budget, predicate) is one task with its own Generator from the task key
    (an ablation ``variant``'s key starts with its name; the ``variant`` column says which).

    A budget below the cheapest behavior gives the empty policy: nothing is explored,
    every weight is 0 and every decision negative (Eq. 1's tie rule); the policies
    stage counts such policies."""
    check_protocol(budgets, repetitions, n_walks)
    behaviors, n_objects = setup.behaviors, len(setup.unexplored)
    groups = [
        (name, q, _value_rows(group, behaviors, repetitions, setup.unexplored))
        for (name, q), group in values.groupby(["estimator", "predicate"], sort=False)
    ]
    tasks = [(name, float(budget), q, rows) for name, q, rows in groups for budget in budgets]
    # The compiled walks or the numpy reference (the same policies) by the stage's walks in all.
    compiled = compiled_for(n_walks * sum(len(rows) for *_, rows in tasks))
    jobs_iter = (
        delayed(_policy_task)(
            setup.graph,
            rows,
            budget,
            n_walks,
            seed,
            (name, repr(budget), q) if variant == BASE else (variant, name, repr(budget), q),
            compiled,
        )
        for name, budget, q, rows in tasks
    )
    results = Parallel(n_jobs=jobs, return_as="generator")(jobs_iter)
    # One table from the tasks' columns: a frame per task and their concatenation cost
    # more than the walks of the small budgets; the label columns are made categorical
    # (sorted_categorical) and the sequences text (text_column) from the tasks' distinct ones.
    sequences, ids, counts, used, seconds = [], [], [], [], np.array(setup.graph.seconds)
    for distinct, policy_ids, uses in progress(results, total=len(tasks), desc="policies"):
        ids.append(policy_ids + len(sequences))
        sequences += distinct
        counts.append(uses)
        used.append(uses @ seconds)
    names, task_budgets, predicates, _ = zip(*tasks)
    per_task = repetitions * n_objects
    task = np.repeat(np.arange(len(tasks)), per_task)
    counts = np.concatenate(counts)
    frame = pd.DataFrame(
        {
            "variant": sorted_categorical([variant], np.zeros(len(task), dtype=np.intp)),
            "estimator": sorted_categorical(names, task),
            "budget": np.repeat(task_budgets, per_task),
            "predicate": sorted_categorical(predicates, task),
            "repetition": np.tile(np.repeat(np.arange(repetitions), n_objects).astype(np.int16), len(tasks)),
            "object": np.tile(np.tile(setup.unexplored, repetitions).astype(np.int16), len(tasks)),
            # Text, not categories: the 1.8 million distinct sequences of exp2 took 7.5 of
            # the table's 9.5 s to write and 12 s to read as categories.
            POLICY: text_column(sequences, np.concatenate(ids)),
            "seconds": np.concatenate(used),
        }
    )
    for i, b in enumerate(behaviors):
        frame[f"n_{b}"] = counts[:, i]
    return frame  # its label columns made categorical above


def concat(tables: list[pd.DataFrame]) -> pd.DataFrame:
    """Policy tables one after the other, their label columns categorical with sorted
    categories: those ``astype("category")`` gives the concatenation (pd.concat turns
    categoricals of different categories into text; the union of the categories is
    recoded instead)."""
    from pandas.api.types import union_categoricals

    if len(tables) == 1:
        return tables[0]
    return pd.DataFrame(
        {
            c: union_categoricals([t[c] for t in tables], sort_categories=True)
            if c in TEXT_COLUMNS
            else pd.concat([t[c] for t in tables], ignore_index=True)
            for c in tables[0].columns
        }
    )


def run(protocol, surrogate: dict[str, pd.DataFrame], jobs: int) -> pd.DataFrame:
    """The policy table of a budget protocol: its own policies at every budget and its
    ablation variants' at the paper's budgets, on the fixed split or on each seeded one."""
    c = protocol.config

    def step(setup, variants, seed, surrogate):
        values = surrogate["behavior_values"]
        tables = [sample_policies(setup, values, protocol.budgets, c["repetitions"], c["n_walks"], seed, jobs)]
        for variant, (variant_setup, budgets) in variants.items():
            mine = values[values["estimator"].isin(protocol.ablation_estimators)]
            tables.append(
                sample_policies(variant_setup, mine, budgets, c["repetitions"], c["n_walks"], seed, jobs, variant)
            )
        return {"policies": concat(tables)}

    def each(parts: list[dict[str, pd.DataFrame]]) -> dict[str, pd.DataFrame]:
        return {"policies": concat([p["policies"] for p in parts])}

    return protocol.each_split(step, surrogate, concat=each)["policies"]


def describe(policies: pd.DataFrame) -> tuple[str, dict]:
    """A line about the sampled policies for the stage's log, and metrics to track."""
    policies = policies[policies["variant"] == BASE] if "variant" in policies else policies
    empty = policies.groupby("budget")["seconds"].apply(lambda s: int((s == 0).sum()))
    used = policies.groupby("budget")["seconds"].mean()
    text = (
        "\n  mean seconds used: "
        + ", ".join(f"{b:g} s budget: {s:.1f}" for b, s in used.items())
        + "; empty policies (budget below every behavior): "
        + ", ".join(f"{b:g}: {n}" for b, n in empty.items())
    )
    return text, {"empty_policies": {f"{b:g}": int(n) for b, n in empty.items()}}
