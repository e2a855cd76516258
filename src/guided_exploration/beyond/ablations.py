"""The authors' unpublished ablations of Exp 2 (``--uniform_costs``, ``--degenerate`` in
leave_one_out_predicate_exp.py), as options of a budget protocol:

- ``uniform_costs: true``: every behavior takes 1 s, and the budgets are rescaled by the
  ratio of the summed behavior times (108/212/316 s of 104.4 s become 8.3/16.2/24.2 s of
  8 s: each behavior once, twice, three times, as before);
- ``preconditions: false``: no state graph, every behavior available at any time (one
  state), the use cap kept.

``protocol.<name>.ablations`` runs such variants beside the protocol, on its estimators of
``ablations.estimators``, over the same classifiers (the evaluator's tables do not depend
on the graph or the times): ``variants: {<name>: {uniform_costs: ..., preconditions: ...}}``.
:func:`table` compares each variant's estimator with the same estimator in the protocol
itself, and each estimator of ``ablations.estimator_rows`` (``prior``, ``lex_all``: the
estimator ablations) with the protocol's ``reference`` estimator, paired over predicates."""

from __future__ import annotations

import numpy as np
import pandas as pd

from guided_exploration.common.errors import DataError
from guided_exploration.datasets.graph import BehaviorGraph
from guided_exploration.results import stats

FLAGS = {"uniform_costs": False, "preconditions": True}
ANYWHERE = "anywhere"


def check_flags(config: dict, where: str) -> None:
    for flag in FLAGS:
        if flag in config and not isinstance(config[flag], bool):
            raise DataError("params.yaml", f"{where}.{flag} must be true or false, got {config[flag]!r}")


def check_ablations(ablations: dict | None, estimators: list[str], where: str) -> None:
    if not ablations:
        return
    if not isinstance(ablations, dict):
        raise DataError("params.yaml", f"{where}.ablations must be a table, got {ablations!r}")
    known = {"variants", "estimators", "estimator_rows", "reference"}
    unknown = sorted(set(ablations) - known)
    if unknown:
        raise DataError(
            "params.yaml", f"{where}.ablations.{unknown[0]}: unknown key; known: {', '.join(sorted(known))}"
        )
    for name, flags in (ablations.get("variants") or {}).items():
        if not isinstance(flags, dict) or not flags or set(flags) - set(FLAGS):
            raise DataError(
                "params.yaml", f"{where}.ablations.variants.{name} must set {' and/or '.join(FLAGS)}, got {flags!r}"
            )
        check_flags(flags, f"{where}.ablations.variants.{name}")
    named = [
        *(ablations.get("estimators") or []),
        *(ablations.get("estimator_rows") or []),
        ablations.get("reference", "lex"),
    ]
    missing = [e for e in named if e not in estimators]
    if missing:
        raise DataError(
            "params.yaml",
            f"{where}.ablations.estimators: {missing[0]!r} is not among the protocol's estimators "
            f"({', '.join(estimators)})",
        )


def variant_graph(graph: BehaviorGraph, uniform_costs: bool = False, preconditions: bool = True) -> BehaviorGraph:
    """``graph`` with every time 1 s and/or without its preconditions."""
    seconds = tuple(1.0 for _ in graph.behaviors) if uniform_costs else graph.seconds
    if preconditions:
        edges, initial = graph.edges, graph.initial_state
    else:
        edges, initial = tuple((b, ANYWHERE, ANYWHERE) for b in graph.behaviors), ANYWHERE
    return BehaviorGraph(graph.behaviors, seconds, edges, initial, graph.max_uses)


def rescaled(budgets: list[float], graph: BehaviorGraph, variant: BehaviorGraph) -> list[float]:
    """The budgets in the variant's times: scaled by the ratio of the summed times."""
    ratio = float(np.sum(variant.seconds)) / float(np.sum(graph.seconds))
    return [round(float(b) * ratio, 6) for b in budgets]


def table(per_predicate: pd.DataFrame, reference: str, seed: int = 0, base: str = "base") -> dict:
    """Per row (``variant`` and ``estimator`` columns of ``per_predicate``; variant
    ``base`` is the protocol itself) and budget step (×1, ×2, ... of the row's budgets):
    kappa, its 95% interval over predicates and the paired difference (Wilcoxon p, Holm
    over the table) from its baseline at the same step: a variant's estimator against
    the same estimator in the protocol, a protocol estimator against ``reference``."""
    rows: dict = {}
    comparisons = []
    frame = per_predicate.copy()
    frame["step"] = frame.groupby(["variant", "estimator"], observed=True)["budget"].rank(method="dense").astype(int)
    kappas = frame.set_index(["variant", "estimator", "step", "predicate"])["kappa"].sort_index()
    for (variant, estimator), part in frame.groupby(["variant", "estimator"], observed=True, sort=False):
        label = estimator if variant == base else f"{estimator} · {variant}"
        against = estimator if variant != base else reference
        row = rows.setdefault(label, {"variant": variant, "estimator": estimator, "baseline": against, "steps": {}})
        if variant == base and estimator == reference:
            row["baseline"] = None
        for step, cell in part.groupby("step"):
            values = cell.set_index("predicate")["kappa"]
            mean, low, high = stats.mean_interval(values.to_numpy(), seed, ("ablation", label, step))
            entry = {
                "budget": float(cell["budget"].iloc[0]),
                "kappa": mean,
                "ci_low": low,
                "ci_high": high,
                "n": int(len(values)),
            }
            if row["baseline"] is not None and (base, against, step) in kappas.index.droplevel("predicate"):
                other = kappas.loc[(base, against, step)]
                paired = pd.concat([values, other], axis=1, join="inner").dropna()
                entry["vs_baseline"] = stats.paired(
                    paired.iloc[:, 0].to_numpy(), paired.iloc[:, 1].to_numpy(), seed, ("ablation", label, step)
                )
                comparisons.append(entry["vs_baseline"])
            row["steps"][str(step)] = entry
    for result, adjusted in zip(comparisons, stats.holm([c["p"] for c in comparisons])):
        result["p_holm"] = float(adjusted)
    return stats.rounded({"reference": reference, "rows": rows})


def markdown(result: dict) -> str:
    reference = result["reference"]
    steps = sorted({s for row in result["rows"].values() for s in row["steps"]}, key=int)
    lines = [
        "| row (baseline) | " + " | ".join(f"×{s} budget" for s in steps) + " |",
        "|---|" + "---|" * len(steps),
    ]
    for label, row in result["rows"].items():
        label = f"{label} ({row['baseline']})" if row["baseline"] else f"{label} (reference)"
        cells = []
        for s in steps:
            c = row["steps"].get(s)
            if c is None:
                cells.append("")
                continue
            text = f"{c['kappa']:.3f} [{c['ci_low']:.3f}, {c['ci_high']:.3f}] @ {c['budget']:.4g} s"
            if "vs_baseline" in c:
                v = c["vs_baseline"]
                text += f"; {v['diff']:+.3f} (Holm p {v['p_holm']:.3g})"
            cells.append(text)
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return (
        f"Cohen's kappa [95% interval over predicates] at each budget step; after the semicolon the paired "
        f"difference from the row's baseline at the same step (Wilcoxon, Holm over the table): a variant's "
        f"estimator against itself in the protocol, an estimator ablation against `{reference}`.\n\n"
        + "\n".join(lines)
        + "\n"
    )


def ablation_per_predicate(fixed: pd.DataFrame, variants: pd.DataFrame, base_rows: list[str]) -> pd.DataFrame:
    """The ablation table's input: the protocol's own per-predicate rows of ``base_rows``
    (variant ``base``) and the variants' per-predicate rows (budget.side_per_predicate)."""
    own = fixed[fixed["estimator"].isin(base_rows)].assign(variant="base")
    return own if variants.empty else pd.concat([own, variants], ignore_index=True)
