"""Controls with a known answer (issue 21, item 3): synthetic Exp 2 datasets in which
guidance must win (a planted positive) or cannot (a null), run through the budget
protocol's own functions at tight budgets, and the plan's claims tested on them.

Each dataset is synthetic.features' feature-level Exp 2 dataset (its predicates the
background: known predicates whose signal lies in random contexts) with ``words`` test
words added. Each word w has a hidden property z_w per object and owns
``planted_dimension`` feature dimensions appended to every context; where w's signal
lives, those dimensions read ``strength`` x z_w (along a random unit direction per
context) plus unit noise per observation, elsewhere noise alone. Its label is z_w above
a threshold (a positive share drawn in [0.3, 0.7], ranked within O_E and within O_U so
both halves hold positives and negatives). ``neighbours`` known predicates per word are
thresholds of the same property (their own share and sign: heavy, light, weighty):

- ``positive``: w's signal lives only in the contexts of one behavior
  (``planted_behaviors`` in turn; press and push: either fits 22 s alone, and neither is
  in the policies equal values give at 22 or 44 s: five looks, at 44 s with grasp and
  drop or grasp, lift and hold);
  its neighbours' vectors lie next to w's, so lex finds them, and they share w's
  behavior; the annotators mark that behavior.
- ``null``: w's signal is in every behavior's contexts at the same strength, so no
  behavior is better than another to find; w's vector lies apart from its neighbours
  (its nearest known predicates are unrelated words) and the annotators mark a behavior
  drawn at random.

``strength`` is the effect-strength knob: 0 makes every word unlearnable, so no
estimator can beat another. A control pools the words of several such datasets (each
its own seed), each word one unit of the plan's signed-rank test.

Why this null and not one with w's signal in a single behavior drawn at random: there
each word's outcome turns on whether a policy happens to read that behavior, so the
paired differences spread widely (SD 0.3 against 0.15 here, measured on 64 words at
strength 4: ba - uniform +0.008 [-0.053, +0.085], inconclusive) and equivalence within
the plan's margin would take several hundred words; with the signal everywhere only the
guidance is taken away."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd
from joblib import Parallel, delayed

from guided_exploration.common import floats
from guided_exploration.common.errors import DataError
from guided_exploration.common.profiles import with_profile
from guided_exploration.common.progress import progress
from guided_exploration.common.seeding import task_rng
from guided_exploration.datasets import Dataset
from guided_exploration.embedding.similarity import poscos_matrix
from guided_exploration.method.classifiers import ClassifierSpec
from guided_exploration.method.surrogate import values as budget_values
from guided_exploration.protocols.budget import contexts as budget_contexts
from guided_exploration.protocols.budget import evaluate as budget_evaluate
from guided_exploration.protocols.budget import policies as budget_policies
from guided_exploration.protocols.budget import setup as budget_setup
from guided_exploration.results import plan
from guided_exploration.synthetic import features as synthetic_features

if TYPE_CHECKING:
    from gensim.models import KeyedVectors  # gensim is imported where it is used: it takes a second

KINDS = ("positive", "null")
BASELINE = "uniform"
# What each control must come out as under the plan's rules (plan._verdict).
EXPECTED = {"positive": "supported", "null": "equivalent"}


@dataclass(frozen=True)
class Settings:
    """The ``controls`` config section (conf/controls/default.yaml says what each key is)."""

    background: dict
    words: int
    neighbours: int
    planted_behaviors: tuple[str, ...]
    planted_dimension: int
    marks: dict
    strength: float
    replicates: dict
    estimators: tuple[str, ...]
    budgets: tuple[float, ...]
    repetitions: int
    n_walks: int
    classifier: dict
    curve: dict
    seed: int = 0

    @classmethod
    def of(cls, config: dict, profile: str | None = None) -> Settings:
        """The section with the selected ``profile``'s overrides applied (``-S
        profile=quick``: its ``profiles.quick``), as a protocol's are."""
        config = with_profile(config, profile)
        missing = [k for k in cls.__dataclass_fields__ if k not in config and k != "seed"]
        if missing:
            raise DataError("params.yaml", f"controls.{missing[0]} is missing")
        fields = {k: config[k] for k in cls.__dataclass_fields__ if k in config}
        for key in ("planted_behaviors", "estimators"):
            fields[key] = tuple(fields[key])
        fields["budgets"] = tuple(float(b) for b in fields["budgets"])
        settings = cls(**fields)
        unknown = sorted(set(settings.planted_behaviors) - set(synthetic_features.BEHAVIORS))
        if unknown:
            raise DataError(
                "params.yaml",
                f"controls.planted_behaviors: {unknown[0]!r} is not one of {list(synthetic_features.BEHAVIORS)}",
            )
        if BASELINE not in settings.estimators:
            raise DataError(
                "params.yaml", f"controls.estimators must include {BASELINE!r}, got {list(settings.estimators)}"
            )
        return settings


def controls_plan(analysis: dict, settings: Settings) -> plan.Plan:
    """The plan's budget claims of an estimator against uniform, as the controls test
    them: on the controls' tight budgets, each in the direction a planted positive makes
    true (``greater``: guidance beats uniform), with the plan's margins and alpha, Holm
    over these claims alone (family ``controls``)."""
    declared = plan.load(analysis)
    claims = tuple(
        replace(c, direction="greater", levels=settings.budgets, family="controls")
        for c in declared.claims
        if c.kind == "budget" and c.b == BASELINE and c.a in settings.estimators
    )
    if not claims:
        raise DataError(
            "params.yaml", f"analysis.claims: no budget claim against {BASELINE} for the controls' estimators"
        )
    return replace(declared, claims=claims)


# the datasets --------------------------------------------------------------------------
def generate(kind: str, strength: float, seed: int, settings: Settings) -> tuple[Dataset, pd.DataFrame, list[str]]:
    """(dataset, poscos similarity over all its predicates, its test words) of one
    control; the same arguments give identical tables."""
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    if not strength >= 0:
        raise ValueError(f"strength must be >= 0, got {strength!r}")
    ds, vectors = synthetic_features.generate_with_vectors(seed=seed, name=f"controls_{kind}", **settings.background)
    rng = task_rng(seed, "controls", kind, repr(float(strength)))
    behaviors = list(ds.behaviors["behavior"])
    n_words, n_objects = settings.words, len(ds.objects)
    words = [f"w{i:02d}" for i in range(n_words)]
    family = {w: [w] + [f"{w}_n{j + 1}" for j in range(settings.neighbours)] for w in words}
    planted = [settings.planted_behaviors[i % len(settings.planted_behaviors)] for i in range(n_words)]
    # Where each word's signal lives: its behavior (positive), or all of them (null).
    lives = [{b} if kind == "positive" else set(behaviors) for b in planted]
    marked = planted if kind == "positive" else list(rng.choice(behaviors, n_words))
    z = rng.normal(size=(n_objects, n_words))

    observations = {}
    for context, obs in ds.observations.items():
        rows = obs.objects
        block = rng.normal(size=(len(rows), n_words * settings.planted_dimension))
        for i in range(n_words):
            if obs.behavior in lives[i]:
                direction = rng.normal(size=settings.planted_dimension)
                direction /= floats.norm(direction)
                columns = slice(i * settings.planted_dimension, (i + 1) * settings.planted_dimension)
                block[:, columns] += strength * z[rows, i, None] * direction
        observations[context] = replace(obs, features=np.hstack([obs.features, block]))

    split = ds.objects.set_index("object")["split"]
    labels, types, marks, new_vectors = [], {}, [], {}
    annotators = sorted(ds.behavior_marks["annotator"].unique(), key=lambda a: int(a[1:]))
    for i, w in enumerate(words):
        centre = rng.normal(size=synthetic_features.VECTOR_SIZE)
        own = centre if kind == "positive" else _orthogonal(rng.normal(size=synthetic_features.VECTOR_SIZE), centre)
        for p in family[w]:
            positive = _threshold(z[:, i] * rng.choice([-1.0, 1.0]), rng.uniform(0.3, 0.7), split.to_numpy())
            labels.append(
                pd.DataFrame(
                    {
                        "predicate": p,
                        "object": ds.objects["object"].to_numpy(),
                        "label": np.where(positive, 1, -1).astype(np.int8),
                        "n_votes": 1,
                        "n_positive_votes": positive.astype(int),
                    }
                )
            )
            types[p] = f"{kind}_{planted[i]}" if kind == "positive" else "null"
            new_vectors[p] = own if p == w else centre + 0.3 * rng.normal(size=synthetic_features.VECTOR_SIZE)
            careful = np.where(np.array(behaviors) == marked[i], settings.marks["marked"], settings.marks["other"])
            for j, annotator in enumerate(annotators):
                # As in synthetic_features, the last annotator marks at random.
                chance = settings.marks["random"] if j == len(annotators) - 1 else careful
                marks.append(
                    pd.DataFrame(
                        {
                            "annotator": annotator,
                            "predicate": p,
                            "behavior": behaviors,
                            "marked": rng.random(len(behaviors)) < chance,
                        }
                    )
                )
    vectors = _with(vectors, new_vectors)
    ds = replace(
        ds,
        observations=observations,
        labels=pd.concat([ds.labels, *labels], ignore_index=True),
        predicate_types={**ds.predicate_types, **types},
        behavior_marks=pd.concat([ds.behavior_marks, *marks], ignore_index=True),
        notes={
            **ds.notes,
            "controls": {
                "kind": kind,
                "strength": float(strength),
                "words": {w: {"signal": sorted(lives[i]), "marked": str(marked[i])} for i, w in enumerate(words)},
            },
        },
    )
    return ds, poscos_matrix(vectors, list(vectors.index_to_key)), words


def _threshold(score: np.ndarray, share: float, split: np.ndarray) -> np.ndarray:
    """score above the (1 - share) quantile of its own half (O_E, O_U) of the objects."""
    positive = np.zeros(len(score), dtype=bool)
    for half in np.unique(split):
        rows = np.flatnonzero(split == half)
        ranks = score[rows].argsort().argsort()
        positive[rows] = ranks >= np.rint((1.0 - share) * len(rows))
    return positive


def _orthogonal(vector: np.ndarray, other: np.ndarray) -> np.ndarray:
    """``vector`` without its component along ``other``: the null's word is as far from
    its family as from any word, so its neighbours are unrelated words."""
    return vector - floats.dot(vector, other) / floats.dot(other, other) * other


def _with(vectors: KeyedVectors, new: dict[str, np.ndarray]) -> KeyedVectors:
    from gensim.models import KeyedVectors

    out = KeyedVectors(vectors.vector_size)
    out.add_vectors(list(vectors.index_to_key) + list(new), np.vstack([vectors.vectors, np.array(list(new.values()))]))
    return out


# the protocol --------------------------------------------------------------------------
def run(kind: str, strength: float, seed: int, settings: Settings, estimator: dict) -> pd.DataFrame:
    """One control dataset through the budget protocol's functions, in this process:
    per (estimator, budget, word) the mean kappa over the repetitions (budget_evaluate.per_predicate),
    words named ``<seed>/<word>`` so that datasets pool."""
    ds, similarity, words = generate(kind, strength, seed, settings)
    setup = budget_setup.Setup.of(ds, words, where="controls")
    spec = ClassifierSpec.from_params(settings.classifier, "controls.classifier")
    weights = budget_contexts.context_weights(setup, spec)
    _, values = budget_values.surrogate_values(
        setup,
        weights,
        similarity,
        list(settings.estimators),
        estimator["k"],
        estimator["epsilon"],
        estimator["value"],
        settings.repetitions,
        seed,
    )
    policies = budget_policies.sample_policies(
        setup, values, list(settings.budgets), settings.repetitions, settings.n_walks, seed
    )
    table = budget_evaluate.per_predicate(
        budget_evaluate.scores(budget_evaluate.evaluate(setup, policies, spec, majority=False))
    )
    return table.assign(predicate=f"{seed}/" + table["predicate"].astype(str))


def assess(tables: list[pd.DataFrame], claims: plan.Plan, metric: str = "kappa") -> dict:
    """The controls' claims (:func:`controls_plan`) on pooled control datasets: each word
    one unit (plan.family), and each estimator's mean ``metric`` per budget described."""
    table = pd.concat(tables, ignore_index=True)
    wide = table.pivot_table(index="predicate", columns=["estimator", "budget"], values=metric, observed=True)
    means = table.groupby(["estimator", "budget"], observed=True)[metric].mean()
    return {
        "n_words": int(len(wide)),
        "claims": [_plain(row) for row in plan.family(claims, "budget", wide)],
        "means": {
            e: {f"{b:g}": round(float(v), 6) for (_, b), v in part.items()} for e, part in means.groupby(level=0)
        },
    }


def _plain(row: dict) -> dict:
    return {k: (v.item() if isinstance(v, np.generic) else v) for k, v in row.items()}


def passed(result: dict, kind: str) -> bool:
    """Whether every claim came out as the control's known answer (:data:`EXPECTED`)."""
    return all(row["verdict"].startswith(EXPECTED[kind]) for row in result["claims"])


def seeds(settings: Settings, kind: str) -> list[int]:
    """The dataset seeds of a control: ``replicates.<kind>`` datasets from ``seed``."""
    return [settings.seed + r for r in range(int(settings.replicates[kind]))]


def curve_seeds(settings: Settings) -> list[int]:
    """One dataset seed per curve repetition, apart from the controls' own."""
    return [settings.seed + 1000 + s for s in range(int(settings.curve["seeds"]))]


def study(settings: Settings, analysis: dict, estimator: dict, jobs: int = 1) -> dict:
    """reports/controls.json: the positive and the null, each its datasets pooled, and the
    power curve (per planted strength and seed, one dataset). Each dataset is one task
    with its own seeds, so the result does not depend on ``jobs``."""
    claims = controls_plan(analysis, settings)
    tasks = {("positive", float(settings.strength), s) for s in seeds(settings, "positive")}
    tasks |= {("null", float(settings.strength), s) for s in seeds(settings, "null")}
    tasks |= {("positive", float(x), s) for x in settings.curve["strengths"] for s in curve_seeds(settings)}
    tasks = sorted(tasks)
    results = Parallel(n_jobs=jobs, return_as="generator")(delayed(run)(*task, settings, estimator) for task in tasks)
    tables = dict(zip(tasks, progress(results, total=len(tasks), desc="controls")))
    out = {}
    for kind in KINDS:
        result = assess([tables[(kind, float(settings.strength), s)] for s in seeds(settings, kind)], claims)
        out[kind] = {
            "strength": float(settings.strength),
            "datasets": seeds(settings, kind),
            **result,
            "expected": EXPECTED[kind],
            "passed": passed(result, kind),
        }
    points = [
        {"strength": float(x), "seed": s, **assess([tables[("positive", float(x), s)]], claims)}
        for x in settings.curve["strengths"]
        for s in curve_seeds(settings)
    ]
    out["curve"] = {"points": points, "summary": curve_summary(points, claims.confidence)}
    out["settings"] = {
        "budgets": list(settings.budgets),
        "estimators": list(settings.estimators),
        "words_per_dataset": settings.words,
        "objects": settings.background["n_objects"],
        "trials": settings.background["trials"],
        "repetitions": settings.repetitions,
        "alpha": claims.alpha,
        "margins": {c.a: c.margin for c in claims.claims},
        "datasets": len(tasks),
    }
    return out


def curve_summary(points: list[dict], confidence: float) -> list[dict]:
    """Per (strength, contrast): the seeds' median estimate and interval ends, and the
    share of seeds the plan calls ``supported`` with its Clopper-Pearson interval (which
    stays inside [0, 1])."""
    from scipy.stats import binomtest

    rows = []
    frame = pd.DataFrame([{"strength": p["strength"], **c} for p in points for c in p["claims"]])
    for (strength, contrast), part in frame.groupby(["strength", "contrast"], sort=True):
        supported = int((part["verdict"] == plan.SUPPORTED).sum())
        share = binomtest(supported, len(part)).proportion_ci(confidence, method="exact")
        rows.append(
            {
                "strength": float(strength),
                "contrast": contrast,
                "seeds": int(len(part)),
                "supported": supported,
                "share_supported": supported / len(part),
                "share_ci_low": float(share.low),
                "share_ci_high": float(share.high),
                "estimate": float(part["estimate"].median()),
                "ci_low": float(part["ci_low"].median()),
                "ci_high": float(part["ci_high"].median()),
            }
        )
    return rows
