"""The Exp 2 classifier study: which per-context classifier and which combination of
context decisions (:mod:`guided_exploration.method.decision`) to use, chosen on the explored
objects O_E and their known predicates only.

Selection score of a candidate (classifier, combination): for each known predicate p,
the full-exploration decision kappa on O_E where each held-out object o of O_E is decided
from G_{p,c} trained on O_E \\ {o} (every context, all 5 observations) with weights
re-estimated by nested leave-one-object-out on O_E \\ {o}: exactly the Exp 2 evaluation
(:func:`guided_exploration.method.evaluation.fold_tables` + decisions, every behavior used 5
times) on O_E with the known predicates; the score is the mean over known predicates of
Cohen's kappa. The candidate with the highest score is chosen. The ceiling, the same
computation on O_U with the 48 test predicates, is reported beside it and never read by
the choice.

The work is organised per (classifier, side, context): a training subset's kernel (or
scaled rows) does not depend on the predicate, so one :class:`~.classifiers.Fold` serves
every predicate; the predictions are those of :class:`~.classifiers.KernelCache`, the
ones the evaluate stage makes."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from joblib import Parallel, delayed

from guided_exploration.common.errors import DataError
from guided_exploration.common.kappa import cohen_kappa_counts, confusion_counts, reference_kappa_counts, weight_counts
from guided_exploration.common.plotting import pyplot, save
from guided_exploration.common.progress import progress
from guided_exploration.datasets import Dataset
from guided_exploration.method.classifiers import ClassifierSpec, KernelCache
from guided_exploration.method.decision import combine_decide
from guided_exploration.method.fits import SideFits
from guided_exploration.method.reliability import label_vector, observation_rows
from guided_exploration.protocols.budget import fits as fit_sets


@dataclass(frozen=True)
class SideTables:
    """One classifier on one side (objects, predicates), with all observations:
    arrays [predicate, context, object] (``loo_kappa`` [predicate, context], unclipped)."""

    predicates: tuple[str, ...]
    contexts: tuple[str, ...]
    labels: np.ndarray  # [predicate, object] in +-1
    outer_mean: np.ndarray
    nested_kappa: np.ndarray
    loo_kappa: np.ndarray

    @classmethod
    def of_fits(cls, side: SideFits) -> SideTables:
        """A fit set's side with every observation (its last n): the tables _context_task computes."""
        counts = side.loo_counts()
        return cls(
            predicates=side.predicates,
            contexts=side.contexts,
            labels=side.labels,
            outer_mean=side.outer_mean()[:, :, -1],
            nested_kappa=weight_counts(*np.moveaxis(side.nested[:, :, -1], -1, 0)),
            loo_kappa=cohen_kappa_counts(*np.moveaxis(counts, -1, 0)),
        )


def _context_task(spec: ClassifierSpec, cube: np.ndarray, labels: np.ndarray, nested: bool = True):
    """One context, every predicate (``labels`` [predicate, object]): the outer means,
    the nested kappas (clipped) and the leave-one-object-out kappa (unclipped), with
    every object's ``n_trials`` observations; the fits of evaluation._context_tables at
    n = n_trials."""
    n_objects, n_trials, _ = cube.shape
    n_predicates = len(labels)
    cache = KernelCache(spec, cube.reshape(n_objects * n_trials, -1))
    rows = observation_rows((n_objects, n_trials), n_trials)
    others = ~np.eye(n_objects, dtype=bool)
    outer = np.zeros((n_predicates, n_objects, n_trials), dtype=np.int8)
    for o in range(n_objects):
        outer[:, o] = cache.predict_each(rows[others[o]].ravel(), rows[o], labels[:, others[o]], n_trials)
    truth = np.repeat(labels, n_trials, axis=1)
    loo = cohen_kappa_counts(*confusion_counts(truth, outer.reshape(n_predicates, -1)))
    if not nested:
        return None, None, loo
    pair = np.zeros((n_predicates, n_objects, n_objects, n_trials), dtype=np.int8)
    for o in range(n_objects):
        for i in range(o + 1, n_objects):
            keep = others[o] & others[i]
            predicted = cache.predict_each(
                rows[keep].ravel(), np.concatenate([rows[o], rows[i]]), labels[:, keep], n_trials
            )
            pair[:, i, o], pair[:, o, i] = predicted[:, :n_trials], predicted[:, n_trials:]
    positive = (labels > 0)[:, None, :, None]  # [p, o, i, trial]
    said = pair > 0
    inside = others[None, :, :, None]
    tp = (positive & said & inside).sum(axis=(2, 3))
    fp = (~positive & said & inside).sum(axis=(2, 3))
    fn = (positive & ~said & inside).sum(axis=(2, 3))
    tn = (~positive & ~said & inside).sum(axis=(2, 3))
    weights = np.maximum(0.0, cohen_kappa_counts(tp, fp, fn, tn))  # [p, o]
    return outer.mean(axis=2), weights, loo


def side_tables(
    ds: Dataset,
    specs: dict[str, ClassifierSpec],
    predicates: list[str],
    objects: np.ndarray,
    contexts: list[str],
    jobs: int = 1,
    desc: str = "classifier study",
    context_only: tuple[str, ...] = (),
    shared: dict[str, SideFits] | None = None,
) -> dict[str, SideTables]:
    """:class:`SideTables` per classifier for ``predicates`` on ``objects``: one task per
    (classifier, context); results do not depend on ``jobs``. Classifiers in
    ``context_only`` get the leave-one-object-out kappas only (outer_mean and
    nested_kappa None); those in ``shared`` (a fit set's side of the same classifier,
    protocols/budget/fits.py) are read from it, not fit."""
    shared = shared or {}
    labels = np.stack([label_vector(ds, p, objects) for p in predicates])
    cubes = {c: ds.observations[c].cube(objects) for c in contexts}
    keys = [(name, c) for name in specs if name not in shared for c in contexts]
    tasks = (delayed(_context_task)(specs[name], cubes[c], labels, name not in context_only) for name, c in keys)
    results = dict(zip(keys, progress(Parallel(n_jobs=jobs, return_as="generator")(tasks), total=len(keys), desc=desc)))
    out = {}
    for name in specs:
        if name in shared:
            out[name] = SideTables.of_fits(shared[name])
            continue
        parts = [results[(name, c)] for c in contexts]
        full = name not in context_only
        out[name] = SideTables(
            predicates=tuple(predicates),
            contexts=tuple(contexts),
            labels=labels,
            outer_mean=np.stack([p[0] for p in parts], axis=1) if full else None,
            nested_kappa=np.stack([p[1] for p in parts], axis=1) if full else None,
            loo_kappa=np.stack([p[2] for p in parts], axis=1),
        )
    return out


def full_exploration_scores(tables: SideTables, combine: str = "eq1", param: float | None = None) -> dict:
    """Every context explored 5 times: per-predicate decisions on the side's objects
    (nested weights, combination), Cohen's kappa and the authors' formula, averaged."""
    weights = np.swapaxes(tables.nested_kappa, 1, 2)  # [p, o, c]
    means = np.swapaxes(tables.outer_mean, 1, 2)
    decided = combine_decide(weights, means, combine, param)  # [p, o]
    counts = confusion_counts(tables.labels, decided)
    kappa = cohen_kappa_counts(*counts)
    reference = reference_kappa_counts(*counts)
    return {"kappa": float(kappa.mean()), "kappa_reference": float(reference.mean()), "per_predicate": kappa}


def context_kappa_summary(tables: SideTables) -> dict:
    """The per-(predicate, context) leave-one-object-out kappas: quartiles (unclipped),
    the fraction of weights 0 after clipping, and the mean over predicates of the best
    context's kappa."""
    k = tables.loo_kappa
    q1, median, q3 = np.quantile(k, [0.25, 0.5, 0.75])
    return {
        "known_context_kappa_median": float(median),
        "known_context_kappa_q1": float(q1),
        "known_context_kappa_q3": float(q3),
        "known_weight_zero_fraction": float((k <= 0).mean()),
        "known_best_context_kappa_mean": float(k.max(axis=1).mean()),
    }


def parse_study(config: dict) -> tuple[dict[str, ClassifierSpec], dict[str, tuple[str, float | None]]]:
    """Candidate classifiers and combinations from ``classifier_study`` (errors name the key)."""
    candidates = config.get("candidates") or {}
    if not candidates:
        raise DataError("params.yaml", "classifier_study.candidates is empty")
    specs = {
        str(n): ClassifierSpec.from_params(c, where=f"classifier_study.candidates.{n}") for n, c in candidates.items()
    }
    combines = {}
    for n, c in (config.get("combines") or {"eq1": {"combine": "eq1"}}).items():
        spec = ClassifierSpec.from_params(c, where=f"classifier_study.combines.{n}")
        combines[str(n)] = (spec.combine, spec.combine_param)
    return specs, combines


def select(
    explored: dict[str, SideTables], combines: dict[str, tuple[str, float | None]]
) -> tuple[dict, tuple[str, str]]:
    """Selection scores on O_E for every (classifier, combination) and the chosen pair
    (highest score; the first listed on a tie). Reads nothing but the O_E tables."""
    scores = {
        (name, cname): full_exploration_scores(tables, *combine)["kappa"]
        for name, tables in explored.items()
        if tables.nested_kappa is not None
        for cname, combine in combines.items()
    }
    best = max(scores.values())
    chosen = next(key for key, value in scores.items() if value == best)
    return scores, chosen


def _shared(folders, ds, specs, setup, known, test, contexts) -> dict[str, dict[str, SideFits]]:
    """Per candidate of ``specs``, both sides of the first fit set in ``folders`` that is
    exactly what the study would fit for it (every observation, nested counts)."""
    n_trials = next(iter(setup.cubes().values())).shape[1]
    needs = {
        fit_sets.EXPLORED_SIDE: (setup.explored, known),
        fit_sets.UNEXPLORED_SIDE: (setup.unexplored, test),
    }
    out = {}
    for name, spec in specs.items():
        for folder in folders:
            sides = {
                side: fit_sets.side_for(folder, ds, spec, side, objects, predicates, contexts, (n_trials,), True)[0]
                for side, (objects, predicates) in needs.items()
            }
            if all(s is not None for s in sides.values()):
                print(f"classifier study: {name} read from {folder}")
                out[name] = sides
                break
    return out


def candidate_name(classifier: str, combine: str) -> str:
    return classifier if combine == "eq1" else f"{classifier}+{combine}"


def run_study(
    ds: Dataset,
    setup,
    config: dict,
    jobs: int = 1,
    test_predicates: list[str] | None = None,
    folders: list | None = None,
) -> tuple[dict, dict]:
    """The study: (classifiers.json content, extra: per-predicate tables). ``setup`` is an
    :class:`guided_exploration.exp2.Setup`; the choice reads O_E only, the ceilings O_U.
    A candidate whose classifier is a fit set's of ``folders`` (protocols/budget/fits.py)
    reads its tables from it instead of fitting."""
    specs, combines = parse_study(config)
    context_only = tuple(config.get("context_only") or ())
    unknown = sorted(set(context_only) - set(specs))
    if unknown:
        raise DataError("params.yaml", f"classifier_study.context_only: {unknown[0]!r} is not a candidate")
    known = list(config.get("known") or setup.known)
    contexts = list(setup.context_behavior.index)
    test = list(test_predicates or setup.test)
    full = {n: s for n, s in specs.items() if n not in context_only}
    shared = _shared(folders or [], ds, full, setup, known, test, contexts)
    explored = side_tables(
        ds,
        specs,
        known,
        setup.explored,
        contexts,
        jobs,
        "study: O_E, known predicates",
        context_only,
        {n: sides[fit_sets.EXPLORED_SIDE] for n, sides in shared.items()},
    )
    scores, chosen = select(explored, combines)
    unexplored = side_tables(
        ds,
        full,
        test,
        setup.unexplored,
        contexts,
        jobs,
        "study: O_U, test predicates",
        (),
        {n: sides[fit_sets.UNEXPLORED_SIDE] for n, sides in shared.items()},
    )
    out = {}
    for name, spec in specs.items():
        summary = context_kappa_summary(explored[name])
        for cname, combine in combines.items():
            if name in context_only and cname != next(iter(combines)):
                continue
            ceiling = (
                full_exploration_scores(unexplored[name], *combine)
                if name in full
                else {"kappa": None, "kappa_reference": None}
            )
            params = {
                "model": spec.model,
                "kernel": spec.kernel,
                "C": spec.C,
                "gamma": spec.gamma,
                "scale": spec.scale,
                "class_weight": spec.class_weight,
                "combine": combine[0],
                "combine_param": combine[1],
            }
            out[candidate_name(name, cname)] = {
                **summary,
                "selection_score": scores.get((name, cname)),
                "ceiling": ceiling["kappa"],
                "ceiling_reference": ceiling["kappa_reference"],
                "evaluated": "context kappas only (classifier_study.context_only)" if name in context_only else "full",
                "chosen": (name, cname) == chosen,
                "classifier": name,
                "combination": cname,
                "params": params,
                "n_known_predicates": len(known),
                "n_test_predicates": len(test),
            }
    for entry in out.values():
        for key, value in entry.items():
            if isinstance(value, float):
                entry[key] = round(value, 6)
    return out, {"explored": explored, "unexplored": unexplored}


def markdown(results: dict) -> str:
    lines = [
        "# Exp 2 classifier study",
        "",
        "Chosen on O_E only: selection score = mean over the known predicates of the full-exploration",
        "decision kappa on O_E (each held-out O_E object decided with weights re-estimated by nested",
        "leave-one-object-out on the other O_E objects). Context kappa = per-(known predicate, context)",
        "leave-one-object-out Cohen's kappa on O_E (unclipped), quartiles. Ceiling = the Exp 2 protocol",
        "on O_U with every behavior explored 5 times, Cohen's kappa averaged over the test predicates",
        "(reference = the authors' (acc - 1/n)/(1 - 1/n)); never read by the choice.",
        "",
        "| candidate | classifier | combination | context kappa median [q1, q3] | weights 0 | best context (mean) | "
        "selection score (O_E) | ceiling (O_U) | ceiling, authors' formula | chosen |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, r in results.items():
        p = r["params"]
        label = (
            ClassifierSpec(
                kernel=p["kernel"],
                C=p["C"],
                gamma=p["gamma"],
                model=p["model"],
                scale=p["scale"],
                class_weight=p["class_weight"],
            )
            .label()
            .split(" · ")[0]
        )
        combination = p["combine"] if p["combine"] == "eq1" else f"{p['combine']} {p['combine_param']:g}"
        if r["selection_score"] is None:
            lines.append(
                f"| {name} | {label} | - | {r['known_context_kappa_median']:.3f} [{r['known_context_kappa_q1']:.3f}, "
                f"{r['known_context_kappa_q3']:.3f}] "
                f"| {r['known_weight_zero_fraction']:.2f} | {r['known_best_context_kappa_mean']:.3f} | not run | not "
                "run | not run | |"
            )
            continue
        lines.append(
            f"| {name} | {label} | {combination} | {r['known_context_kappa_median']:.3f} "
            f"[{r['known_context_kappa_q1']:.3f}, {r['known_context_kappa_q3']:.3f}] "
            f"| {r['known_weight_zero_fraction']:.2f} | {r['known_best_context_kappa_mean']:.3f} | "
            f"{r['selection_score']:.3f} | {r['ceiling']:.3f} "
            f"| {r['ceiling_reference']:.3f} | {'**yes**' if r['chosen'] else ''} |"
        )
    any_entry = next(iter(results.values()))
    lines += [
        "",
        f"{any_entry['n_known_predicates']} known predicates on O_E, {any_entry['n_test_predicates']} test "
        "predicates on O_U.",
    ]
    return "\n".join(lines) + "\n"


def figure(results: dict, path) -> None:
    """Selection score (O_E) against ceiling (O_U), one point per candidate."""
    fig, ax = pyplot().subplots(figsize=(8, 6))
    for name, r in results.items():
        if r["selection_score"] is None:
            continue
        eq1 = r["params"]["combine"] == "eq1"
        ax.scatter(
            r["selection_score"],
            r["ceiling"],
            marker="o" if eq1 else "^",
            s=80 if r["chosen"] else 30,
            color="tab:red" if r["chosen"] else ("tab:blue" if eq1 else "tab:gray"),
            zorder=3,
        )
        if eq1 or r["chosen"]:
            ax.annotate(
                name, (r["selection_score"], r["ceiling"]), fontsize=7, xytext=(3, 3), textcoords="offset points"
            )
    ax.axhline(0.25, color="tab:green", linestyle=":", label="goal: ceiling 0.25")
    ax.set_xlabel("selection score: full-exploration kappa on O_E, known predicates (nested LOO)")
    ax.set_ylabel("ceiling: full-exploration kappa on O_U, test predicates")
    ax.set_title("Exp 2 classifier study (circles: Eq. 1; triangles: other combinations; red: chosen)")
    ax.legend(loc="lower right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save(fig, path)
