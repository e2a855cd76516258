"""Stage policies of the budget kind: one exploration policy per (estimator, budget,
predicate, repetition, held-out object), drawn by the policy sampler (method.policies)
with the behavior values of its repetition and object."""

from __future__ import annotations

import numpy as np
import pandas as pd
from joblib import Parallel, delayed

from guided_exploration.common.progress import progress
from guided_exploration.common.seeding import task_rng
from guided_exploration.method.policies import choose_policies_counted, compiled_for
from guided_exploration.protocols.budget.setup import BASE, Setup, check_protocol


def _value_rows(values: pd.DataFrame, behaviors: list[str], repetitions: int, objects: np.ndarray) -> np.ndarray:
    """[repetition x object, behavior] values of one (estimator, predicate), in the
    policy table's row order (repetition-major); a row with repetition or object -1
    serves every repetition or object."""
    if "object" not in values:
        values = values.assign(object=-1)
    table = values.set_index(["repetition", "object", "behavior"])["value"].unstack("behavior")[behaviors]
    reps = table.index.get_level_values("repetition").unique()
    objs = table.index.get_level_values("object").unique()
    r = np.full(repetitions, -1) if list(reps) == [-1] else np.arange(repetitions)
    o = np.full(len(objects), -1) if list(objs) == [-1] else np.asarray(objects)
    rows = table.reindex(pd.MultiIndex.from_arrays([np.repeat(r, len(o)), np.tile(o, len(r))])).to_numpy()
    if np.isnan(rows).any():
        raise ValueError("behavior values miss a repetition or a held-out object")
    return rows


def _policy_task(graph, rows: np.ndarray, budget: float, n_walks: int, seed: int, key: tuple, compiled: bool):
    rng = task_rng(seed, "policy", *key)
    return choose_policies_counted(graph, rows, budget, rng, len(rows), n_walks, text=True, compiled=compiled)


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
    tasks = [
        (name, float(budget), q, _value_rows(group, behaviors, repetitions, setup.unexplored))
        for (name, q), group in values.groupby(["estimator", "predicate"], sort=False)
        for budget in budgets
    ]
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
    # more than the walks of the small budgets.
    sequences, counts, used, seconds = [], [], [], np.array(setup.graph.seconds)
    for text, uses in progress(results, total=len(tasks), desc="policies"):
        sequences += text
        counts.append(uses)
        used.append(uses @ seconds)
    names, task_budgets, predicates, _ = zip(*tasks)
    per_task = repetitions * n_objects
    counts = np.concatenate(counts)
    frame = pd.DataFrame(
        {
            "variant": variant,
            "estimator": np.repeat(names, per_task),
            "budget": np.repeat(task_budgets, per_task),
            "predicate": np.repeat(predicates, per_task),
            "repetition": np.tile(np.repeat(np.arange(repetitions), n_objects).astype(np.int16), len(tasks)),
            "object": np.tile(np.tile(setup.unexplored, repetitions).astype(np.int16), len(tasks)),
            "policy": sequences,
            "seconds": np.concatenate(used),
        }
    )
    for i, b in enumerate(behaviors):
        frame[f"n_{b}"] = counts[:, i]
    return categorical(frame)


def categorical(policies: pd.DataFrame) -> pd.DataFrame:
    """The policy table's text columns as categories (concatenated tables' categories
    differ and come out as strings, so each is rebuilt from them; a column already
    categorical is left as it is)."""
    for column in ("variant", "estimator", "predicate", "policy"):
        if not isinstance(policies[column].dtype, pd.CategoricalDtype):
            policies[column] = policies[column].astype("category")
    return policies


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
        return {"policies": tables[0] if len(tables) == 1 else categorical(pd.concat(tables, ignore_index=True))}

    policies = protocol.each_split(step, surrogate)["policies"]
    return categorical(policies) if protocol.splits else policies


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
