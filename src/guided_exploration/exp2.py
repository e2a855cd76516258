"""Experiment 2 end to end, as pure functions over tables: known and test predicates,
surrogate values per estimator, sampled policies, evaluation, and the summary metrics.
The stage scripts call these; ``make bench`` times them."""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
import pandas as pd
from joblib import Parallel, delayed

from . import scoring
from .classifiers import ClassifierSpec
from .datasets import EXPLORED, UNEXPLORED, Dataset
from .errors import DataError
from .evaluation import decisions, fold_tables
from .policies import BehaviorGraph, choose_policies, task_rng
from .progress import progress
from .reliability import label_vector, reliability_weights
from .surrogate import ESTIMATORS, VALUES, SurrogateInputs, behavior_values, behavior_weights, make_estimator


def n_jobs(configured: int | None = None) -> int:
    """Worker processes: GUIDED_EXPLORATION_JOBS, else ``configured`` (a protocol's
    ``jobs``), else every core. Results do not depend on it."""
    return int(os.environ.get("GUIDED_EXPLORATION_JOBS") or configured or os.cpu_count() or 1)


@dataclass(frozen=True)
class Setup:
    """What the protocol fixes before any estimator runs."""

    ds: Dataset
    explored: np.ndarray
    unexplored: np.ndarray
    known: list[str]
    test: list[str]
    context_behavior: pd.Series  # enabled context -> behavior
    graph: BehaviorGraph

    @classmethod
    def of(cls, ds: Dataset, predicates: list[str] | None = None) -> Setup:
        objects = ds.objects
        table = ds.predicates
        test = list(table.loc[table["test"], "predicate"])
        if predicates:
            unknown = sorted(set(predicates) - set(test))
            if unknown:
                raise DataError("params.yaml", f"protocol.exp2.predicates: {unknown[0]!r} is not a test predicate of {ds.name}")
            test = [p for p in test if p in set(predicates)]
        contexts = ds.contexts[ds.contexts["enabled"]]
        return cls(
            ds=ds,
            explored=objects.loc[objects["split"] == EXPLORED, "object"].to_numpy(),
            unexplored=objects.loc[objects["split"] == UNEXPLORED, "object"].to_numpy(),
            known=list(table.loc[table["known"], "predicate"]),
            test=test,
            context_behavior=contexts.set_index("context")["behavior"],
            graph=BehaviorGraph.from_tables(ds.behaviors, ds.transitions, ds.initial_state, ds.max_uses),
        )

    @property
    def behaviors(self) -> list[str]:
        return list(self.graph.behaviors)

    def cubes(self) -> dict[str, np.ndarray]:
        """O_U observations per enabled context, [object, trial, dimension]."""
        return {c: self.ds.observations[c].cube(self.unexplored) for c in self.context_behavior.index}


# contexts ------------------------------------------------------------------------------
def context_weights(setup: Setup, spec: ClassifierSpec, jobs: int = 1) -> pd.DataFrame:
    """Long table [predicate, context, weight, objects]: w_{p,c} of the known predicates
    on O_E and, for the oracle, the test predicates' kappas on O_U."""
    parts = []
    for name, predicates, objects in (
        (EXPLORED, setup.known, setup.explored),
        (UNEXPLORED, setup.test, setup.unexplored),
    ):
        wide = reliability_weights(setup.ds, predicates, objects, spec, n_jobs=jobs)
        parts.append(wide.reset_index().melt(id_vars="predicate", var_name="context", value_name="weight").assign(objects=name))
    return pd.concat(parts, ignore_index=True)


def wide(weights: pd.DataFrame, objects: str) -> pd.DataFrame:
    part = weights[weights["objects"] == objects]
    return part.pivot(index="predicate", columns="context", values="weight")


# surrogate -----------------------------------------------------------------------------
ANNOTATION_ESTIMATORS = ("ba", "ba+lex")


def check_estimators(names: list[str], k, epsilon, value) -> None:
    """The estimator config, checked before any work: errors name the parameter."""
    unknown = [n for n in names if n not in ESTIMATORS]
    if unknown:
        raise DataError("params.yaml", f"estimator.names: unknown estimator {unknown[0]!r}; known: {', '.join(ESTIMATORS)}")
    if not names:
        raise DataError("params.yaml", "estimator.names is empty")
    if isinstance(k, bool) or not isinstance(k, int) or k < 1:
        raise DataError("params.yaml", f"estimator.k must be an integer >= 1, got {k!r}")
    if not isinstance(epsilon, (int, float)) or epsilon < 0:
        raise DataError("params.yaml", f"estimator.epsilon must be a number >= 0, got {epsilon!r}")
    if value not in VALUES:
        raise DataError("params.yaml", f"estimator.value must be one of {', '.join(VALUES)}, got {value!r}")


def surrogate_values(
    setup: Setup,
    weights: pd.DataFrame,
    similarity: pd.DataFrame | None,
    estimators: list[str],
    k: int,
    epsilon: float,
    value: str,
    repetitions: int,
    seed: int,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Per estimator and test predicate q: the context weights w_{q,c} and the behavior
    weights and values v(b). Each q is left out of the known predicates. A stochastic
    estimator (random) draws one set per repetition (``repetition`` column; -1 otherwise).
    Returns (context table, behavior table)."""
    annotations = setup.ds.behavior_annotations
    check_estimators(estimators, k, epsilon, value)
    if annotations is None:
        # A dataset without behavior annotations simply has no ba estimators.
        estimators = [e for e in estimators if e not in ANNOTATION_ESTIMATORS]
    known = wide(weights, EXPLORED)
    inputs_all = SurrogateInputs.from_tables(
        setup.ds.contexts, annotations, similarity=similarity, oracle_weights=wide(weights, UNEXPLORED)
    )
    seconds = setup.ds.behaviors.set_index("behavior")["seconds"]
    context_rows, behavior_rows = [], []
    for name in progress(estimators, desc="surrogate estimators"):
        params = {"k": k} if name in ("lex", "ba+lex") else {}
        for q in setup.test:
            inputs = SurrogateInputs(
                inputs_all.context_behavior,
                known_weights=known.drop(index=q, errors="ignore"),
                similarity=similarity,
                annotations=inputs_all.annotations,
                oracle_weights=inputs_all.oracle_weights,
            )
            estimator = make_estimator(name, **params).fit(inputs)
            draws = range(repetitions) if estimator.stochastic else [-1]
            for r in draws:
                rng = task_rng(seed, "surrogate", name, q, r)
                w = estimator.context_weights(q, rng)
                wb = behavior_weights(w, inputs.context_behavior)
                v = behavior_values(wb, seconds, epsilon, value)
                fallback = estimator.falls_back(q)
                context_rows.append(pd.DataFrame({"estimator": name, "predicate": q, "repetition": r, "context": w.index, "weight": w.to_numpy(), "fallback": fallback}))
                behavior_rows.append(pd.DataFrame({"estimator": name, "predicate": q, "repetition": r, "behavior": wb.index, "weight": wb.to_numpy(), "value": v[wb.index].to_numpy(), "fallback": fallback}))
    return pd.concat(context_rows, ignore_index=True), pd.concat(behavior_rows, ignore_index=True)


# policies ------------------------------------------------------------------------------
def check_protocol(budgets, repetitions, n_walks) -> None:
    if not budgets or not all(isinstance(b, (int, float)) and not isinstance(b, bool) and b >= 0 for b in budgets):
        raise DataError("params.yaml", f"protocol.exp2.budgets must be numbers of seconds >= 0, got {budgets!r}")
    for key, number in (("repetitions", repetitions), ("n_walks", n_walks)):
        if isinstance(number, bool) or not isinstance(number, int) or number < 1:
            raise DataError("params.yaml", f"protocol.exp2.{key} must be an integer >= 1, got {number!r}")


def _value_rows(values: pd.DataFrame, behaviors: list[str], repetitions: int) -> np.ndarray:
    """[repetition, behavior] values of one (estimator, predicate)."""
    table = values.pivot(index="repetition", columns="behavior", values="value")[behaviors]
    if list(table.index) == [-1]:
        return np.repeat(table.to_numpy(), repetitions, axis=0)
    return table.loc[range(repetitions)].to_numpy()


def _policy_task(graph, rows: np.ndarray, budget: float, n_objects: int, n_walks: int, seed: int, key: tuple):
    per_policy = np.repeat(rows, n_objects, axis=0)
    chosen = choose_policies(graph, per_policy, budget, task_rng(seed, "policy", *key), len(per_policy), n_walks)
    counts = np.array([[p.count(b) for b in graph.behaviors] for p in chosen], dtype=np.int8)
    return [",".join(p) for p in chosen], counts


def sample_policies(
    setup: Setup, values: pd.DataFrame, budgets: list[float], repetitions: int, n_walks: int, seed: int, jobs: int = 1
) -> pd.DataFrame:
    """One policy per (estimator, budget, predicate, repetition, held-out object). Each
    (estimator, budget, predicate) is one task with its own Generator from the task key.

    A budget below the cheapest behavior gives the empty policy: nothing is explored,
    every weight is 0 and every decision negative (Eq. 1's tie rule); the policies
    stage counts such policies."""
    check_protocol(budgets, repetitions, n_walks)
    behaviors, n_objects = setup.behaviors, len(setup.unexplored)
    tasks = [
        (name, float(budget), q, _value_rows(group, behaviors, repetitions))
        for (name, q), group in values.groupby(["estimator", "predicate"], sort=False)
        for budget in budgets
    ]
    jobs_iter = (
        delayed(_policy_task)(setup.graph, rows, budget, n_objects, n_walks, seed, (name, repr(budget), q))
        for name, budget, q, rows in tasks
    )
    results = Parallel(n_jobs=jobs, return_as="generator")(jobs_iter)
    frames = []
    seconds = np.array(setup.graph.seconds)
    for (name, budget, q, _), (sequences, counts) in zip(tasks, progress(results, total=len(tasks), desc="policies")):
        frame = pd.DataFrame(
            {
                "estimator": name,
                "budget": budget,
                "predicate": q,
                "repetition": np.repeat(np.arange(repetitions), n_objects).astype(np.int16),
                "object": np.tile(setup.unexplored, repetitions).astype(np.int16),
                "policy": sequences,
                "seconds": counts @ seconds,
            }
        )
        for i, b in enumerate(behaviors):
            frame[f"n_{b}"] = counts[:, i]
        frames.append(frame)
    table = pd.concat(frames, ignore_index=True)
    for column in ("estimator", "predicate", "policy"):
        table[column] = table[column].astype("category")
    return table


# evaluate ------------------------------------------------------------------------------
def policy_counts(policies: pd.DataFrame, behaviors: list[str]) -> np.ndarray:
    return policies[[f"n_{b}" for b in behaviors]].to_numpy(np.int64)


def _evaluate_task(cubes, labels, spec, counts: np.ndarray, context_behavior: np.ndarray):
    tables = fold_tables(cubes, labels, spec)
    return decisions(tables, counts, context_behavior, spec.combine, spec.combine_param)


def evaluate(setup: Setup, policies: pd.DataFrame, spec: ClassifierSpec, jobs: int = 1) -> pd.DataFrame:
    """Decisions for every policy row (one per held-out object), with the truth."""
    cubes = setup.cubes()
    behaviors = setup.behaviors
    context_behavior = np.array([behaviors.index(b) for b in setup.context_behavior])
    n_objects = len(setup.unexplored)
    # Rows keep the object order of setup.unexplored within each repetition (a stable sort).
    order = policies.sort_values(["predicate", "estimator", "budget", "repetition"], kind="stable")
    groups = [(q, part) for q, part in order.groupby("predicate", sort=False, observed=True)]
    jobs_iter = (
        delayed(_evaluate_task)(
            cubes,
            label_vector(setup.ds, q, setup.unexplored),
            spec,
            policy_counts(part, behaviors).reshape(-1, n_objects, len(behaviors)),
            context_behavior,
        )
        for q, part in groups
    )
    results = Parallel(n_jobs=jobs, return_as="generator")(jobs_iter)
    frames = []
    for (q, part), decided in zip(groups, progress(results, total=len(groups), desc="evaluate")):
        truth = np.tile(label_vector(setup.ds, q, setup.unexplored), len(part) // n_objects)
        frames.append(
            part[["estimator", "budget", "predicate", "repetition", "object"]].assign(
                decision=decided.reshape(-1), label=truth
            )
        )
    return pd.concat(frames, ignore_index=True)


TRIAL = ["estimator", "budget", "predicate", "repetition"]


def scores(decided: pd.DataFrame) -> pd.DataFrame:
    """Per (estimator, budget, predicate, repetition): the confusion matrix over the
    held-out objects, Cohen's kappa, the authors' formula, accuracy and F1."""
    return scoring.scores(decided, TRIAL)


def per_predicate(per_repetition: pd.DataFrame) -> pd.DataFrame:
    """Per (estimator, budget, predicate): means over the repetitions and the std of kappa."""
    return scoring.per_predicate(per_repetition, TRIAL[:3], "repetition")


def summary(predicates: pd.DataFrame) -> dict:
    """metrics.json from the :func:`per_predicate` table: {estimator: {budget: {kappa,
    kappa_spread, kappa_reference, accuracy, f1, n_predicates, repetitions}}}."""
    metrics: dict = {}
    for (name, budget), group in predicates.groupby(["estimator", "budget"], observed=True, sort=False):
        metrics.setdefault(str(name), {})[f"{budget:g}"] = scoring.cell(group)
    return metrics


def plot_rows(metrics: dict) -> pd.DataFrame:
    """The metrics as a long CSV series for DVC plots: estimator, budget, kappa, spread."""
    rows = [
        {"estimator": name, "budget": float(budget), **{k: cell[k] for k in ("kappa", "kappa_spread", "kappa_reference")}}
        for name, budgets in metrics.items()
        for budget, cell in budgets.items()
    ]
    return pd.DataFrame(rows)


def summary_markdown(metrics: dict, value: str) -> str:
    budgets = sorted({b for cells in metrics.values() for b in cells}, key=float)
    head = "| estimator | " + " | ".join(f"{b} s: kappa (spread) / reference" for b in budgets) + " |"
    lines = [
        "# Experiment 2: Cohen's kappa by estimator and budget",
        "",
        f"Behavior values: `{value}`. kappa = Cohen's kappa averaged over predicates (spread: the",
        "per-predicate std over repetitions, averaged); reference = the authors' formula",
        "(acc - 1/n)/(1 - 1/n), only to compare with the published figure.",
        "",
        head,
        "|---|" + "---|" * len(budgets),
    ]
    for name, cells in metrics.items():
        row = [f"{cells[b]['kappa']:.3f} ({cells[b]['kappa_spread']:.3f}) / {cells[b]['kappa_reference']:.3f}" for b in budgets]
        lines.append(f"| {name} | " + " | ".join(row) + " |")
    any_cell = next(iter(next(iter(metrics.values())).values()))
    lines += ["", f"{any_cell['n_predicates']} test predicates, {any_cell['repetitions']} repetitions."]
    return "\n".join(lines) + "\n"
