"""The ``count`` protocol kind, Experiment 1 (METHOD.md, 36 containers): leave one predicate out; in each run the
known predicates' reliability weights come from 12 explored objects sampled at random;
the held-out predicate q is learned on those 12 objects with N distinct behaviors
(N = 1..|B|, the same N at training and test time) and tested on the other 24.

Which objects train and test q (the paper is silent): q is trained on the run's 12
explored objects, all their observations of the N chosen behaviors, its weights
w_{q,c} re-estimated by leave-one-object-out over those 12 (as for the known
predicates), and tested on the 24 unexplored objects (Eq. 1 with the mean prediction
over each test object's observations).

No classifier depends on which behaviors are chosen, so every G_{p,c} of a run is fit
once (:func:`run_tables`) and each (estimator, N) is a lookup. The columns speak the
engine's vocabulary (protocols.base.TRIAL): ``estimator``, ``budget`` (= N, distinct
behaviors), ``predicate``, ``repetition`` (= the run)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import pandas as pd
from joblib import Parallel, delayed

from guided_exploration.embedding import vectors as embeddings
from guided_exploration.results import figures
from guided_exploration.common import kappa
from guided_exploration.results import scoring
from guided_exploration.embedding import similarity
from guided_exploration.results import stats
from guided_exploration.method.classifiers import ClassifierSpec, KernelCache
from guided_exploration.datasets import Dataset
from guided_exploration.method.decision import sign, vote
from guided_exploration.common.errors import DataError
from guided_exploration.method.policies import task_rng
from guided_exploration.common.progress import progress
from guided_exploration.method.reliability import label_vector, loo_counts_many
from guided_exploration.method.surrogate import (
    ESTIMATORS,
    SurrogateInputs,
    behavior_values,
    behavior_weights,
    build,
    long_table,
    make_estimator,
)
from guided_exploration.protocols.base import CLAIMS_NOTE, TRIAL, Protocol, register

# The estimators of ``estimator.names`` read as in Exp 1: lex (the paper's "guided") with
# each embedding; oracle: q's own weights on the run's explored objects (its training
# objects, full exploration); oracle_upper: q's kappas on the test objects themselves (an
# upper bound that reads the test objects, not a method); random: equal values, so N
# behaviors drawn uniformly (the paper's random baseline); uniform: Eq. 4 on uniform
# context weights. The majority baseline (no exploration: each test object gets the
# explored objects' majority label) is added at evaluation.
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
        sampling: str = "stratified", where: str = "protocol.exp1",
    ) -> Setup:
        names = list(ds.predicates["predicate"])
        if predicates:
            unknown = sorted(set(predicates) - set(names))
            if unknown:
                raise DataError("params.yaml", f"{where}.predicates: {unknown[0]!r} is not a predicate of {ds.name}")
            names = [p for p in names if p in set(predicates)]
        if not 2 <= n_explored < len(ds.objects):
            raise DataError("params.yaml", f"{where}.n_explored must lie in 2..{len(ds.objects) - 1}, got {n_explored}")
        if runs < 1:
            raise DataError("params.yaml", f"{where}.runs must be >= 1, got {runs}")
        if sampling not in SAMPLINGS:
            raise DataError("params.yaml", f"{where}.explored_sampling must be one of {', '.join(SAMPLINGS)}, got {sampling!r}")
        contexts = ds.contexts[ds.contexts["enabled"]]
        return cls(ds, names, contexts.set_index("context")["behavior"], runs, n_explored, seed, sampling)

    @property
    def behaviors(self) -> list[str]:
        return list(self.ds.behaviors["behavior"])

    def split(self, run: int) -> tuple[np.ndarray, np.ndarray]:
        """The run's explored objects and the rest (see :meth:`draw`)."""
        explored, rest, _ = self.draws[run]
        return explored, rest

    @cached_property
    def draws(self) -> list[tuple[np.ndarray, np.ndarray, int]]:
        """:meth:`draw` of every run, drawn once."""
        return [self.draw(run) for run in range(self.runs)]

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
        draws = self.draws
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
    explored_labels = np.stack([labels[p][:n_explored] for p in predicates])
    for ci, cube in enumerate(cubes.values()):
        n_objects, n_trials, _ = cube.shape
        explored_cache = KernelCache(spec, cube[:n_explored].reshape(n_explored * n_trials, -1))
        cache = KernelCache(spec, cube.reshape(n_objects * n_trials, -1))
        # One kernel per training subset serves every predicate (classifiers.Fold).
        fold = cache.fold(np.arange(n_explored * n_trials), np.arange(n_explored * n_trials, n_objects * n_trials))
        loo = loo_counts_many(explored_cache, explored_labels, n_trials)
        for pi, p in enumerate(predicates):
            y = labels[p]
            weights[pi, ci] = float(kappa.weight_counts(*(int(x) for x in loo[pi])))
            predicted = cache.predict(fold, np.repeat(y[:n_explored], n_trials))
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
            weight_rows.append(frame.melt(id_vars="predicate", var_name="context", value_name="weight").assign(repetition=run, objects=name))
        p, c, o = np.meshgrid(np.arange(len(setup.predicates)), np.arange(len(contexts)), np.arange(len(test)), indexing="ij")
        mean_rows.append(
            pd.DataFrame(
                {
                    "repetition": run,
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
    equal = pd.Series(1.0 / len(setup.behaviors), index=pd.Index(setup.behaviors, name="behavior"))
    cases = []
    for run, part in progress(weights.groupby("repetition"), total=setup.runs, desc="surrogate values"):
        explored = part[part["objects"] == "explored"].pivot(index="predicate", columns="context", values="weight")
        test = part[part["objects"] == "test"].pivot(index="predicate", columns="context", values="weight")
        for q in setup.predicates:
            known = explored.drop(index=q)
            found: dict[str, pd.Series] = {}
            for name in estimators:
                if name == "random":
                    found[name] = equal
                elif name in ("oracle", "oracle_upper"):
                    # Both read q's measured weights from a frame (the estimator that does so is
                    # oracle_upper's): on the explored objects (oracle) or the test ones (upper bound).
                    own = explored if name == "oracle" else test
                    oracle = make_estimator("oracle_upper").fit(SurrogateInputs(setup.context_behavior, oracle_weights=own))
                    found[name] = behavior_weights(oracle.context_weights(q), setup.context_behavior)
                else:
                    lexical = "similarity" in ESTIMATORS[name].needs
                    for i, (backend, cosines) in enumerate(similarities.items() if lexical else [(None, None)]):
                        inputs = SurrogateInputs(setup.context_behavior, known_weights=known, similarity=cosines, **(extras or {}))
                        estimator = build(name, settings).fit(inputs)
                        label = name if i == 0 else f"{name}[{backend}]"
                        found[label] = behavior_weights(estimator.context_weights(q), setup.context_behavior)
            for label, wb in found.items():
                v = behavior_values(wb, seconds, settings["epsilon"], settings["value"])
                cases.append(((label, run, q), wb.index, {"weight": wb.to_numpy(), "value": v[wb.index].to_numpy()}))
    return long_table(cases, ("estimator", "repetition", "predicate"), "behavior")


def sample_behaviors(setup: Setup, values: pd.DataFrame, counts: list[int]) -> pd.DataFrame:
    """N distinct behaviors per (estimator, repetition, q, N), drawn one after the other with
    probability proportional to v(b) among those not yet drawn (numpy's choice without
    replacement), each from the Generator of its task key."""
    behaviors = setup.behaviors
    if any(not 1 <= n <= len(behaviors) for n in counts):
        raise DataError("params.yaml", f"behavior_counts must lie in 1..{len(behaviors)}, got {counts}")
    rows = []
    for (method, run, q), part in values.groupby(["estimator", "repetition", "predicate"], sort=False):
        v = part.set_index("behavior")["value"].reindex(behaviors).to_numpy(float)
        for n in counts:
            rng = task_rng(setup.seed, "exp1-policy", method, int(run), q, int(n))
            chosen = rng.choice(len(behaviors), size=n, replace=False, p=v / v.sum())
            rows.append({"estimator": method, "repetition": int(run), "predicate": q, "budget": int(n), "behaviors": ",".join(behaviors[i] for i in chosen)})
    return pd.DataFrame(rows)


def evaluate(setup: Setup, weights: pd.DataFrame, means: pd.DataFrame, policies: pd.DataFrame) -> pd.DataFrame:
    """Decisions on every test object of every (estimator, repetition, q, N): Eq. 1 over the
    contexts of the chosen behaviors, with q's weights re-estimated on the explored objects;
    ``margin`` the vote each decision is the sign of (float32; NaN for the majority)."""
    contexts = list(setup.context_behavior.index)
    behavior_of = setup.context_behavior.to_numpy()
    explored = weights[weights["objects"] == "explored"].set_index(["repetition", "predicate", "context"])["weight"].sort_index()
    table = means.set_index(["repetition", "predicate", "context", "object"])["mean"].sort_index()
    frames = []
    groups = policies.groupby(["repetition", "predicate"], sort=False)
    for (run, q), part in progress(groups, total=groups.ngroups, desc="exp1 decisions"):
        w = explored.loc[(run, q)].reindex(contexts).to_numpy()
        g = table.loc[(run, q)].unstack("object").reindex(contexts)
        objects = g.columns.to_numpy()
        chosen = np.array([np.isin(behavior_of, b.split(",")) for b in part["behaviors"]])  # [policy, context]
        margin = vote((w * chosen)[:, None, :], g.to_numpy().T[None, :, :])  # [policy, object]
        truth = label_vector(setup.ds, q, objects)
        frames.append(
            pd.DataFrame(
                {
                    "estimator": np.repeat(part["estimator"].to_numpy(), len(objects)),
                    "repetition": run,
                    "predicate": q,
                    "budget": np.repeat(part["budget"].to_numpy(), len(objects)),
                    "object": np.tile(objects, len(part)),
                    "decision": sign(margin).ravel(),
                    "margin": margin.ravel().astype(np.float32),
                    "label": np.tile(truth, len(part)),
                }
            )
        )
        frames.append(_majority(setup, setup.split(int(run))[0], int(run), q, objects, truth, sorted(part["budget"].unique())))
    return pd.concat(frames, ignore_index=True)


def _majority(setup: Setup, explored: np.ndarray, run: int, q: str, objects: np.ndarray, truth: np.ndarray, counts: list[int]) -> pd.DataFrame:
    """``majority`` rows: every test object gets the majority label of the run's explored
    objects (a tie is negative), the same at every N; it casts no vote (``margin`` NaN)."""
    labels = label_vector(setup.ds, q, explored)
    decided = scoring.majority_decisions(labels, np.ones((1, len(labels)), dtype=bool))[0]
    n = len(objects)
    return pd.DataFrame({
        "estimator": "majority", "repetition": run, "predicate": q, "budget": np.repeat(np.asarray(counts, dtype=int), n),
        "object": np.tile(objects, len(counts)), "decision": np.int8(decided), "margin": np.float32(np.nan), "label": np.tile(truth, len(counts)),
    })


@register("count")
class CountProtocol(Protocol):
    """Exp 1: random explored sets per run, N distinct behaviors, no time budget."""

    budget_label = "N={budget}"

    def __init__(self, name: str, params: dict):
        super().__init__(name, params)
        if self.fidelity.authors:
            raise DataError("params.yaml", f"protocol.{name}.fidelity: 'authors' is defined for Exp 2 (kind budget) only")
        c = self.config
        self.setup = Setup.of(self.ds, c["runs"], c["n_explored"], self.seed, c.get("predicates"), c.get("explored_sampling", "stratified"), f"protocol.{name}")
        self.counts = c.get("behavior_counts") or list(range(1, len(self.setup.behaviors) + 1))
        if any(not 1 <= n <= len(self.setup.behaviors) for n in self.counts):
            raise DataError("params.yaml", f"protocol.{name}.behavior_counts must lie in 1..{len(self.setup.behaviors)}, got {self.counts}")

    def contexts(self, jobs: int) -> dict[str, pd.DataFrame]:
        weights, means = run_tables(self.setup, self.spec, jobs)
        return {"reliability": weights, "test_means": means}

    def known_weights(self, tables: dict[str, pd.DataFrame]) -> pd.DataFrame:
        explored = tables["reliability"][tables["reliability"]["objects"] == "explored"]
        return explored.pivot_table(index="predicate", columns="context", values="weight", aggfunc="mean")

    def similarities(self) -> dict[str, pd.DataFrame]:
        """The pipeline's own embedding, then each backend of ``figure3_embeddings`` that
        is installed (a missing one is skipped and said)."""
        own = self.params["embedding"]["backend"]
        out = {own: self.similarity()}
        for name, config in (self.config.get("figure3_embeddings") or {}).items():
            if name == own:
                continue
            try:
                kv = embeddings.load_backend(config, words=self.setup.predicates)
            except (ImportError, DataError) as exc:
                print(f"figure 3: embedding {name!r} skipped: {exc}")
                continue
            vectors, _ = embeddings.predicate_vectors(kv, self.setup.predicates)
            out[name] = similarity.poscos_matrix(vectors, self.setup.predicates)
        return out

    def surrogate(self, tables: dict[str, pd.DataFrame]) -> dict[str, pd.DataFrame]:
        settings = {**self.params["estimator"], "k": self.config.get("k", self.params["estimator"]["k"]), "ties": self.fidelity.ties}
        enabled = self.ds.contexts[self.ds.contexts["enabled"]]
        extras = {
            "context_modality": enabled.set_index("context")["modality"],
            "norms": None if self.ds.modality_norms is None else self.ds.modality_norms.set_index("word"),
            "behavior_similarity": self.behavior_similarity(),
        }
        values = behavior_value_table(self.setup, tables["reliability"], self.similarities(), self.estimators, settings, extras)
        return {"behavior_values": values}

    def policies(self, surrogate: dict[str, pd.DataFrame], jobs: int) -> pd.DataFrame:
        return sample_behaviors(self.setup, surrogate["behavior_values"], self.counts)

    def evaluate(self, tables: dict[str, pd.DataFrame], policies: pd.DataFrame, jobs: int) -> pd.DataFrame:
        return evaluate(self.setup, tables["reliability"], tables["test_means"], policies)

    def scores(self, decided: pd.DataFrame) -> pd.DataFrame:
        return scoring.scores(decided, TRIAL)

    def per_predicate(self, scores: pd.DataFrame) -> pd.DataFrame:
        table = scoring.per_predicate(scores, TRIAL[:3], "repetition")
        return table.assign(type=table["predicate"].map(self.ds.predicate_types))

    REFERENCE_CLASSIFIER = {"kernel": "rbf", "C": 1.0, "gamma": "scale"}

    def report(self, per_predicate: pd.DataFrame) -> tuple[dict, dict, str]:
        threshold = float(self.config.get("kappa_threshold", 0.95))
        types = sorted({t for t in self.ds.predicate_types.values()})
        primary = self.primary
        metrics = scoring.summary(per_predicate, ["estimator", "budget"], self.seed, primary)
        panels: dict = {t: {} for t in types}
        for (method, n), group in per_predicate.groupby(["estimator", "budget"], sort=False):
            entry = metrics[str(method)][str(int(n))]
            entry["by_type"] = {}
            for t in types:
                values = group.loc[group["type"] == t, primary]
                mean, low, high = stats.mean_interval(values.to_numpy(), self.seed, ("type", primary, method, int(n), t))
                spread = float(group.loc[group["type"] == t, "kappa_std" if primary == "kappa" else "kappa_reference_std"].fillna(0).mean())
                entry["by_type"][t] = round(mean, 6)
                entry.setdefault("by_type_ci", {})[t] = [round(low, 6), round(high, 6)]
                if "[" not in str(method):
                    low, high = (low, high) if self.bands == "ci" else (mean - spread, mean + spread)
                    panels[t].setdefault(str(method), []).append((int(n), mean, *figures.band_limits(mean, low, high)))
        reach = {
            method: {t: next((int(n) for n, cell in sorted(cells.items(), key=lambda kv: int(kv[0])) if cell["by_type"][t] > threshold), None) for t in types}
            for method, cells in metrics.items()
        }
        figures.panels(panels, self.figures / "kappa_by_behaviors.png",
                       f"{self.name} ({self.dataset_name}): {scoring.METRIC_NAMES[primary]} by number of behaviors", "behaviors N",
                       ylabel=scoring.METRIC_NAMES[primary], bands=self.bands)
        first = per_predicate[per_predicate["budget"] == min(self.counts)]
        bars = {m: dict(zip(g["predicate"], g[primary])) for m, g in first.groupby("estimator", sort=False) if m == "lex" or m.startswith("lex[") or m == "random"}
        figures.grouped_bars(bars, self.figures / "kappa_n1.png", f"{self.name}: {scoring.METRIC_NAMES[primary]} per predicate with N = {min(self.counts)}")
        rows = pd.DataFrame([{"estimator": m, "budget": int(n), "value": c[primary], "kappa": c["kappa"], "kappa_reference": c["kappa_reference"], "kappa_spread": c["kappa_spread"],
                              "ci_low": c["ci_low"], "ci_high": c["ci_high"], **{k: c.get(k) for k in ("auc", "auc_ci_low", "auc_ci_high")},
                              **{f"kappa_{t}": c["by_type"][t] for t in types}} for m, cells in metrics.items() for n, c in cells.items()])
        n1 = first.pivot(index="predicate", columns="estimator", values=primary)
        sampling = self.setup.sampling_report()
        text = self._markdown(metrics, reach, threshold, n1, sampling) + self.skipped_markdown() + CLAIMS_NOTE
        extra = {"series": rows, "reach": {"threshold": threshold, "smallest_n": reach}, "n1": n1,
                 "setting": self.setting(), "sampling": sampling, "skipped": self.skipped}
        return metrics, extra, text

    def _markdown(self, metrics: dict, reach: dict, threshold: float, n1: pd.DataFrame, sampling: dict) -> str:
        types = sorted({t for t in self.ds.predicate_types.values()})
        counts = sorted({int(n) for cells in metrics.values() for n in cells})
        name = scoring.METRIC_NAMES[self.primary]
        lines = [f"# {self.name} ({self.dataset_name}): {name} by number of behaviors", "",
                 "Each cell: the mean over predicates [95% bootstrap interval over predicates]. `lex` is the paper's guided",
                 "exploration, `random` its random baseline; `majority`: each run's",
                 "explored majority label (no skill); `oracle`: the held-out word's own weights on the explored objects;",
                 "`oracle_upper`: its kappas on the test objects themselves (an upper bound, not a method).", "",
                 "| estimator | " + " | ".join(f"N={n}" for n in counts) + " |", "|---|" + "---|" * len(counts)]
        for m, cells in metrics.items():
            lines.append(f"| {m} | " + " | ".join(f"{cells[str(n)][self.primary]:.3f} [{cells[str(n)]['ci_low']:.2f}, {cells[str(n)]['ci_high']:.2f}]" for n in counts) + " |")
        lines += ["", *scoring.comparison_markdown(metrics, "estimator", [str(n) for n in counts], "")]
        if "auc" in next(iter(next(iter(metrics.values())).values())):
            lines += scoring.auc_markdown(metrics, "estimator", [str(n) for n in counts], baseline="random")
        lines += [f"Smallest N with {name} > {threshold} per predicate type:", "", "| estimator | " + " | ".join(types) + " |", "|---|" + "---|" * len(types)]
        for m, row in reach.items():
            lines.append(f"| {m} | " + " | ".join("-" if row[t] is None else str(row[t]) for t in types) + " |")
        lines += ["", f"Per-predicate {name} at N = {min(counts)}:", "", "| predicate | " + " | ".join(n1.columns) + " |", "|---|" + "---|" * len(n1.columns)]
        for p, row in n1.iterrows():
            lines.append(f"| {p} | " + " | ".join(f"{v:.3f}" for v in row) + " |")
        any_cell = next(iter(next(iter(metrics.values())).values()))
        lines += ["", f"{any_cell['n_predicates']} predicates, {any_cell['repetitions']} runs; train on each run's explored objects, test on the others.",
                  f"Explored objects: `{sampling['explored_sampling']}` sampling; {sampling['rejected_draws']} draws rejected in "
                  f"{sampling['runs_redrawn']} of {sampling['runs']} runs; runs in which some held-out word has fewer than 2 positives "
                  f"or 2 negatives among the explored objects: {sampling['runs_with_a_word_below_2_2']}."]
        return "\n".join(lines) + "\n"
