"""The surrogate stage's tables: per estimator and novel predicate q, the context weights
w_{q,c} and the behavior weights and values v(b) (Eq. 3-6), for the budget kind
(:func:`surrogate_values`) and the count kind (:func:`behavior_value_table`)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from guided_exploration.common.progress import progress
from guided_exploration.common.seeding import task_rng
from guided_exploration.datasets import EXPLORED, UNEXPLORED, Dataset
from guided_exploration.method.reliability import behavior_kappas
from guided_exploration.method.surrogate.base import (
    ESTIMATORS,
    SurrogateInputs,
    aligned,
    behavior_value_rows,
    behavior_weight_rows,
    build,
    check_estimators,
    long_table,
    make_estimator,
)


def wide(weights: pd.DataFrame, objects: str) -> pd.DataFrame:
    part = weights[weights["objects"] == objects]
    return part.pivot(index="predicate", columns="context", values="weight")


# surrogate -----------------------------------------------------------------------------
def _weights(estimator, q: str, rng, obj: int) -> pd.Series:
    return estimator.context_weights(q, rng, obj) if estimator.per_object else estimator.context_weights(q, rng)


def _by_object(heldout: pd.DataFrame | None) -> pd.DataFrame | None:
    """The heldout table as (predicate, object) x context weights."""
    if heldout is None:
        return None
    return heldout.set_index(["predicate", "object", "context"])["weight"].unstack("context")


def surrogate_values(
    setup,
    weights: pd.DataFrame,
    similarity: pd.DataFrame | None,
    estimators: list[str],
    k: int,
    epsilon: float,
    value: str,
    repetitions: int,
    seed: int,
    heldout: pd.DataFrame | None = None,
    behavior_similarity: pd.DataFrame | None = None,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Per estimator and test predicate q: the context weights w_{q,c} and the behavior
    weights and values v(b). Each q is left out of the known predicates. A stochastic
    estimator (random) draws one set per repetition (``repetition`` column; -1 otherwise);
    a per-object one (oracle, from ``heldout``: :func:`heldout_weights`) one set per
    held-out object (``object`` column; -1 otherwise).

    The setup's fidelity mode decides w_(q,b) (fidelity.py): ``paper`` carries the known
    predicates' behavior-level kappas (reliability.behavior_kappas) to q with the same
    estimator, ``authors`` sums q's context weights per behavior; both normalise over
    behaviors (uniform when all are 0); an estimator ``behavior_from_contexts`` (norms)
    sums its context weights in both. ``behavior_similarity``: predicate x behavior, the
    cosine of word and behavior description (``text``, ``text+lex``); the modality norms
    come from the dataset. Returns (context table, behavior table)."""
    annotations = setup.ds.behavior_annotations
    check_estimators(estimators, k, epsilon, value)
    fidelity = setup.fidelity
    value = fidelity.value(value)
    similarity = fidelity.similarity(similarity)
    if heldout is None and any(ESTIMATORS[e].per_object for e in estimators):
        raise ValueError(
            "the oracle needs the held-out weights (protocols.budget.contexts.heldout_weights, "
            "contexts/heldout.parquet)"
        )
    context_behavior = setup.context_behavior
    inputs_all = SurrogateInputs.from_tables(
        setup.ds.contexts,
        annotations,
        similarity=similarity,
        known_weights=wide(weights, EXPLORED),
        oracle_weights=wide(weights, UNEXPLORED),
        heldout_weights=_by_object(heldout),
        norms=modality_norms(setup.ds),
        behavior_similarity=behavior_similarity,
    )
    levels = {"context": inputs_all}
    if fidelity.behavior_level:
        behaviors = pd.unique(context_behavior)
        levels["behavior"] = replace(
            inputs_all,
            context_behavior=pd.Series(behaviors, index=pd.Index(behaviors, name="context"), name="behavior"),
            known_weights=behavior_kappas(weights[weights["objects"] == EXPLORED], context_behavior, ["predicate"]),
            oracle_weights=behavior_kappas(weights[weights["objects"] == UNEXPLORED], context_behavior, ["predicate"]),
            heldout_weights=None
            if heldout is None
            else behavior_kappas(heldout, context_behavior, ["predicate", "object"]),
        )
    seconds = setup.seconds
    groupings = {level: inputs.context_behavior for level, inputs in levels.items()}
    # Per (estimator, q, repetition, object): its keys, fallback, and the weights with their
    # labels; the behavior weights and values of all of them at once after (one table per
    # level of the context weights they sum), then one table of each (surrogate.long_table).
    context_rows, behavior_sets = [], []
    for name in progress(estimators, desc="surrogate estimators"):
        settings = {"k": k, "ties": fidelity.ties, "share": fidelity.annotation_share}
        for q in setup.test:
            by_contexts = ESTIMATORS[name].behavior_from_contexts
            fitted = {
                level: build(name, settings).fit(
                    replace(inputs, known_weights=inputs.known_weights.drop(index=q, errors="ignore"))
                )
                for level, inputs in levels.items()
                if level == "context" or not by_contexts
            }
            estimator = fitted["context"]
            draws = range(repetitions) if estimator.stochastic else [-1]
            objects = estimator.objects(q) if estimator.per_object else [-1]
            fallback = estimator.falls_back(q)
            for r in draws:
                rng = task_rng(seed, "surrogate", name, q, r)
                for o in objects:
                    w = _weights(estimator, q, rng, o)
                    if fidelity.behavior_level and not by_contexts:
                        level, summed = "behavior", _weights(fitted["behavior"], q, rng, o)
                    elif by_contexts and fallback and fidelity.behavior_level:
                        # Uniform over the behaviors, as a fallback at the behavior level is.
                        level, summed = "context", w * 0.0
                    else:
                        level, summed = "context", w
                    keys = (name, q, r, o, fallback)
                    context_rows.append((keys, w.index, {"weight": w.to_numpy()}))
                    behavior_sets.append((keys, level, aligned(summed, groupings[level])))
    behavior_rows = [None] * len(behavior_sets)
    for level, grouping in groupings.items():
        mine = [i for i, (_, at, _) in enumerate(behavior_sets) if at == level]
        if not mine:
            continue
        wb, behaviors = behavior_weight_rows(np.stack([behavior_sets[i][2] for i in mine]), grouping)
        v = behavior_value_rows(wb, behaviors, seconds, epsilon, value)
        for row, i in enumerate(mine):
            behavior_rows[i] = (behavior_sets[i][0], behaviors, {"weight": wb[row], "value": v[row]})
    return _long(context_rows, "context"), _long(behavior_rows, "behavior")


def _long(cases: list, label: str) -> pd.DataFrame:
    """[estimator, predicate, repetition, object, ``label``, <values>, fallback]."""
    table = long_table(cases, ("estimator", "predicate", "repetition", "object", "fallback"), label)
    table["fallback"] = table.pop("fallback")
    return table


def modality_norms(ds: Dataset) -> pd.DataFrame | None:
    """The dataset's modality norms as word x modality (SurrogateInputs.norms), or None."""
    if ds.modality_norms is None:
        return None
    return ds.modality_norms.set_index("word")


def behavior_value_table(
    setup,
    weights: pd.DataFrame,
    similarities: dict[str, pd.DataFrame],
    estimators: list[str],
    settings: dict,
    extras: dict | None = None,
) -> pd.DataFrame:
    """v(b) per (estimator, repetition, q) for each of ``estimators``: those that read a
    word embedding once per embedding in ``similarities`` (the first is the pipeline's
    own and keeps the plain name, the others are ``<name>[<embedding>]``), ``oracle`` from
    q's own weights on the explored objects (its training objects), ``oracle_upper`` from
    q's kappas on the test objects (an upper bound), ``random`` equal values. ``settings``:
    the estimator config (k, epsilon, value). ``extras``: further SurrogateInputs fields
    (context_modality, norms, behavior_similarity) for the estimators that read them;
    prior reads the known weights only, lex_all the embedding as lex does."""
    seconds = setup.ds.behaviors.set_index("behavior")["seconds"]
    # Per (label, repetition, q): the context weights to sum over behaviors (None: random's
    # equal behavior weights); the behavior weights and values of all of them at once after.
    sets: list[tuple[tuple, np.ndarray | None]] = []
    for repetition, part in progress(weights.groupby("repetition"), total=setup.repetitions, desc="surrogate values"):
        explored = part[part["objects"] == "explored"].pivot(index="predicate", columns="context", values="weight")
        test = part[part["objects"] == "test"].pivot(index="predicate", columns="context", values="weight")
        for q in setup.predicates:
            known = explored.drop(index=q)
            found: dict[str, np.ndarray | None] = {}
            for name in estimators:
                if name == "random":
                    found[name] = None
                elif name in ("oracle", "oracle_upper"):
                    # Both read q's measured weights from a frame (the estimator that does so is
                    # oracle_upper's): on the explored objects (oracle) or the test ones (upper bound).
                    own = explored if name == "oracle" else test
                    oracle = make_estimator("oracle_upper").fit(
                        SurrogateInputs(setup.context_behavior, oracle_weights=own)
                    )
                    found[name] = aligned(oracle.context_weights(q), setup.context_behavior)
                else:
                    lexical = "similarity" in ESTIMATORS[name].needs
                    for i, (backend, cosines) in enumerate(similarities.items() if lexical else [(None, None)]):
                        inputs = SurrogateInputs(
                            setup.context_behavior, known_weights=known, similarity=cosines, **(extras or {})
                        )
                        estimator = build(name, settings).fit(inputs)
                        label = name if i == 0 else f"{name}[{backend}]"
                        found[label] = aligned(estimator.context_weights(q), setup.context_behavior)
            sets += [((label, repetition, q), row) for label, row in found.items()]
    # random's equal weights over the dataset's behaviors; the others' summed over their
    # contexts' behaviors, all sets at once.
    epsilon, value = settings["epsilon"], settings["value"]
    equal = pd.Index(setup.behaviors, name="behavior")
    uniform = np.full((1, len(equal)), 1.0 / len(equal))
    random = {"weight": uniform[0], "value": behavior_value_rows(uniform, equal, seconds, epsilon, value)[0]}
    rows, summed = [row for _, row in sets if row is not None], iter(())
    if rows:
        wb, behaviors = behavior_weight_rows(np.stack(rows), setup.context_behavior)
        summed = zip(wb, behavior_value_rows(wb, behaviors, seconds, epsilon, value))
    cases = [
        (keys, equal, random) if row is None else (keys, behaviors, dict(zip(("weight", "value"), next(summed))))
        for keys, row in sets
    ]
    return long_table(cases, ("estimator", "repetition", "predicate"), "behavior")
