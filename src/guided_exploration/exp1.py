"""Experiment 1 (METHOD.md, 36 containers): leave one predicate out; in each run the
known predicates' reliability weights come from 12 explored objects sampled at random;
the held-out predicate q is learned on those 12 objects with N distinct behaviors
(N = 1..|B|, the same N at training and test time) and tested on the other 24.

Which objects train and test q (the paper is silent): q is trained on the run's 12
explored objects, all their observations of the N chosen behaviors, its weights
w_{q,c} re-estimated by leave-one-object-out over those 12 (as for the known
predicates), and tested on the 24 unexplored objects (Eq. 1 with the mean prediction
over each test object's observations).

No classifier depends on which behaviors are chosen, so every G_{p,c} of a run is fit
once (:func:`run_tables`) and each (method, N) is a lookup."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from joblib import Parallel, delayed

from . import kappa, scoring
from .classifiers import ClassifierSpec, KernelCache
from .datasets import Dataset
from .decision import decide
from .errors import DataError
from .policies import task_rng
from .progress import progress
from .reliability import label_vector, loo_kappa
from .surrogate import SurrogateInputs, behavior_values, behavior_weights, make_estimator

# A method is an estimator of behavior values; random draws behaviors uniformly.
# oracle: q's own weights on the run's explored objects (its training objects, full
# exploration); oracle_upper: q's kappas on the test objects themselves (an upper bound
# that reads the test objects, not a method); majority: no exploration, each test object
# gets the majority label of the explored objects.
METHODS = {"guided": "lex", "oracle": "oracle", "oracle_upper": "oracle", "random": None, "majority": None}
SAMPLINGS = ("stratified", "random")
MIN_EXAMPLES = 2
MAX_DRAWS = 10000


@dataclass(frozen=True)
class Setup:
    ds: Dataset
    predicates: list[str]
    context_behavior: pd.Series
    runs: int
    n_explored: int
    seed: int
    sampling: str = "stratified"

    @classmethod
    def of(
        cls, ds: Dataset, runs: int, n_explored: int, seed: int, predicates: list[str] | None = None,
        sampling: str = "stratified",
    ) -> Setup:
        names = list(ds.predicates["predicate"])
        if predicates:
            unknown = sorted(set(predicates) - set(names))
            if unknown:
                raise DataError("params.yaml", f"protocol.exp1.predicates: {unknown[0]!r} is not a predicate of {ds.name}")
            names = [p for p in names if p in set(predicates)]
        if not 2 <= n_explored < len(ds.objects):
            raise DataError("params.yaml", f"protocol.exp1.n_explored must lie in 2..{len(ds.objects) - 1}, got {n_explored}")
        if runs < 1:
            raise DataError("params.yaml", f"protocol.exp1.runs must be >= 1, got {runs}")
        if sampling not in SAMPLINGS:
            raise DataError("params.yaml", f"protocol.exp1.explored_sampling must be one of {', '.join(SAMPLINGS)}, got {sampling!r}")
        contexts = ds.contexts[ds.contexts["enabled"]]
        return cls(ds, names, contexts.set_index("context")["behavior"], runs, n_explored, seed, sampling)

    @property
    def behaviors(self) -> list[str]:
        return list(self.ds.behaviors["behavior"])

    def split(self, run: int) -> tuple[np.ndarray, np.ndarray]:
        """The run's explored objects and the rest (see :meth:`draw`)."""
        explored, rest, _ = self.draw(run)
        return explored, rest

    def teachable(self, explored: np.ndarray) -> bool:
        """Whether every predicate has >= 2 positive and >= 2 negative labels among
        ``explored`` (the rule of Exp 2's known and test predicates)."""
        labels = self.ds.labels[self.ds.labels["object"].isin(explored) & self.ds.labels["predicate"].isin(self.predicates)]
        positives = labels.groupby("predicate")["label"].apply(lambda x: int((x > 0).sum())).reindex(self.predicates, fill_value=0)
        negatives = len(explored) - positives
        return bool(((positives >= MIN_EXAMPLES) & (negatives >= MIN_EXAMPLES)).all())

    def draw(self, run: int) -> tuple[np.ndarray, np.ndarray, int]:
        """The run's explored objects, the rest, and how many draws were rejected. Each
        run samples from its own Generator; ``stratified`` draws again (from the same
        Generator) until every held-out word has >= 2 positives and >= 2 negatives among
        the explored objects, ``random`` keeps the first draw."""
        objects = self.ds.objects["object"].to_numpy()
        rng = task_rng(self.seed, "exp1-explored", run)
        for rejected in range(MAX_DRAWS):
            explored = np.sort(rng.choice(objects, self.n_explored, replace=False))
            if self.sampling == "random" or self.teachable(explored):
                return explored, np.setdiff1d(objects, explored), rejected
        raise DataError("params.yaml", f"protocol.exp1: no {self.n_explored} explored objects in {MAX_DRAWS} draws give every "
                        f"predicate {MIN_EXAMPLES} positives and {MIN_EXAMPLES} negatives; use explored_sampling: random")

    def sampling_report(self) -> dict:
        """How the runs' explored objects were drawn: rejected draws, and under either
        sampling how many runs leave some held-out word with too few examples."""
        draws = [self.draw(run) for run in range(self.runs)]
        return {
            "explored_sampling": self.sampling,
            "rejected_draws": int(sum(d[2] for d in draws)),
            "runs_redrawn": int(sum(d[2] > 0 for d in draws)),
            "runs_with_a_word_below_2_2": int(sum(not self.teachable(d[0]) for d in draws)),
            "runs": self.runs,
        }


def _run_task(cubes: dict[str, np.ndarray], labels: dict[str, np.ndarray], n_explored: int, spec: ClassifierSpec):
    """All classifiers of one run. ``cubes``: per context [object, trial, dim] with the
    explored objects first; ``labels`` per predicate over the same objects."""
    predicates = list(labels)
    n_contexts = len(cubes)
    weights = np.zeros((len(predicates), n_contexts))
    test_kappa = np.zeros((len(predicates), n_contexts))
    n_test = next(iter(cubes.values())).shape[0] - n_explored
    means = np.zeros((len(predicates), n_contexts, n_test))
    for ci, cube in enumerate(cubes.values()):
        n_objects, n_trials, _ = cube.shape
        explored_cache = KernelCache(spec, cube[:n_explored].reshape(n_explored * n_trials, -1))
        cache = KernelCache(spec, cube.reshape(n_objects * n_trials, -1))
        train = np.arange(n_explored * n_trials)
        test = np.arange(n_explored * n_trials, n_objects * n_trials)
        for pi, p in enumerate(predicates):
            y = labels[p]
            weights[pi, ci] = loo_kappa(explored_cache, y[:n_explored], n_trials)
            predicted = cache.fit_predict(train, np.repeat(y[:n_explored], n_trials), test)
            means[pi, ci] = predicted.reshape(n_test, n_trials).mean(axis=1)
            truth = np.repeat(y[n_explored:], n_trials)
            test_kappa[pi, ci] = max(0.0, float(kappa.cohen_kappa_counts(*kappa.confusion_counts(truth, predicted))))
    return weights, test_kappa, means


def run_tables(setup: Setup, spec: ClassifierSpec, jobs: int = 1) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Per run: the reliability weights of every predicate on the explored objects
    (``objects`` = explored) and its kappa on the unexplored ones (``objects`` = test,
    the oracle's values), and the mean prediction G_{p,c}(o) for every test object."""
    contexts = list(setup.context_behavior.index)
    tasks = []
    for run in range(setup.runs):
        explored, test = setup.split(run)
        order = np.concatenate([explored, test])
        cubes = {c: setup.ds.observations[c].cube(order) for c in contexts}
        labels = {p: label_vector(setup.ds, p, order) for p in setup.predicates}
        tasks.append((run, test, cubes, labels))
    results = Parallel(n_jobs=jobs, return_as="generator")(
        delayed(_run_task)(cubes, labels, setup.n_explored, spec) for _, _, cubes, labels in tasks
    )
    weight_rows, mean_rows = [], []
    for (run, test, _, _), (weights, test_kappa, means) in zip(tasks, progress(results, total=len(tasks), desc="exp1 runs")):
        for name, table in (("explored", weights), ("test", test_kappa)):
            frame = pd.DataFrame(table, index=setup.predicates, columns=contexts).rename_axis("predicate").reset_index()
            weight_rows.append(frame.melt(id_vars="predicate", var_name="context", value_name="weight").assign(run=run, objects=name))
        p, c, o = np.meshgrid(np.arange(len(setup.predicates)), np.arange(len(contexts)), np.arange(len(test)), indexing="ij")
        mean_rows.append(
            pd.DataFrame(
                {
                    "run": run,
                    "predicate": np.array(setup.predicates)[p.ravel()],
                    "context": np.array(contexts)[c.ravel()],
                    "object": test[o.ravel()],
                    "mean": means.ravel(),
                }
            )
        )
    return pd.concat(weight_rows, ignore_index=True), pd.concat(mean_rows, ignore_index=True)


def behavior_value_table(
    setup: Setup,
    weights: pd.DataFrame,
    similarities: dict[str, pd.DataFrame],
    k: int,
    epsilon: float,
    value: str,
) -> pd.DataFrame:
    """v(b) per (method, run, q): ``guided`` with each embedding in ``similarities`` (the
    first is the pipeline's own and is called plain ``guided``, the others
    ``guided[<name>]``), ``oracle`` from q's own weights on the explored objects (its
    training objects), ``oracle_upper`` from q's kappas on the test objects (an upper
    bound), ``random`` equal values."""
    seconds = setup.ds.behaviors.set_index("behavior")["seconds"]
    rows = []
    for run, part in progress(weights.groupby("run"), total=setup.runs, desc="surrogate values"):
        explored = part[part["objects"] == "explored"].pivot(index="predicate", columns="context", values="weight")
        test = part[part["objects"] == "test"].pivot(index="predicate", columns="context", values="weight")
        for q in setup.predicates:
            known = explored.drop(index=q)
            methods: dict[str, pd.Series] = {}
            for i, (backend, similarity) in enumerate(similarities.items()):
                inputs = SurrogateInputs(setup.context_behavior, known_weights=known, similarity=similarity)
                estimator = make_estimator("lex", k=k).fit(inputs)
                label = "guided" if i == 0 else f"guided[{backend}]"
                methods[label] = behavior_weights(estimator.context_weights(q), setup.context_behavior)
            # Both read q's measured weights from a frame (the estimator that does so is
            # oracle_upper's): on the explored objects (oracle) or on the test ones (upper bound).
            for method, own in (("oracle", explored), ("oracle_upper", test)):
                oracle = make_estimator("oracle_upper").fit(SurrogateInputs(setup.context_behavior, oracle_weights=own))
                methods[method] = behavior_weights(oracle.context_weights(q), setup.context_behavior)
            methods["random"] = pd.Series(1.0 / len(setup.behaviors), index=pd.Index(setup.behaviors, name="behavior"))
            for method, wb in methods.items():
                v = behavior_values(wb, seconds, epsilon, value)
                rows.append(pd.DataFrame({"method": method, "run": run, "predicate": q, "behavior": wb.index, "weight": wb.to_numpy(), "value": v[wb.index].to_numpy()}))
    return pd.concat(rows, ignore_index=True)


def sample_behaviors(setup: Setup, values: pd.DataFrame, counts: list[int]) -> pd.DataFrame:
    """N distinct behaviors per (method, run, q, N), drawn one after the other with
    probability proportional to v(b) among those not yet drawn (numpy's choice without
    replacement), each from the Generator of its task key."""
    behaviors = setup.behaviors
    if any(not 1 <= n <= len(behaviors) for n in counts):
        raise DataError("params.yaml", f"protocol.exp1.behavior_counts must lie in 1..{len(behaviors)}, got {counts}")
    rows = []
    for (method, run, q), part in values.groupby(["method", "run", "predicate"], sort=False):
        v = part.set_index("behavior")["value"].reindex(behaviors).to_numpy(float)
        for n in counts:
            rng = task_rng(setup.seed, "exp1-policy", method, int(run), q, int(n))
            chosen = rng.choice(len(behaviors), size=n, replace=False, p=v / v.sum())
            rows.append({"method": method, "run": int(run), "predicate": q, "n_behaviors": int(n), "behaviors": ",".join(behaviors[i] for i in chosen)})
    return pd.DataFrame(rows)


def evaluate(setup: Setup, weights: pd.DataFrame, means: pd.DataFrame, policies: pd.DataFrame) -> pd.DataFrame:
    """Decisions on every test object of every (method, run, q, N): Eq. 1 over the
    contexts of the chosen behaviors, with q's weights re-estimated on the explored objects."""
    contexts = list(setup.context_behavior.index)
    behavior_of = setup.context_behavior.to_numpy()
    explored = weights[weights["objects"] == "explored"].set_index(["run", "predicate", "context"])["weight"].sort_index()
    table = means.set_index(["run", "predicate", "context", "object"])["mean"].sort_index()
    frames = []
    explored_of: dict = {}
    groups = policies.groupby(["run", "predicate"], sort=False)
    for (run, q), part in progress(groups, total=groups.ngroups, desc="exp1 decisions"):
        w = explored.loc[(run, q)].reindex(contexts).to_numpy()
        g = table.loc[(run, q)].unstack("object").reindex(contexts)
        objects = g.columns.to_numpy()
        chosen = np.array([np.isin(behavior_of, b.split(",")) for b in part["behaviors"]])  # [policy, context]
        decided = decide((w * chosen)[:, None, :], g.to_numpy().T[None, :, :])  # [policy, object]
        truth = label_vector(setup.ds, q, objects)
        frames.append(
            pd.DataFrame(
                {
                    "method": np.repeat(part["method"].to_numpy(), len(objects)),
                    "run": run,
                    "predicate": q,
                    "n_behaviors": np.repeat(part["n_behaviors"].to_numpy(), len(objects)),
                    "object": np.tile(objects, len(part)),
                    "decision": decided.ravel(),
                    "label": np.tile(truth, len(part)),
                }
            )
        )
        if run not in explored_of:
            explored_of[run] = setup.split(int(run))[0]
        frames.append(_majority(setup, explored_of[run], int(run), q, objects, truth, sorted(part["n_behaviors"].unique())))
    return pd.concat(frames, ignore_index=True)


def _majority(setup: Setup, explored: np.ndarray, run: int, q: str, objects: np.ndarray, truth: np.ndarray, counts: list[int]) -> pd.DataFrame:
    """``majority`` rows: every test object gets the majority label of the run's explored
    objects (a tie is negative), the same at every N."""
    labels = label_vector(setup.ds, q, explored)
    decided = scoring.majority_decisions(labels, np.ones((1, len(labels)), dtype=bool))[0]
    n = len(objects)
    return pd.DataFrame({
        "method": "majority", "run": run, "predicate": q, "n_behaviors": np.repeat(np.asarray(counts, dtype=int), n),
        "object": np.tile(objects, len(counts)), "decision": np.int8(decided), "label": np.tile(truth, len(counts)),
    })
