"""The ``budget`` protocol kind (Experiment 2): a fixed split, time budgets per object,
the behaviors' preconditions, nested re-estimation. Pure functions over tables (known
and test predicates, surrogate values per estimator, sampled policies, evaluation, the
summary metrics; ``make bench`` times them) and :class:`BudgetProtocol`, the stages'
interface to them."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd
from joblib import Parallel, delayed

from guided_exploration import datasets
from guided_exploration.beyond import ablations
from guided_exploration.beyond import adaptive
from guided_exploration.results import figures
from guided_exploration.results import scoring
from guided_exploration.protocols import splits
from guided_exploration.results import stats
from guided_exploration.method.combine import transform_weights
from guided_exploration.method.classifiers import ClassifierSpec
from guided_exploration.datasets import EXPLORED, UNEXPLORED, Dataset
from guided_exploration.common.errors import DataError
from guided_exploration.method.decision import sign
from guided_exploration.method.evaluation import fold_tables, heldout_counts, votes
from guided_exploration.protocols.fidelity import Fidelity
from guided_exploration.method.policies import BehaviorGraph, choose_policies_counted, task_rng
from guided_exploration.common.progress import progress
from guided_exploration.method.reliability import COUNTS, behavior_kappas, label_vector, reliability_counts, with_weights
from guided_exploration.method.surrogate import ESTIMATORS, SurrogateInputs, check_estimators, behavior_values, behavior_weights, build, long_table
from guided_exploration.protocols.base import CLAIMS_NOTE, Protocol, register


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
    fidelity: Fidelity = field(default_factory=Fidelity)

    @classmethod
    def of(
        cls, ds: Dataset, predicates: list[str] | None = None, fidelity: Fidelity | None = None, where: str = "protocol.exp2",
        split: splits.Split | None = None,
    ) -> Setup:
        """The fixed split's setup, or with ``split`` that split's: its known and test
        predicates by the >= min_examples rule on its O_E and O_U; a listed predicate that
        is not a test predicate of that split is left out of it (it is one on others)."""
        if split is not None:
            ds = splits.apply(ds, split)
        objects = ds.objects
        table = ds.predicates
        test = list(table.loc[table["test"], "predicate"])
        if predicates:
            unknown = sorted(set(predicates) - set(test if split is None else table["predicate"]))
            if unknown:
                raise DataError("params.yaml", f"{where}.predicates: {unknown[0]!r} is not a test predicate of {ds.name}")
            test = [p for p in test if p in set(predicates)]
        contexts = ds.contexts[ds.contexts["enabled"]]
        fidelity = fidelity or Fidelity()
        return cls(
            ds=ds,
            explored=objects.loc[objects["split"] == EXPLORED, "object"].to_numpy(),
            unexplored=objects.loc[objects["split"] == UNEXPLORED, "object"].to_numpy(),
            known=list(table.loc[table["known"], "predicate"]),
            test=test,
            context_behavior=contexts.set_index("context")["behavior"],
            graph=BehaviorGraph.from_tables(fidelity.behaviors(ds.behaviors), ds.transitions, ds.initial_state, ds.max_uses),
            fidelity=fidelity,
        )

    def variant(self, uniform_costs: bool = False, preconditions: bool = True) -> Setup:
        """This setup with an ablation of ablations.py applied to its graph."""
        return replace(self, graph=ablations.variant_graph(self.graph, uniform_costs, preconditions))

    @property
    def behaviors(self) -> list[str]:
        return list(self.graph.behaviors)

    @property
    def seconds(self) -> pd.Series:
        """t(b) as this fidelity mode reads them."""
        return pd.Series(self.graph.seconds, index=self.graph.behaviors, name="seconds")

    def cubes(self) -> dict[str, np.ndarray]:
        """O_U observations per enabled context, [object, trial, dimension]."""
        return {c: self.ds.observations[c].cube(self.unexplored) for c in self.context_behavior.index}


# contexts ------------------------------------------------------------------------------
def context_weights(setup: Setup, spec: ClassifierSpec, jobs: int = 1) -> pd.DataFrame:
    """Long table [predicate, context, tp, fp, fn, tn, weight, objects]: w_{p,c} of the
    known predicates on O_E and, for oracle_upper, the test predicates' on all of O_U,
    with the leave-one-object-out confusion counts they come from (the weight metric of
    the setup's fidelity mode)."""
    parts = []
    for name, predicates, objects in (
        (EXPLORED, setup.known, setup.explored),
        (UNEXPLORED, setup.test, setup.unexplored),
    ):
        counts = reliability_counts(setup.ds, predicates, objects, spec, n_jobs=jobs)
        parts.append(with_weights(counts, setup.fidelity.weight_metric).assign(objects=name))
    return pd.concat(parts, ignore_index=True)


def heldout_weights(setup: Setup, spec: ClassifierSpec, jobs: int = 1) -> pd.DataFrame:
    """Long table [predicate, object, context, tp, fp, fn, tn, weight]: for each test
    predicate q and held-out object o of O_U, q's weights by leave-one-object-out over
    O_U - {o} with every observation (the oracle's; object o never seen)."""
    cubes = setup.cubes()
    contexts = list(cubes)
    jobs_iter = (delayed(heldout_counts)(cubes, label_vector(setup.ds, q, setup.unexplored), spec) for q in setup.test)
    results = Parallel(n_jobs=jobs, return_as="generator")(jobs_iter)
    n_objects = len(setup.unexplored)
    frames = []
    for q, counts in zip(setup.test, progress(results, total=len(setup.test), desc="held-out weights")):
        frame = pd.DataFrame({
            "predicate": q,
            "object": np.tile(setup.unexplored, len(contexts)),
            "context": np.repeat(contexts, n_objects),
        })
        for i, column in enumerate(COUNTS):
            frame[column] = counts[:, i, :].reshape(-1)
        frames.append(frame)
    return with_weights(pd.concat(frames, ignore_index=True), setup.fidelity.weight_metric)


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
    setup: Setup,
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
        raise ValueError("the oracle needs the held-out weights (exp2.heldout_weights, contexts/heldout.parquet)")
    context_behavior = setup.context_behavior
    inputs_all = SurrogateInputs.from_tables(
        setup.ds.contexts, annotations, similarity=similarity, known_weights=wide(weights, EXPLORED),
        oracle_weights=wide(weights, UNEXPLORED), heldout_weights=_by_object(heldout),
        norms=modality_norms(setup.ds), behavior_similarity=behavior_similarity,
    )
    levels = {"context": inputs_all}
    if fidelity.behavior_level:
        behaviors = pd.unique(context_behavior)
        levels["behavior"] = replace(
            inputs_all,
            context_behavior=pd.Series(behaviors, index=pd.Index(behaviors, name="context"), name="behavior"),
            known_weights=behavior_kappas(weights[weights["objects"] == EXPLORED], context_behavior, ["predicate"]),
            oracle_weights=behavior_kappas(weights[weights["objects"] == UNEXPLORED], context_behavior, ["predicate"]),
            heldout_weights=None if heldout is None else behavior_kappas(heldout, context_behavior, ["predicate", "object"]),
        )
    seconds = setup.seconds
    # Per (estimator, q, repetition, object): its keys, fallback, and the weights (and
    # values) with their labels; one table of each at the end (surrogate.long_table).
    context_rows, behavior_rows = [], []
    for name in progress(estimators, desc="surrogate estimators"):
        settings = {"k": k, "ties": fidelity.ties, "share": fidelity.annotation_share}
        for q in setup.test:
            by_contexts = ESTIMATORS[name].behavior_from_contexts
            fitted = {
                level: build(name, settings).fit(replace(inputs, known_weights=inputs.known_weights.drop(index=q, errors="ignore")))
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
                        wb = behavior_weights(_weights(fitted["behavior"], q, rng, o), levels["behavior"].context_behavior)
                    elif by_contexts and fallback and fidelity.behavior_level:
                        # Uniform over the behaviors, as a fallback at the behavior level is.
                        wb = behavior_weights(w * 0.0, context_behavior)
                    else:
                        wb = behavior_weights(w, context_behavior)
                    v = behavior_values(wb, seconds, epsilon, value)
                    keys = (name, q, r, o, fallback)
                    context_rows.append((keys, w.index, {"weight": w.to_numpy()}))
                    behavior_rows.append((keys, wb.index, {"weight": wb.to_numpy(), "value": v[wb.index].to_numpy()}))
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


# policies ------------------------------------------------------------------------------
BASE = "base"  # the protocol as configured, beside its ablation variants

def paper_budgets(seconds) -> list[float]:
    """The paper's rule for a dataset without configured budgets: time for each behavior
    once, twice and three times (the sum of the behavior times ``seconds``, x1 x2 x3)."""
    total = float(np.sum(np.asarray(seconds, dtype=float)))
    return [round(total * m, 6) for m in (1, 2, 3)]


def check_protocol(budgets, repetitions, n_walks, where: str = "protocol.exp2") -> None:
    """``budgets`` None: the paper's rule, checked once computed."""
    if budgets is not None and (not budgets or not all(isinstance(b, (int, float)) and not isinstance(b, bool) and b >= 0 for b in budgets)):
        raise DataError("params.yaml", f"{where}.budgets must be numbers of seconds >= 0, got {budgets!r}")
    for key, number in (("repetitions", repetitions), ("n_walks", n_walks)):
        if isinstance(number, bool) or not isinstance(number, int) or number < 1:
            raise DataError("params.yaml", f"{where}.{key} must be an integer >= 1, got {number!r}")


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


def _policy_task(graph, rows: np.ndarray, budget: float, n_walks: int, seed: int, key: tuple):
    chosen, counts = choose_policies_counted(graph, rows, budget, task_rng(seed, "policy", *key), len(rows), n_walks)
    return [",".join(p) for p in chosen], counts


def sample_policies(
    setup: Setup, values: pd.DataFrame, budgets: list[float], repetitions: int, n_walks: int, seed: int, jobs: int = 1,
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
    jobs_iter = (
        delayed(_policy_task)(setup.graph, rows, budget, n_walks, seed, (name, repr(budget), q) if variant == BASE else (variant, name, repr(budget), q))
        for name, budget, q, rows in tasks
    )
    results = Parallel(n_jobs=jobs, return_as="generator")(jobs_iter)
    frames = []
    seconds = np.array(setup.graph.seconds)
    for (name, budget, q, _), (sequences, counts) in zip(tasks, progress(results, total=len(tasks), desc="policies")):
        frame = pd.DataFrame(
            {
                "variant": variant,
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
    return categorical(pd.concat(frames, ignore_index=True))


def categorical(policies: pd.DataFrame) -> pd.DataFrame:
    """The policy table's text columns as categories (concatenated tables' categories
    differ and come out as strings, so each is rebuilt from them; a column already
    categorical is left as it is)."""
    for column in ("variant", "estimator", "predicate", "policy"):
        if not isinstance(policies[column].dtype, pd.CategoricalDtype):
            policies[column] = policies[column].astype("category")
    return policies


# evaluate ------------------------------------------------------------------------------
def policy_counts(policies: pd.DataFrame, behaviors: list[str]) -> np.ndarray:
    return policies[[f"n_{b}" for b in behaviors]].to_numpy(np.int64)


def _explore_task(tables, graph, spec, counts: np.ndarray, budgets: np.ndarray, context_behavior: np.ndarray) -> adaptive.Explored:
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


def _evaluate_task(cubes, labels, spec, counts: np.ndarray, context_behavior: np.ndarray, metric: str, explore=None):
    tables = fold_tables(cubes, labels, spec, metric)
    margin = votes(tables, counts, context_behavior, spec.combine, spec.combine_param)
    if explore is None:
        return margin, None
    graph, rows, budgets = explore
    return margin, _explore_task(tables, graph, spec, counts[rows], budgets, context_behavior)


KEYS = ["estimator", "budget", "predicate", "repetition", "object"]


def evaluate_all(
    setup: Setup, policies: pd.DataFrame, spec: ClassifierSpec, jobs: int = 1, majority: bool = True, rules: tuple[str, ...] = (),
    rule_budgets: list[float] | None = None,
) -> dict[str, pd.DataFrame]:
    """Decisions for every policy row (one per held-out object), with their ``margin`` (the
    Eq. 1 vote whose sign each is, float32; the adaptive rules' own, adaptive.Explored)
    and the truth; the nested weights with the setup's fidelity metric. ``decisions``: the protocol's own
    rows (``variant`` base) and, with ``majority``, the no-skill baseline's rows
    (:func:`majority_rows`); ``variants``: the ablation variants' rows; ``adaptive``: for
    each of ``rules`` (adaptive.RULES), the base rows' training policies explored
    adaptively at test time (at ``rule_budgets`` only, when given), with the ``seconds``
    spent per object, the vote (``margin``) and whether every training-fold weight was 0
    (``unweighted``). One evaluator table per predicate serves them all."""
    cubes = setup.cubes()
    behaviors = setup.behaviors
    context_behavior = np.array([behaviors.index(b) for b in setup.context_behavior])
    n_objects = len(setup.unexplored)
    if "variant" not in policies:
        policies = policies.assign(variant=BASE)
    # Rows keep the object order of setup.unexplored within each repetition (a stable sort).
    order = policies.sort_values(["predicate", "variant", "estimator", "budget", "repetition"], kind="stable")
    groups = [(q, part) for q, part in order.groupby("predicate", sort=False, observed=True)]

    def explore(part: pd.DataFrame):
        if not rules:
            return None
        rows = (part["variant"].to_numpy() == BASE)[::n_objects]
        if rule_budgets is not None:
            rows &= part["budget"].isin(rule_budgets).to_numpy()[::n_objects]
        return setup.graph, rows, part["budget"].to_numpy()[::n_objects][rows]

    jobs_iter = (
        delayed(_evaluate_task)(
            cubes,
            label_vector(setup.ds, q, setup.unexplored),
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
        base = rows["variant"].to_numpy() == BASE
        frames.append(rows[base].drop(columns="variant"))
        variant_frames.append(rows[~base])
        if explored is not None:
            explored_rows = rows[base] if rule_budgets is None else rows[base & rows["budget"].isin(rule_budgets).to_numpy()]
            for rule in rules:
                adaptive_frames.append(explored_rows.drop(columns="variant").assign(
                    policy=rule, decision=explored.decisions[rule], seconds=explored.seconds[rule].astype(np.float32),
                    margin=explored.margins[rule].astype(np.float32), unweighted=explored.unweighted,
                ))
    if majority:
        frames.append(majority_rows(setup, sorted(policies.loc[policies["variant"] == BASE, "budget"].unique())))
    out = {"decisions": pd.concat(frames, ignore_index=True), "variants": pd.concat(variant_frames, ignore_index=True)}
    if rules:
        out["adaptive"] = pd.concat(adaptive_frames, ignore_index=True)
    for table in out.values():
        for column in ("estimator", "predicate"):
            table[column] = table[column].astype(str)
    return out


def evaluate(setup: Setup, policies: pd.DataFrame, spec: ClassifierSpec, jobs: int = 1, majority: bool = True) -> pd.DataFrame:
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
            frames.append(pd.DataFrame({
                "estimator": "majority", "budget": float(budget), "predicate": q, "repetition": np.int16(0),
                "object": setup.unexplored.astype(np.int16), "decision": decided, "margin": np.float32(np.nan), "label": labels,
            }))
    return pd.concat(frames, ignore_index=True)


TRIAL = ["estimator", "budget", "predicate", "repetition"]


def scores(decided: pd.DataFrame) -> pd.DataFrame:
    """Per (estimator, budget, predicate, repetition): the confusion matrix over the
    held-out objects, Cohen's kappa, the authors' formula, accuracy and F1."""
    return scoring.scores(decided, TRIAL)


def per_predicate(per_repetition: pd.DataFrame) -> pd.DataFrame:
    """Per (estimator, budget, predicate): means over the repetitions and the std of kappa."""
    return scoring.per_predicate(per_repetition, TRIAL[:3], "repetition")


def summary(predicates: pd.DataFrame, seed: int = 0, primary: str = "kappa") -> dict:
    """metrics.json from the :func:`per_predicate` table: {estimator: {budget: {kappa,
    kappa_spread, kappa_reference, accuracy, f1, n_predicates, repetitions, primary,
    ci_low, ci_high, vs_uniform, vs_random, auc, auc_ci_low, auc_ci_high,
    auc_n_predicates, auc_vs_uniform, auc_vs_random}}}: the interval is of the mean of the
    ``primary`` metric over predicates, the comparisons pair the same predicates
    (:func:`stats.table`); the AUC's (scoring.auc_cell, scoring.paired_differences) are
    descriptions, None for the majority (it casts no vote)."""
    return scoring.summary(predicates, ["estimator", "budget"], seed, primary)


AUC_COLUMNS = ("auc", "auc_ci_low", "auc_ci_high")


def plot_rows(metrics: dict) -> pd.DataFrame:
    """The metrics as a long CSV series for DVC plots: estimator, budget, ``value`` (the
    primary metric), the metrics, the spread and the interval of the primary metric, the
    AUC and its interval (empty for the majority)."""
    columns = ("kappa", "kappa_reference", "kappa_spread", "kappa_reference_spread", "ci_low", "ci_high", *AUC_COLUMNS)
    rows = [
        {"estimator": name, "budget": float(budget), "value": cell[cell["primary"]], **{k: cell.get(k) for k in columns}}
        for name, budgets in metrics.items()
        for budget, cell in budgets.items()
    ]
    return pd.DataFrame(rows)


def summary_markdown(metrics: dict, value: str, title: str = "Experiment 2") -> str:
    budgets = sorted({b for cells in metrics.values() for b in cells}, key=float)
    any_cell = next(iter(next(iter(metrics.values())).values()))
    primary = any_cell["primary"]
    name = scoring.METRIC_NAMES[primary]
    other = "kappa_reference" if primary == "kappa" else "kappa"
    lines = [
        f"# {title}: {name} by estimator and budget",
        "",
        f"Behavior values: `{value}`. Each cell: the mean over predicates of the per-predicate mean",
        f"{name} [its 95% bootstrap interval over predicates] / the mean {scoring.METRIC_NAMES[other]}.",
        "Cohen's kappa is the metric; the authors' formula (acc - 1/n)/(1 - 1/n) is what the",
        "published figure plotted. `majority` predicts each fold's training majority (no skill; leaving",
        "one object out shifts the majority against that object's own label, so its Cohen's kappa is below 0);",
        "`oracle_upper` reads the held-out object and is an upper bound, not a method.",
        "",
        "| estimator | " + " | ".join(f"{b} s" for b in budgets) + " |",
        "|---|" + "---|" * len(budgets),
    ]
    for estimator, cells in metrics.items():
        row = [f"{cells[b][primary]:.3f} [{cells[b]['ci_low']:.3f}, {cells[b]['ci_high']:.3f}] / {cells[b][other]:.3f}" for b in budgets]
        lines.append(f"| {estimator} | " + " | ".join(row) + " |")
    lines += ["", *scoring.comparison_markdown(metrics, "estimator", budgets, " s")]
    if "auc" in any_cell:
        lines += scoring.auc_markdown(metrics, "estimator", budgets, " s")
    lines += ["", f"{any_cell['n_predicates']} test predicates, {any_cell['repetitions']} repetitions."]
    return "\n".join(lines) + "\n"


@register("budget")
class BudgetProtocol(Protocol):
    """Exp 2: fixed split, time budgets, the state graph, nested re-estimation."""

    budget_label = "{budget} s"
    # The sequences: the evaluator reads the use counts (n_<behavior>); the sequences'
    # categories take most of the table's read time (11.6 of 12.4 s for exp2).
    unread_policy_columns = ("policy",)

    def __init__(self, name: str, params: dict):
        super().__init__(name, params)
        self.estimator = params["estimator"]
        c = self.config
        self.flags = {flag: c.get(flag, default) for flag, default in ablations.FLAGS.items()}
        unablated = Setup.of(self.ds, c.get("predicates"), self.fidelity, f"protocol.{name}")
        self.setup = unablated.variant(**self.flags)
        # null: the paper's rule, each behavior once, twice and three times.
        self.budgets = c.get("budgets") or paper_budgets(self.setup.seconds)
        # The budgets the ablation variants, the adaptive rules, Figure 8 and the claims
        # use (null: every budget); a sweep's other budgets get the fixed policies only.
        self.paper_budgets = [float(b) for b in (c.get("budgets") and c.get("paper_budgets")) or self.budgets]
        if self.flags["uniform_costs"] and c.get("budgets"):
            self.budgets = ablations.rescaled(self.budgets, unablated.graph, self.setup.graph)
            self.paper_budgets = ablations.rescaled(self.paper_budgets, unablated.graph, self.setup.graph)
        self.variants = self._variants(unablated)
        config = c.get("ablations") or {}
        self.ablation_estimators = [e for e in config.get("estimators") or [] if e in self.estimators]
        # Repeated seeded splits (splits.py): [(split, its setup, its variants)]; [] is the
        # dataset's fixed split (self.setup).
        self.splits = []
        if c.get("splits"):
            for split in splits.of_dataset(self.ds, c["splits"]):
                mine = Setup.of(self.ds, c.get("predicates"), self.fidelity, f"protocol.{name}", split)
                if mine.test:
                    self.splits.append((split, mine.variant(**self.flags), self._variants(mine)))
        self.reference = config.get("reference", "lex")
        # Test-time policies beside the fixed one (adaptive.RULES): adaptive, adaptive_authors, best_one.
        self.rules = tuple(c.get("adaptive") or ())

    def _variants(self, unablated: Setup) -> dict[str, tuple[Setup, list[float]]]:
        """The ablation variants (ablations.py) of a setup: {name: (setup, budgets)}, at the paper's budgets."""
        graph = unablated.variant(**self.flags).graph
        out = {}
        for variant, overrides in ((self.config.get("ablations") or {}).get("variants") or {}).items():
            setup = unablated.variant(**(self.flags | overrides))
            out[variant] = (setup, ablations.rescaled(self.paper_budgets, graph, setup.graph))
        return out

    def _each_split(self, step, *tables: dict[str, pd.DataFrame]) -> dict[str, pd.DataFrame]:
        """``step(setup, variants, seed, *tables)`` on the fixed split or, with ``splits``,
        on each split's setup, variants, seed and rows of ``tables``, its tables tagged
        with the ``split`` column and concatenated."""
        if not self.splits:
            return step(self.setup, self.variants, self.seed, *tables)
        return splits.concat([
            splits.tagged(step(setup, variants, split.seed, *(splits.part(t, split.index) for t in tables)), split.index)
            for split, setup, variants in progress(self.splits, desc="splits")
        ])

    def check(self, config: dict) -> None:
        where = f"protocol.{self.name}"
        check_protocol(config.get("budgets"), config.get("repetitions"), config.get("n_walks"), where)
        paper = config.get("paper_budgets")
        # budgets null: the paper's rule gives the budgets and so the paper's budgets too.
        if paper is not None and config.get("budgets") and (not isinstance(paper, list) or set(paper) - set(config["budgets"])):
            raise DataError("params.yaml", f"{where}.paper_budgets must be a list of budgets of {where}.budgets, got {paper!r}")
        splits.check(config.get("splits"), where)
        ablations.check_flags(config, where)
        ablations.check_ablations(config.get("ablations"), config.get("estimators") or self.params["estimator"]["names"], where)
        rules = config.get("adaptive") or []
        if not isinstance(rules, list) or set(rules) - set(adaptive.RULES):
            raise DataError("params.yaml", f"{where}.adaptive must be a list of {', '.join(adaptive.RULES)}, got {rules!r}")

    def contexts(self, jobs: int) -> dict[str, pd.DataFrame]:
        def step(setup, variants, seed):
            return {"reliability": context_weights(setup, self.spec, jobs), "heldout": heldout_weights(setup, self.spec, jobs)}

        return self._each_split(step)

    def known_weights(self, tables: dict[str, pd.DataFrame]) -> pd.DataFrame:
        """Figure 1b's weights: O_E's; with splits, each known predicate's mean over the splits it is known on."""
        part = tables["reliability"]
        part = part[part["objects"] == datasets.EXPLORED]
        return part.pivot_table(index="predicate", columns="context", values="weight", aggfunc="mean")

    def surrogate(self, tables: dict[str, pd.DataFrame]) -> dict[str, pd.DataFrame]:
        e = self.estimator
        similarity, behavior_similarity = self.similarity(), self.behavior_similarity()

        def step(setup, variants, seed, tables):
            context_weights, values = surrogate_values(
                setup, tables["reliability"], similarity, self.estimators, e["k"], e["epsilon"], e["value"],
                self.config["repetitions"], seed, tables.get("heldout"), behavior_similarity,
            )
            return {"context_weights": context_weights, "behavior_values": values}

        return self._each_split(step, tables)

    def policies(self, surrogate: dict[str, pd.DataFrame], jobs: int) -> pd.DataFrame:
        c = self.config

        def step(setup, variants, seed, surrogate):
            values = surrogate["behavior_values"]
            tables = [sample_policies(setup, values, self.budgets, c["repetitions"], c["n_walks"], seed, jobs)]
            for variant, (variant_setup, budgets) in variants.items():
                mine = values[values["estimator"].isin(self.ablation_estimators)]
                tables.append(sample_policies(variant_setup, mine, budgets, c["repetitions"], c["n_walks"], seed, jobs, variant))
            return {"policies": tables[0] if len(tables) == 1 else categorical(pd.concat(tables, ignore_index=True))}

        policies = self._each_split(step, surrogate)["policies"]
        return categorical(policies) if self.splits else policies

    def describe_policies(self, policies: pd.DataFrame) -> tuple[str, dict]:
        policies = policies[policies["variant"] == BASE] if "variant" in policies else policies
        empty = policies.groupby("budget")["seconds"].apply(lambda s: int((s == 0).sum()))
        used = policies.groupby("budget")["seconds"].mean()
        text = ("\n  mean seconds used: " + ", ".join(f"{b:g} s budget: {s:.1f}" for b, s in used.items())
                + "; empty policies (budget below every behavior): " + ", ".join(f"{b:g}: {n}" for b, n in empty.items()))
        return text, {"empty_policies": {f"{b:g}": int(n) for b, n in empty.items()}}

    def evaluate(self, tables: dict[str, pd.DataFrame], policies: pd.DataFrame, jobs: int) -> pd.DataFrame:
        return evaluate(self.setup, policies, self.spec, jobs)

    def evaluate_tables(self, tables: dict[str, pd.DataFrame], policies: pd.DataFrame, jobs: int) -> dict[str, pd.DataFrame]:
        def step(setup, variants, seed, policies):
            return evaluate_all(setup, policies["policies"], self.spec, jobs, rules=self.rules, rule_budgets=self.paper_budgets)

        return self._each_split(step, {"policies": policies})

    def side_tables(self, results: dict[str, pd.DataFrame]) -> dict[str, pd.DataFrame]:
        def step(setup, variants, seed, results):
            return {f"{name}_per_predicate": side_per_predicate(results[name], key) for name, key in SIDE_KEYS.items() if name in results}

        return self._each_split(step, results)

    def scores(self, decided: pd.DataFrame) -> pd.DataFrame:
        return scoring.scores(decided, [splits.SPLIT, *TRIAL]) if self.splits else scores(decided)

    def per_predicate(self, scores: pd.DataFrame) -> pd.DataFrame:
        """Per (estimator, budget, predicate); with splits, the per-split means averaged over
        the splits where the predicate is a test predicate (``splits``: how many)."""
        if not self.splits:
            return per_predicate(scores)
        return splits.averaged(scoring.per_predicate(scores, [splits.SPLIT, *TRIAL[:3]], "repetition"), TRIAL[:3])

    REFERENCE_CLASSIFIER = {"kernel": "linear", "C": 1.0, "gamma": "scale"}

    def setting(self) -> dict:
        """(fidelity, classifier) and, on repeated splits, the design: its own column in the claims table."""
        design = {"design": f"{len(self.splits)} splits"} if self.splits else {}
        return super().setting() | design

    def report(self, per_predicate: pd.DataFrame) -> tuple[dict, dict, str]:
        """(metrics, extra metrics, markdown summary); writes Figure 8, the other estimators'
        figure and the differences against uniform (figures.budget_figures), and the plot series."""
        metrics = summary(per_predicate, self.seed, self.primary)
        if self.splits:
            self.count_splits(metrics, per_predicate)
        rows = plot_rows(metrics)
        value = self.fidelity.value(self.estimator["value"])
        figures.budget_figures(
            rows, per_predicate, self.figures, f"{self.name} ({self.dataset_name}, fidelity {self.fidelity.mode}, values '{value}')",
            self.primary, scoring.METRIC_NAMES[self.primary], self.bands, self.seed, figure8_budgets=self.paper_budgets,
        )
        text = summary_markdown(metrics, value, f"{self.name} ({self.dataset_name}, fidelity {self.fidelity.mode})") + self.skipped_markdown()
        text += CLAIMS_NOTE
        extra = {"series": rows, "setting": self.setting(), "budgets": self.budgets, "paper_budgets": self.paper_budgets,
                 "skipped": self.skipped}
        if self.splits:
            # A split without a test predicate (a short predicates list) is not run.
            extra["splits"] = {"drawn": self.config["splits"]["count"], "seed": self.config["splits"].get("seed", 0),
                               "count": len(self.splits),
                               "test_predicates": {str(s.index): len(setup.test) for s, setup, _ in self.splits}}
            text += (f"\n{len(self.splits)} seeded O_E / O_U splits (seed {self.config['splits'].get('seed', 0)}); each predicate "
                     f"averaged over the splits where it is a test predicate: {int(per_predicate['splits'].min())} to "
                     f"{int(per_predicate['splits'].max())} splits per predicate.\n")
        return metrics, extra, text

    def count_splits(self, metrics: dict, per_predicate: pd.DataFrame) -> None:
        """Each metrics cell with the number of splits and of (predicate, split) pairs scored."""
        for (name, budget), part in per_predicate.groupby(["estimator", "budget"], observed=True, sort=False):
            metrics[str(name)][stats.level(budget)].update(splits=len(self.splits), predicate_splits=int(part["splits"].sum()))
