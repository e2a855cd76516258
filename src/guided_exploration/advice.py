"""Which behaviors for a new word? (``guided-exploration plan WORD``): from the known
predicates the pipeline trained (``dvc repro contexts``), the nearest known predicates
(Eq. 2), the surrogate context weights (Eq. 3, 5, 6), the behavior values (Eq. 4) and the
exploration sequence chosen within the budget, with what the adaptive rules made of such
a budget in Exp 2."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from guided_exploration import datasets, protocols
from guided_exploration.common import yamlfile
from guided_exploration.common.errors import DataError
from guided_exploration.common.records import stage_address
from guided_exploration.common.seeding import task_rng
from guided_exploration.datasets.graph import BehaviorGraph
from guided_exploration.embedding import similarity
from guided_exploration.embedding import vectors as embeddings
from guided_exploration.method.policies import choose_policy
from guided_exploration.method.surrogate import (
    ESTIMATORS,
    SurrogateInputs,
    behavior_values,
    behavior_weights,
    build,
    needing,
)

PARAMS = Path("params.yaml")


PROCESSED = Path("data/processed")


LEXICAL = needing("similarity")


ANNOTATED = needing("annotations")


NORMED = needing("norms")


DESCRIBED = needing("descriptions")


# The oracles need the word's own weights measured on objects: what a new word lacks.
PLAN_ESTIMATORS = [name for name, cls in ESTIMATORS.items() if not cls.measured]


N_WALKS = 100


TOP_CONTEXTS = 8


class UsageError(Exception):
    """A command-line value that cannot be used; exit status 2."""


def read_params(path: Path = PARAMS) -> dict:
    if not path.is_file():
        raise DataError(path, "not found: run guided-exploration from the repository root")
    return yamlfile.read(path)


def experiment_of(dataset: str | None, config: dict) -> tuple[str, dict]:
    """The experiment (protocol.<name>) whose known predicates the plan uses: the first
    on ``dataset``, time budgets first; without ``dataset`` the first with budgets."""
    protocols_ = sorted(
        ((n, protocols.protocol_config(n, config)) for n in config.get("protocol") or {}),
        key=lambda item: item[1].get("kind") != "budget",
    )
    for name, protocol in protocols_:
        if dataset is None or protocol.get("dataset") == dataset:
            return name, protocol
    ingested = sorted(p.parent.name for p in PROCESSED.glob("*/dataset.json"))
    trained = ", ".join(sorted({p.get("dataset") for _, p in protocols_})) or "none"
    if dataset in ingested:
        raise UsageError(
            f"no experiment of params.yaml runs on dataset {dataset!r}, so none trained its known predicates; they "
            f"run on: {trained}"
        )
    raise UsageError(
        f"unknown dataset {dataset!r}; ingested: {', '.join(ingested) or 'none'}; "
        f"the experiments of params.yaml run on: {trained} (`make repro` ingests and trains them)"
    )


def known_weights(ds: datasets.Dataset, experiment: str) -> pd.DataFrame:
    """w_{p,c} of the known predicates, measured on explored objects by the contexts
    stage (Exp 1: averaged over its runs)."""
    path = protocols.base.PROTOCOLS / experiment / "contexts" / "reliability.parquet"
    if not path.is_file():
        stage = stage_address("contexts", experiment)
        raise DataError(path, f"no reliability weights of the known predicates: run `dvc repro {stage}`")
    weights = pd.read_parquet(path)
    explored = weights[weights["objects"] == datasets.EXPLORED]
    known = explored.pivot_table(index="predicate", columns="context", values="weight", aggfunc="mean")
    contexts = ds.contexts.loc[ds.contexts["enabled"], "context"]
    missing = sorted(set(contexts) - set(known.columns))
    if known.empty or missing:
        stage = stage_address("contexts", experiment)
        raise DataError(path, f"does not match the contexts of {ds.name}: run `dvc repro {stage}`")
    return known[list(contexts)]


def parse_annotation(text: str | None, behaviors: list[str], dataset: str) -> list[str] | None:
    """--annotation look,grasp: the behaviors a person would use for the word."""
    if text is None:
        return None
    listed = list(dict.fromkeys(b.strip() for b in text.split(",") if b.strip()))
    unknown = [b for b in listed if b not in behaviors]
    if unknown:
        raise UsageError(
            f"--annotation: unknown behavior {unknown[0]!r}; {dataset}'s behaviors: {', '.join(behaviors)}"
        )
    if not listed:
        raise UsageError(f"--annotation names no behavior; {dataset}'s behaviors: {', '.join(behaviors)}")
    return listed


def plan(
    word: str,
    ds: datasets.Dataset,
    known: pd.DataFrame,
    poscos: pd.DataFrame,
    annotation: list[str] | None,
    estimator: str,
    budget: float,
    k: int,
    epsilon: float,
    value: str,
    n_walks: int,
    seed: int,
    behavior_similarity: pd.DataFrame | None = None,
) -> dict:
    """The plan for ``word``: neighbours, context weights, behavior values and the chosen
    sequence, with notes on every fallback. ``known`` holds w_{p,c} of the known
    predicates (``word`` left out), ``poscos`` the similarity of ``word`` and them,
    ``annotation`` the behaviors with A(word, b) = 1 (the others 0),
    ``behavior_similarity`` the cosine of ``word`` and each behavior's description (text,
    text+lex); norms reads the dataset's modality norms."""
    notes = []
    if word in known.index:
        notes.append(f"'{word}' is a known predicate of {ds.name}: left out of the known predicates, as if new")
        known = known.drop(index=word)
    graph = BehaviorGraph.from_tables(ds.behaviors, ds.transitions, ds.initial_state, ds.max_uses)
    behaviors = list(graph.behaviors)
    annotations = None
    if annotation is not None:
        annotations = pd.DataFrame([[float(b in annotation) for b in behaviors]], index=[word], columns=behaviors)
        if estimator not in ANNOTATED:
            notes.append(f"--annotation is not used by estimator {estimator}")
    enabled = ds.contexts[ds.contexts["enabled"]].set_index("context")
    context_behavior = enabled["behavior"]
    norms = None if ds.modality_norms is None else ds.modality_norms.set_index("word")
    inputs = SurrogateInputs(
        context_behavior,
        known_weights=known,
        similarity=poscos,
        annotations=annotations,
        context_modality=enabled["modality"],
        norms=norms,
        behavior_similarity=behavior_similarity,
    )
    fitted = build(estimator, {"k": k}).fit(inputs)
    if estimator in NORMED + DESCRIBED and fitted.falls_back(word):
        why = (
            f"'{word}' is not in {ds.name}'s modality norms"
            if estimator in NORMED
            else f"no word vector for '{word}' or no description near it"
        )
        notes.append(f"{why}: {estimator} falls back to uniform" + (" (times lex)" if estimator in LEXICAL else ""))
    neighbours = similarity.top_k_neighbours(poscos, word, list(known.index), k)
    if neighbours.empty:
        falls_back = {
            "lex": ": lex falls back to uniform context weights",
            "ba+lex": ": ba+lex uses the annotation alone",
        }
        notes.append(f"no word vector for '{word}', hence no nearest known predicates{falls_back.get(estimator, '')}")
    weights = fitted.context_weights(word, task_rng(seed, "plan-weights", word))
    behavior_weight = behavior_weights(weights, context_behavior)
    seconds = ds.behaviors.set_index("behavior")["seconds"].astype(float)
    values = behavior_values(behavior_weight, seconds, epsilon, value)
    sequence = list(
        choose_policy(graph, values[behaviors], budget, task_rng(seed, "plan", word, repr(float(budget))), n_walks)
    )
    if not sequence:
        quickest = seconds.idxmin()
        if budget < seconds[quickest]:
            notes.append(
                f"the budget of {budget:g} s is below every behavior (the quickest, {quickest}, takes "
                f"{seconds[quickest]:g} s): nothing to explore"
            )
        else:
            notes.append(
                f"no behavior available in state '{graph.initial_state}' fits within {budget:g} s: nothing to explore"
            )
    return {
        "word": word,
        "dataset": ds.name,
        "estimator": estimator,
        "k": k,
        "epsilon": epsilon,
        "value": value,
        "budget": budget,
        "neighbours": [{"predicate": p, "poscos": round(float(s), 6)} for p, s in neighbours.items()],
        "annotation": annotation,
        "context_weights": {
            c: round(float(w), 6) for c, w in weights.sort_values(ascending=False, kind="stable").items()
        },
        "behaviors": [
            {
                "behavior": b,
                "seconds": float(seconds[b]),
                "weight": round(float(behavior_weight[b]), 6),
                "value": round(float(values[b]), 6),
            }
            for b in behaviors
        ],
        "sequence": sequence,
        "seconds": round(float(sum(seconds[b] for b in sequence)), 6),
        "notes": notes,
    }


def similarity_to_known(word: str, known: list[str], config: dict) -> tuple[pd.DataFrame, str]:
    """poscos over ``word`` and the known predicates from the configured embedding, and
    how the word's vector was found (or why not)."""
    words = [word, *[p for p in known if p != word]]
    kv = embeddings.load_backend(config["embedding"], words=words)
    vectors, coverage = embeddings.predicate_vectors(kv, words)
    row = coverage.set_index("predicate").loc[word]
    status = row["status"] if row["status"] != embeddings.MISSING else f"missing ({row['reason']})"
    return similarity.poscos_matrix(vectors, words), status


def description_similarity(
    word: str, behaviors: list[str], descriptions: dict, config: dict, dataset: str
) -> pd.DataFrame:
    """1 x behavior: the cosine of ``word`` and each behavior's description, as the embed
    stage computes it for the dataset's predicates."""
    described = embeddings.check_descriptions(descriptions, behaviors, f"dataset.{dataset}.descriptions")
    kv = embeddings.load_backend(config["embedding"], words=[word])
    vectors, _ = embeddings.predicate_vectors(kv, [word])
    return similarity.description_cosines(
        vectors, [word], embeddings.description_vectors(config["embedding"], described, kv)
    )


def adaptive_expectation(experiment: str, estimator: str, budget: float) -> dict:
    """What adaptive test-time exploration (adaptive.py) spent per object, and the kappa it
    kept, for ``estimator`` at the measured budget nearest ``budget``: measured on the
    experiment's test predicates by stage beyond (reports/<experiment>/adaptive.json)."""
    path = Path("reports") / experiment / "adaptive.json"
    if not path.is_file():
        stage = stage_address("beyond", experiment)
        raise UsageError(f"--adaptive reads {path}, which stage beyond writes: run `dvc repro {stage}`")
    measured = json.loads(path.read_text())
    if estimator not in measured.get("fixed", {}):
        raise UsageError(
            f"--adaptive: {path} has no estimator {estimator!r}; measured: {', '.join(measured.get('fixed', {}))}"
        )
    cells = measured["fixed"][estimator]
    nearest = min(cells, key=lambda b: abs(float(b) - budget))
    return {
        "source": str(path),
        "budget": float(nearest),
        "policies": {
            policy: {
                k: measured[policy][estimator][nearest][k] for k in ("seconds_per_object", "kappa", "ci_low", "ci_high")
            }
            for policy in measured
            if estimator in measured[policy]
        },
    }


def format_plan(result: dict) -> str:
    word, k = result["word"], result["k"]
    weights = list(result["context_weights"].items())
    shown = weights[:TOP_CONTEXTS]
    wide = max(len(name) for name in [*(n["predicate"] for n in result["neighbours"]), *(c for c, _ in shown)])
    behavior_wide = max(len("behavior"), *(len(b["behavior"]) for b in result["behaviors"]))
    lines = [
        f"Plan to learn '{word}' on {result['dataset']} ({result['experiment']}'s known predicates): "
        f"estimator {result['estimator']}"
        + (f" (k = {k})" if result["estimator"] in LEXICAL else "")
        + f", values '{result['value']}', budget {result['budget']:g} s",
        f"word vector ({result['embedding']['backend']}): {result['embedding']['status']}",
        "",
        f"Nearest known predicates (poscos, Eq. 2; the {k} nearest, ties included):",
    ]
    lines += [f"  {n['predicate']:<{wide}}  {n['poscos']:.3f}" for n in result["neighbours"]] or ["  none"]
    if result["annotation"] is not None:
        lines += ["", f"Behavior annotation A({word}, b) = 1 for: {', '.join(result['annotation'])} (0 for the others)"]
    lines += ["", f"Surrogate context weights w_{{q,c}} (the top {len(shown)} of {len(weights)}):"]
    lines += [f"  {c:<{wide}}  {w:.4f}" for c, w in shown]
    lines += [
        "",
        "Behavior values v(b) (Eq. 4):",
        f"  {'behavior':<{behavior_wide}}  {'seconds':>7}  {'weight':>7}  {'value':>7}",
    ]
    lines += [
        f"  {b['behavior']:<{behavior_wide}}  {b['seconds']:>7.1f}  {b['weight']:>7.4f}  {b['value']:>7.4f}"
        for b in result["behaviors"]
    ]
    sequence = result["sequence"]
    lines += [
        "",
        f"Exploration sequence ({len(sequence)} behaviors, {result['seconds']:.1f} s of {result['budget']:g} s):",
    ]
    lines.append("  " + (" -> ".join(sequence) if sequence else "(empty)"))
    if "adaptive" in result:
        a = result["adaptive"]
        lines += [
            "",
            f"Seconds per object, fixed vs adaptive at test time ({result['estimator']} at {a['budget']:g} s, "
            f"measured on {result['experiment']}'s test predicates, {a['source']}):",
        ]
        lines += [
            f"  {policy:<16}  {c['seconds_per_object']:6.1f} s  kappa {c['kappa']:.3f} [{c['ci_low']:.3f}, "
            f"{c['ci_high']:.3f}]"
            for policy, c in a["policies"].items()
        ]
    lines += [f"note: {note}" for note in result["notes"]]
    return "\n".join(lines)
