"""Stage evaluate of the budget kind: every policy's decisions on its held-out object
(method.evaluation), the adaptive rules' at test time (beyond.adaptive), the no-skill
majority, and the per-trial and per-predicate scores."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd
from joblib import Parallel, delayed

from guided_exploration.beyond import adaptive
from guided_exploration.common.arrays import text_column
from guided_exploration.common.progress import progress
from guided_exploration.method.classifiers import ClassifierSpec
from guided_exploration.method.decision import sign, transform_weights
from guided_exploration.method.evaluation import votes
from guided_exploration.method.fits import SideFits, side_fits
from guided_exploration.method.reliability import COUNTS, label_vector
from guided_exploration.protocols import splits
from guided_exploration.protocols.budget import fits
from guided_exploration.protocols.budget.setup import BASE, Setup
from guided_exploration.results import scoring


# evaluate ------------------------------------------------------------------------------
def policy_counts(policies: pd.DataFrame, behaviors: list[str]) -> np.ndarray:
    return policies[[f"n_{b}" for b in behaviors]].to_numpy(np.int64)


def _explore_task(
    tables, graph, spec, counts: np.ndarray, budgets: np.ndarray, context_behavior: np.ndarray
) -> adaptive.Explored:
    """The adaptive rules on trials ``counts`` [trial, object, behavior] (the training
    policies) of one predicate, from the evaluator's tables."""
    n_trials, n_objects, _ = counts.shape
    flat = counts.reshape(-1, counts.shape[2])
    objects = np.tile(np.arange(n_objects), n_trials)
    trained = np.minimum(flat, tables.n_trials)
    n = trained[:, context_behavior]  # [trial, context]
    c = np.arange(len(context_behavior))[None, :]
    weights = transform_weights(tables.nested_kappa[c, n, objects[:, None]], spec.combine, spec.combine_param)
    predictions = tables.outer_predictions[c, n, objects[:, None]]
    return adaptive.explore(graph, context_behavior, weights, predictions, trained, np.repeat(budgets, n_objects))


def _evaluate_task(side: SideFits, spec, counts: np.ndarray, context_behavior: np.ndarray, metric: str, explore=None):
    """One predicate's votes (and adaptive rules) from its fit-set side ``side``."""
    tables = side.fold_tables(side.predicates[0], metric)
    margin = votes(tables, counts, context_behavior, spec.combine, spec.combine_param)
    if explore is None:
        return margin, None
    graph, rows, budgets = explore
    return margin, _explore_task(tables, graph, spec, counts[rows], budgets, context_behavior)


def own_fits(
    setup: Setup, spec: ClassifierSpec, predicates: list[str], heldout: pd.DataFrame | None = None, jobs: int = 1
) -> SideFits:
    """The O_U side of ``predicates`` fit here, as a fit set holds it (method.fits.side_fits:
    a task per context, predicates of the same training labels sharing a fit); with
    ``heldout`` (the contexts stage's table) the nested counts with every observation,
    the largest of the nested fits, read from it (:func:`full_counts`)."""
    contexts = list(setup.context_behavior.index)
    n_trials = next(iter(setup.cubes().values())).shape[1]
    known = None
    if heldout is not None:
        held = dict(list(heldout.groupby("predicate", observed=True)))
        known = np.stack(
            [full_counts(held.get(q, heldout.iloc[:0]), q, contexts, setup.unexplored) for q in predicates]
        ).transpose(0, 1, 3, 2)  # [predicate, context, object, 4]
    return side_fits(
        setup.ds, spec, predicates, setup.unexplored, contexts, tuple(range(1, n_trials + 1)), jobs=jobs, known=known
    )


def _one(side: SideFits, predicate: str) -> SideFits:
    """``side`` with ``predicate`` only (what one task ships to a worker)."""
    i = side.index(predicate)
    return replace(
        side,
        predicates=(predicate,),
        labels=side.labels[i : i + 1],
        outer=side.outer[i : i + 1],
        nested=side.nested[i : i + 1],
    )


def full_counts(heldout: pd.DataFrame, predicate: str, contexts: list[str], objects: np.ndarray) -> np.ndarray:
    """[context, 4, object]: ``predicate``'s nested leave-one-object-out counts with every
    observation per held-out object, from the contexts stage's ``heldout`` table
    (contexts.heldout_weights: method.fits.nested_counts of the same O_U cubes and labels)."""
    part = heldout[heldout["predicate"] == predicate].set_index(["context", "object"])[COUNTS]
    table = part.reindex(pd.MultiIndex.from_product([contexts, objects]))
    if table.isna().to_numpy().any():
        missing = table.index[table.isna().any(axis=1)][0]
        raise ValueError(f"the held-out counts of {predicate!r} have no row for context and object {missing}")
    return table.to_numpy(np.int64).reshape(len(contexts), len(objects), len(COUNTS)).transpose(0, 2, 1)


KEYS = ["estimator", "budget", "predicate", "repetition", "object"]


def evaluate_all(
    setup: Setup,
    policies: pd.DataFrame,
    spec: ClassifierSpec,
    jobs: int = 1,
    majority: bool = True,
    rules: tuple[str, ...] = (),
    rule_budgets: list[float] | None = None,
    shared: SideFits | None = None,
    heldout: pd.DataFrame | None = None,
) -> dict[str, pd.DataFrame]:
    """Decisions for every policy row (one per held-out object), with their ``margin`` (the
    Eq. 1 vote whose sign each is, float32; the adaptive rules' own, adaptive.Explored)
    and the truth; the nested weights with the setup's fidelity metric. ``decisions``: the protocol's own
    rows (``variant`` base) and, with ``majority``, the no-skill baseline's rows
    (:func:`majority_rows`); ``variants``: the ablation variants' rows; ``adaptive``: for
    each of ``rules`` (adaptive.RULES), the base rows' training policies explored
    adaptively at test time (at ``rule_budgets`` only, when given), with the ``seconds``
    spent per object, the vote (``margin``) and whether every training-fold weight was 0
    (``unweighted``). One evaluator table per predicate serves them all; with ``shared``
    (a fit set's O_U side, protocols.fits) the tables are read from it, not fit; else
    they are fit here first (:func:`own_fits`, with ``heldout``)."""
    behaviors = setup.behaviors
    context_behavior = np.array([behaviors.index(b) for b in setup.context_behavior])
    n_objects = len(setup.unexplored)
    if "variant" not in policies:
        policies = policies.assign(variant=BASE)
    # Rows keep the object order of setup.unexplored within each repetition (a stable sort).
    order = policies.sort_values(["predicate", "variant", "estimator", "budget", "repetition"], kind="stable")
    groups = [(q, part) for q, part in order.groupby("predicate", sort=False, observed=True)]
    if shared is None:
        shared = own_fits(setup, spec, [q for q, _ in groups], heldout, jobs)

    def explore(part: pd.DataFrame):
        if not rules:
            return None
        rows = (part["variant"] == BASE).to_numpy()[::n_objects].copy()
        if rule_budgets is not None:
            rows &= part["budget"].isin(rule_budgets).to_numpy()[::n_objects]
        return setup.graph, rows, part["budget"].to_numpy()[::n_objects][rows]

    jobs_iter = (
        delayed(_evaluate_task)(
            _one(shared, q),
            spec,
            policy_counts(part, behaviors).reshape(-1, n_objects, len(behaviors)),
            context_behavior,
            setup.fidelity.weight_metric,
            explore(part),
        )
        for q, part in groups
    )
    results = Parallel(n_jobs=jobs, return_as="generator")(jobs_iter)
    frames, variant_frames, adaptive_frames = [], [], []
    for (q, part), (margin, explored) in zip(groups, progress(results, total=len(groups), desc="evaluate")):
        truth = np.tile(label_vector(setup.ds, q, setup.unexplored), len(part) // n_objects)
        margin = margin.reshape(-1)
        rows = part[["variant", *KEYS]].assign(decision=sign(margin), margin=margin.astype(np.float32), label=truth)
        base = (rows["variant"] == BASE).to_numpy()  # on the codes: a categorical's text costs seconds
        frames.append(rows[base].drop(columns="variant"))
        variant_frames.append(rows[~base])
        if explored is not None:
            explored_rows = (
                rows[base] if rule_budgets is None else rows[base & rows["budget"].isin(rule_budgets).to_numpy()]
            )
            for rule in rules:
                adaptive_frames.append(
                    explored_rows.drop(columns="variant").assign(
                        policy=rule,
                        decision=explored.decisions[rule],
                        seconds=explored.seconds[rule].astype(np.float32),
                        margin=explored.margins[rule].astype(np.float32),
                        unweighted=explored.unweighted,
                    )
                )
    out = {"decisions": _text_labels(frames), "variants": _text_labels(variant_frames)}
    if majority:
        budgets = sorted(policies.loc[policies["variant"] == BASE, "budget"].unique())
        out["decisions"] = pd.concat([out["decisions"], majority_rows(setup, budgets)], ignore_index=True)
    if rules:
        out["adaptive"] = _text_labels(adaptive_frames)
    return out


def _text_labels(frames: list[pd.DataFrame]) -> pd.DataFrame:
    """The frames one after the other, their estimator and predicate columns text (the
    policy table's categories, the same in every frame): made from the categories' text
    and codes, as ``astype(str)`` gives them (exp2's 7.4 million decisions: 3.7 s that way)."""
    table = pd.concat(frames, ignore_index=True)
    for column in ("estimator", "predicate"):
        values = table[column]
        if isinstance(values.dtype, pd.CategoricalDtype) and not values.isna().any():
            table[column] = text_column(list(values.cat.categories.astype(str)), values.cat.codes.to_numpy())
        else:
            table[column] = values.astype(str)
    return table


def evaluate(
    setup: Setup, policies: pd.DataFrame, spec: ClassifierSpec, jobs: int = 1, majority: bool = True
) -> pd.DataFrame:
    """The protocol's own decisions (:func:`evaluate_all`'s ``decisions``)."""
    return evaluate_all(setup, policies, spec, jobs, majority)["decisions"]


# The side tables of evaluate_all and the column that tells their rows apart.
SIDE_KEYS = {"variants": "variant", "adaptive": "policy"}


def side_per_predicate(decided: pd.DataFrame, key: str) -> pd.DataFrame:
    """A side table's :func:`per_predicate` rows per ``key`` (variant, policy) and, where
    the rows carry them (adaptive): the mean seconds spent per object, the share of
    trials that spend 0 s (``idle``), that have every training-fold weight 0
    (``unweighted``) and both (``idle_unweighted``); the AUC of the vote ``margin`` comes
    with the scores (scoring.scores)."""
    group = [key, *TRIAL[:3]]
    table = scoring.per_predicate(scoring.scores(decided, [key, *TRIAL]), group, "repetition")
    shares = {}
    if "seconds" in decided:
        shares["seconds"] = decided["seconds"]
        shares["idle"] = decided["seconds"] == 0
    if "unweighted" in decided:
        shares["unweighted"] = decided["unweighted"]
        shares["idle_unweighted"] = decided["unweighted"] & (decided["seconds"] == 0)
    if shares:
        means = decided[group].assign(**shares).groupby(group, observed=True, sort=False).mean()
        table = table.merge(means.reset_index(), on=group, how="left", validate="one_to_one")
    return table


def majority_rows(setup: Setup, budgets: list[float]) -> pd.DataFrame:
    """The ``majority`` rows: each held-out object of O_U decided by the majority label of
    the other 15 (no exploration, so the same at every budget; one repetition). It casts
    no vote: its ``margin`` is NaN, and so is its AUC (scoring.scores)."""
    n = len(setup.unexplored)
    folds = ~np.eye(n, dtype=bool)
    frames = []
    for q in setup.test:
        labels = label_vector(setup.ds, q, setup.unexplored)
        decided = scoring.majority_decisions(labels, folds)
        for budget in budgets:
            frames.append(
                pd.DataFrame(
                    {
                        "estimator": "majority",
                        "budget": float(budget),
                        "predicate": q,
                        "repetition": np.int16(0),
                        "object": setup.unexplored.astype(np.int16),
                        "decision": decided,
                        "margin": np.float32(np.nan),
                        "label": labels,
                    }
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


def run(protocol, tables: dict[str, pd.DataFrame], policies: pd.DataFrame, jobs: int) -> dict[str, pd.DataFrame]:
    """Every table the evaluate stage writes: ``decisions``, the side tables (``variants``,
    ``adaptive``) with their per-predicate scores, ``scores`` (per trial) and
    ``per_predicate``; with splits, each predicate's per-split means averaged over the
    splits where it is a test predicate (``splits``: how many)."""

    sides = None
    if not protocol.splits:
        sides = fits.for_setup(protocol.fits, protocol.setup, protocol.spec, protocol.name, explored=False)

    def step(setup, variants, seed, policies, contexts):
        return evaluate_all(
            setup,
            policies["policies"],
            protocol.spec,
            jobs,
            rules=protocol.rules,
            rule_budgets=protocol.paper_budgets,
            shared=None if sides is None else sides[fits.UNEXPLORED_SIDE],
            heldout=contexts.get("heldout"),
        )

    held = {"heldout": tables["heldout"]} if "heldout" in tables else {}
    results = protocol.each_split(step, {"policies": policies}, held)

    def side(setup, variants, seed, results):
        return {
            f"{name}_per_predicate": side_per_predicate(results[name], key)
            for name, key in SIDE_KEYS.items()
            if name in results
        }

    results |= protocol.each_split(side, results)
    decided = results["decisions"]
    if protocol.splits:
        trials = scoring.scores(decided, [splits.SPLIT, *TRIAL])
        predicates = splits.averaged(scoring.per_predicate(trials, [splits.SPLIT, *TRIAL[:3]], "repetition"), TRIAL[:3])
    else:
        trials = scores(decided)
        predicates = per_predicate(trials)
    return results | {"scores": trials, "per_predicate": predicates}
