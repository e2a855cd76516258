"""The experiments the pipeline runs, one class per protocol behind one interface, so
that the same DVC stages (contexts, surrogate, policies, evaluate, report) run both:
``protocol.<name>.kind`` is ``budget`` (Exp 2: time budgets and preconditions) or
``count`` (Exp 1: N distinct behaviors)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
from scipy.spatial.distance import pdist, squareform

from . import claims, datasets, embeddings, exp1, exp2, figures, projection, scoring, similarity, stats
from .classifiers import ClassifierSpec
from .errors import DataError
from .fidelity import Fidelity
from .structure import mantel

PROCESSED = Path("data/processed")


class Experiment:
    """What every stage asks of an experiment; outputs land under data/processed/<name>/
    and reports/<name>/."""

    def __init__(self, name: str, params: dict):
        self.name = name
        self.params = params
        self.config = params["protocol"][name]
        self.dataset_name = self.config["dataset"]
        if self.dataset_name not in params.get("dataset", {}):
            raise DataError("params.yaml", f"protocol.{name}.dataset: {self.dataset_name!r} is not among the datasets {sorted(params.get('dataset', {}))}")
        self.ds = datasets.load(PROCESSED / self.dataset_name)
        self.spec = ClassifierSpec.from_params(self.config.get("classifier") or {}, where=f"protocol.{name}.classifier")
        self.seed = int(params["seed"])
        # Worker processes (results do not depend on them): the protocol's `jobs` or every core.
        self.jobs = exp2.n_jobs(self.config.get("jobs"))
        self.out = PROCESSED / name
        self.reports = Path("reports") / name
        # fidelity.py: the paper as written, or the authors' code path; in the latter their
        # formula is the primary metric, Cohen's kappa beside it (both columns are kept).
        self.fidelity = Fidelity.of(self.config.get("fidelity"), f"protocol.{name}.fidelity")
        self.primary = self.fidelity.primary_metric
        # Figure bands: the 95% interval of the mean over predicates, or the authors' error bar.
        self.bands = self.config.get("bands", "ci")
        if self.bands not in figures.BANDS:
            raise DataError("params.yaml", f"protocol.{name}.bands must be one of {', '.join(figures.BANDS)}, got {self.bands!r}")

    REFERENCE_CLASSIFIER: dict = {}

    def setting(self) -> dict:
        """(fidelity, classifier) for the claims table."""
        fidelity, classifier = claims.setting(self.config, self.REFERENCE_CLASSIFIER)
        return {"fidelity": fidelity, "classifier": classifier, "primary": self.primary}

    @property
    def sensorimotor_figure(self) -> Path:
        """Figure 1b of this protocol (its weights depend on the protocol's classifier and
        fidelity): ``reports/<protocol>/sensorimotor_mds.png``, written by the contexts stage."""
        return self.reports / "sensorimotor_mds.png"

    @property
    def figures(self) -> Path:
        """The report stage's figures (one folder per protocol, a declared DVC output)."""
        return self.reports / "figures"

    def similarity(self) -> pd.DataFrame:
        return similarity.read_similarity(PROCESSED / "embedding" / self.dataset_name / "similarity.parquet")

    def figure1(self, known: pd.DataFrame) -> dict:
        """Figure 1b: MDS of the predicates' vectors of context kappas (Euclidean), and the
        structure it shares with the word embedding (Spearman, Mantel p)."""
        distances = pd.DataFrame(squareform(pdist(known.to_numpy())), index=known.index, columns=known.index)
        coords = projection.mds(distances, seed=self.seed)
        path = self.sensorimotor_figure
        projection.plot(coords, path, f"{self.dataset_name}: predicates by their context kappas (Euclidean), MDS", self.ds.predicate_types)
        return mantel(1.0 - self.similarity(), distances, permutations=999, seed=self.seed)


class BudgetExperiment(Experiment):
    """Exp 2 (exp2.py): fixed split, time budgets, the state graph, nested re-estimation."""

    def __init__(self, name: str, params: dict):
        super().__init__(name, params)
        self.estimator = params["estimator"]
        self.setup = exp2.Setup.of(self.ds, self.config.get("predicates"), self.fidelity)

    def contexts(self, jobs: int) -> dict[str, pd.DataFrame]:
        return {
            "reliability": exp2.context_weights(self.setup, self.spec, jobs),
            "heldout": exp2.heldout_weights(self.setup, self.spec, jobs),
        }

    def known_weights(self, tables: dict[str, pd.DataFrame]) -> pd.DataFrame:
        return exp2.wide(tables["reliability"], datasets.EXPLORED)

    def surrogate(self, tables: dict[str, pd.DataFrame]) -> dict[str, pd.DataFrame]:
        e = self.estimator
        context_weights, values = exp2.surrogate_values(
            self.setup, tables["reliability"], self.similarity(), e["names"], e["k"], e["epsilon"], e["value"],
            self.config["repetitions"], self.seed, tables.get("heldout"),
        )
        return {"context_weights": context_weights, "behavior_values": values}

    def policies(self, surrogate: dict[str, pd.DataFrame], jobs: int) -> pd.DataFrame:
        c = self.config
        return exp2.sample_policies(self.setup, surrogate["behavior_values"], c["budgets"], c["repetitions"], c["n_walks"], self.seed, jobs)

    def evaluate(self, tables: dict[str, pd.DataFrame], policies: pd.DataFrame, jobs: int) -> pd.DataFrame:
        return exp2.evaluate(self.setup, policies, self.spec, jobs)

    def scores(self, decided: pd.DataFrame) -> pd.DataFrame:
        return exp2.scores(decided)

    def per_predicate(self, scores: pd.DataFrame) -> pd.DataFrame:
        return exp2.per_predicate(scores)

    REFERENCE_CLASSIFIER = {"kernel": "linear", "C": 1.0, "gamma": "scale"}

    def report(self, per_predicate: pd.DataFrame) -> tuple[dict, dict, str]:
        """(metrics, extra metrics, markdown summary); writes Figure 8 and the plot series."""
        metrics = exp2.summary(per_predicate, self.seed, self.primary)
        rows = exp2.plot_rows(metrics)
        value = self.fidelity.value(self.estimator["value"])
        figures.lines_with_bands(
            figures.band_series(rows, "estimator", "budget", self.primary, self.bands),
            self.figures / "kappa_by_budget.png",
            f"{self.name} ({self.dataset_name}, fidelity {self.fidelity.mode}): {scoring.METRIC_NAMES[self.primary]} by budget, values '{value}'",
            "time budget per object (s)",
            ylabel=scoring.METRIC_NAMES[self.primary],
        )
        found = claims.budget_claims(per_predicate, self.primary, self.seed)
        summary = exp2.summary_markdown(metrics, value, f"{self.name} ({self.dataset_name}, fidelity {self.fidelity.mode})")
        summary += "\n## The paper's claims\n\n" + claims.markdown({self.name: {**self.setting(), "claims": found}})
        return metrics, {"series": rows, "claims": found, "setting": self.setting()}, summary


class CountExperiment(Experiment):
    """Exp 1 (exp1.py): random explored sets per run, N distinct behaviors, no time budget."""

    def __init__(self, name: str, params: dict):
        super().__init__(name, params)
        if self.fidelity.authors:
            raise DataError("params.yaml", f"protocol.{name}.fidelity: 'authors' is defined for Exp 2 (kind budget) only")
        c = self.config
        self.setup = exp1.Setup.of(self.ds, c["runs"], c["n_explored"], self.seed, c.get("predicates"), c.get("explored_sampling", "stratified"))
        self.counts = c.get("behavior_counts") or list(range(1, len(self.setup.behaviors) + 1))

    def contexts(self, jobs: int) -> dict[str, pd.DataFrame]:
        weights, means = exp1.run_tables(self.setup, self.spec, jobs)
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
        e = self.params["estimator"]
        values = exp1.behavior_value_table(self.setup, tables["reliability"], self.similarities(), self.config["k"], e["epsilon"], e["value"])
        return {"behavior_values": values}

    def policies(self, surrogate: dict[str, pd.DataFrame], jobs: int) -> pd.DataFrame:
        return exp1.sample_behaviors(self.setup, surrogate["behavior_values"], self.counts)

    def evaluate(self, tables: dict[str, pd.DataFrame], policies: pd.DataFrame, jobs: int) -> pd.DataFrame:
        return exp1.evaluate(self.setup, tables["reliability"], tables["test_means"], policies)

    TRIAL = ["method", "n_behaviors", "predicate", "run"]

    def scores(self, decided: pd.DataFrame) -> pd.DataFrame:
        return scoring.scores(decided, self.TRIAL)

    def per_predicate(self, scores: pd.DataFrame) -> pd.DataFrame:
        table = scoring.per_predicate(scores, self.TRIAL[:3], "run")
        return table.assign(type=table["predicate"].map(self.ds.predicate_types))

    REFERENCE_CLASSIFIER = {"kernel": "rbf", "C": 1.0, "gamma": "scale"}

    def report(self, per_predicate: pd.DataFrame) -> tuple[dict, dict, str]:
        threshold = float(self.config.get("kappa_threshold", 0.95))
        types = sorted({t for t in self.ds.predicate_types.values()})
        primary = self.primary
        metrics = scoring.summary(per_predicate, ["method", "n_behaviors"], self.seed, primary)
        panels: dict = {t: {} for t in types}
        for (method, n), group in per_predicate.groupby(["method", "n_behaviors"], sort=False):
            entry = metrics[str(method)][str(int(n))]
            entry["by_type"] = {}
            for t in types:
                values = group.loc[group["type"] == t, primary]
                mean, low, high = stats.mean_interval(values.to_numpy(), self.seed, ("type", primary, method, int(n), t))
                spread = float(group.loc[group["type"] == t, "kappa_std" if primary == "kappa" else "kappa_reference_std"].fillna(0).mean())
                entry["by_type"][t] = round(mean, 6)
                entry.setdefault("by_type_ci", {})[t] = [round(low, 6), round(high, 6)]
                if not str(method).startswith("guided["):
                    low, high = (low, high) if self.bands == "ci" else (mean - spread, mean + spread)
                    panels[t].setdefault(str(method), []).append((int(n), mean, *figures.band_limits(mean, low, high)))
        reach = {
            method: {t: next((int(n) for n, cell in sorted(cells.items(), key=lambda kv: int(kv[0])) if cell["by_type"][t] > threshold), None) for t in types}
            for method, cells in metrics.items()
        }
        figures.panels(panels, self.figures / "kappa_by_behaviors.png",
                       f"{self.name} ({self.dataset_name}): {scoring.METRIC_NAMES[primary]} by number of behaviors", "behaviors N",
                       ylabel=scoring.METRIC_NAMES[primary], bands=self.bands)
        first = per_predicate[per_predicate["n_behaviors"] == min(self.counts)]
        bars = {m: dict(zip(g["predicate"], g[primary])) for m, g in first.groupby("method", sort=False) if m.startswith("guided") or m == "random"}
        figures.grouped_bars(bars, self.figures / "kappa_n1.png", f"{self.name}: {scoring.METRIC_NAMES[primary]} per predicate with N = {min(self.counts)}")
        rows = pd.DataFrame([{"method": m, "n_behaviors": int(n), "kappa": c["kappa"], "kappa_reference": c["kappa_reference"], "kappa_spread": c["kappa_spread"],
                              "ci_low": c["ci_low"], "ci_high": c["ci_high"], **{f"kappa_{t}": c["by_type"][t] for t in types}} for m, cells in metrics.items() for n, c in cells.items()])
        n1 = first.pivot(index="predicate", columns="method", values=primary)
        found = claims.count_claims(per_predicate, self.ds.predicate_types, threshold, primary, self.seed, self.setup.sampling)
        sampling = self.setup.sampling_report()
        summary = self._markdown(metrics, reach, threshold, n1, sampling)
        summary += "\n## The paper's claims\n\n" + claims.markdown({self.name: {**self.setting(), "claims": found}})
        extra = {"series": rows, "reach": {"threshold": threshold, "smallest_n": reach}, "n1": n1, "claims": found,
                 "setting": self.setting(), "sampling": sampling}
        return metrics, extra, summary

    def _markdown(self, metrics: dict, reach: dict, threshold: float, n1: pd.DataFrame, sampling: dict) -> str:
        types = sorted({t for t in self.ds.predicate_types.values()})
        counts = sorted({int(n) for cells in metrics.values() for n in cells})
        name = scoring.METRIC_NAMES[self.primary]
        lines = [f"# {self.name} ({self.dataset_name}): {name} by number of behaviors", "",
                 f"Each cell: the mean over predicates [95% bootstrap interval over predicates]. `majority`: each run's",
                 "explored majority label (no skill); `oracle`: the held-out word's own weights on the explored objects;",
                 "`oracle_upper`: its kappas on the test objects themselves (an upper bound, not a method).", "",
                 "| method | " + " | ".join(f"N={n}" for n in counts) + " |", "|---|" + "---|" * len(counts)]
        for m, cells in metrics.items():
            lines.append(f"| {m} | " + " | ".join(f"{cells[str(n)][self.primary]:.3f} [{cells[str(n)]['ci_low']:.2f}, {cells[str(n)]['ci_high']:.2f}]" for n in counts) + " |")
        lines += ["", *scoring.comparison_markdown(metrics, "method", [str(n) for n in counts], "")]
        lines += [f"Smallest N with {name} > {threshold} per predicate type:", "", "| method | " + " | ".join(types) + " |", "|---|" + "---|" * len(types)]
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


KINDS = {"budget": BudgetExperiment, "count": CountExperiment}


def load(name: str, params: dict) -> Experiment:
    protocols = params.get("protocol", {})
    if name not in protocols:
        raise DataError("params.yaml", f"no protocol.{name}; experiments: {sorted(protocols)}")
    kind = protocols[name].get("kind")
    if kind not in KINDS:
        raise DataError("params.yaml", f"protocol.{name}.kind must be one of {sorted(KINDS)}, got {kind!r}")
    return KINDS[kind](name, params)


def read_tables(folder: Path) -> dict[str, pd.DataFrame]:
    return {p.stem: pd.read_parquet(p) for p in sorted(Path(folder).glob("*.parquet"))}
