"""The claims table: the declared plan (:mod:`plan`) put to the test on every reported
protocol.

Each report stage leaves its per-unit table in reports/verdicts/<protocol>.json
(:func:`units`: the primary metric per estimator, level and predicate). :func:`protocol`
assesses the plan's claims that apply to one protocol (Holm within its families) and
describes, without a test, every level of each claim's contrast (the signed-rank
estimate and interval per budget or N) and, in Exp 1, each predicate type (3-4 words:
too few for any test, see :data:`TYPE_NOTE`). :func:`markdown` lays it out for
reports/claims.md, which the README quotes."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from guided_exploration.results import plan, stats

LEVEL_UNITS = {"budget": ("budget", " s", "predicates"), "count": ("N", "", "words")}
TYPE_NOTE = (
    "Per predicate type (3-4 words each) the contrast is described, not tested: the smallest two-sided "
    "Wilcoxon signed-rank p of n words is 2/2^n (0.25 for 3 words, 0.125 for 4), above 0.05 however large the "
    "effect; the interval of so few words is the range of their Walsh averages, whose real confidence is given."
)


def units(per_predicate: pd.DataFrame, metric: str) -> dict:
    """A protocol's per-unit table for the claims stage: ``metric``, ``units`` (the
    predicates), ``levels`` and ``values`` {estimator: {level: [value per unit]}} (means
    over any other column, e.g. repeated splits; None where a unit has no value), and
    ``types`` {unit: type} where the table has a type column."""
    table = per_predicate.pivot_table(
        index="predicate", columns=["estimator", "budget"], values=metric, aggfunc="mean", observed=True
    ).sort_index()
    values: dict = {}
    for (estimator, level), column in table.items():
        values.setdefault(str(estimator), {})[stats.level(level)] = [None if np.isnan(v) else float(v) for v in column]
    out = {
        "metric": metric,
        "units": [str(u) for u in table.index],
        "levels": sorted({float(level) for _, level in table.columns}),
        "values": values,
    }
    if "type" in per_predicate:
        types = per_predicate.drop_duplicates("predicate").set_index("predicate")["type"].dropna()
        out["types"] = {str(k): str(v) for k, v in types.items()}
    return out


def wide(record: dict) -> pd.DataFrame:
    """:func:`units`' values as a table: index the units, columns (estimator, level)."""
    columns = {(e, float(level)): values for e, by in record["values"].items() for level, values in by.items()}
    frame = pd.DataFrame({k: pd.Series(v, dtype=float) for k, v in columns.items()})
    frame.index = record["units"]
    return frame


def protocol(analysis: plan.Plan, name: str, record: dict) -> dict:
    """One protocol's claims, descriptions and the claims of its kind that do not apply,
    from its :func:`units` record (with its ``kind``, ``fidelity``, ``classifier``)."""
    table = wide(record)
    setting = {
        "protocol": name,
        "fidelity": record["fidelity"],
        "classifier": record["classifier"],
        "kind": record["kind"],
        "metric": record["metric"],
        **({"design": record["design"]} if "design" in record else {}),
    }
    # A claim on another metric than the table's is not tested on it (the table holds the primary one).
    usable = replace(analysis, claims=tuple(c for c in analysis.claims if c.metric in (plan.PRIMARY, record["metric"])))
    found = [{**setting, **row, "metric": record["metric"]} for row in plan.family(usable, record["kind"], table)]
    tested = {row["claim"] for row in found}
    not_applicable = [
        {**setting, "claim": c.id, "text": c.text, "reason": _why_not(c, table, record["metric"])}
        for c in analysis.claims
        if c.kind == record["kind"] and c.id not in tested
    ]
    descriptions = []
    ran = {}
    for estimator, level in table.columns:
        ran.setdefault(estimator, set()).add(level)
    for claim in (c for c in analysis.claims if c.id in tested):
        for level in sorted(ran[claim.a] & ran[claim.b]):
            d = (table[(claim.a, level)] - table[(claim.b, level)]).dropna()
            descriptions.append(
                {
                    **setting,
                    "claim": claim.id,
                    "contrast": claim.contrast,
                    "by": "level",
                    "level": level,
                    **_described(d.to_numpy(), analysis.confidence),
                }
            )
        types = record.get("types") or {}
        d = plan.differences(claim, table)
        for t in sorted(set(types.values())):
            part = d[[u for u in d.index if types.get(u) == t]]
            if len(part):
                descriptions.append(
                    {
                        **setting,
                        "claim": claim.id,
                        "contrast": claim.contrast,
                        "by": "type",
                        "level": t,
                        "levels": list(claim.levels),
                        **_described(part.to_numpy(), analysis.confidence),
                        "smallest_p": 2 / 2.0 ** len(part),
                    }
                )
    return {"claims": found, "descriptions": descriptions, "not_applicable": not_applicable}


def _described(d: np.ndarray, confidence: float) -> dict:
    result = stats.signed_rank(d, confidence)
    return {k: result[k] for k in ("estimate", "ci_low", "ci_high", "n", "wins", "ties", "losses")} | {
        "coverage": stats.interval_coverage(result["n"], confidence)
    }


def _why_not(claim: plan.Claim, table: pd.DataFrame, metric: str) -> str:
    if claim.metric not in (plan.PRIMARY, metric):
        return f"metric {claim.metric} not reported (the table holds {metric})"
    estimators = {e for e, _ in table.columns}
    missing = [e for e in (claim.a, claim.b) if e not in estimators]
    if missing:
        return f"not run: {', '.join(missing)}"
    levels = [f"{v:g}" for v in claim.levels if any((e, v) not in table.columns for e in (claim.a, claim.b))]
    return f"levels not run: {', '.join(levels)}"


def _setting(row: dict) -> str:
    """(fidelity, classifier) and, on repeated splits, the design (exp2 and exp2_splits share the first two)."""
    return f"{row['fidelity']}, {row['classifier']}" + (f", {row['design']}" if row.get("design") else "")


def _interval(row: dict) -> str:
    return f"{row['estimate']:+.3f} [{row['ci_low']:+.3f}, {row['ci_high']:+.3f}]"


def _span(levels: list[float], kind: str) -> str:
    name, unit, _ = LEVEL_UNITS[kind]
    values = [f"{v:g}" for v in levels]
    if kind == "count" and levels == list(np.arange(levels[0], levels[-1] + 1)):
        return f"{name} = {values[0]}..{values[-1]}"
    return f"{name} " + "/".join(values) + unit


def markdown(results: dict) -> str:
    """reports/claims.md from the claims stage's ``results`` (:func:`protocol` of every
    protocol, merged: "claims", "descriptions", "not_applicable", "plan")."""
    a = results["plan"]
    lines = [
        f"Confirmatory claims (conf/analysis/, declared before the results were read): one Wilcoxon signed-rank test "
        f"per claim over the units (each unit's difference averaged over the claim's levels): the Hodges-Lehmann "
        f"estimate [its {a['confidence']:.0%} interval], the two-sided p and the two one-sided tests of equivalence "
        f"within +-margin (TOST), each Holm-adjusted within the protocol's family (the family's size in brackets). "
        f"Detectable: the smallest shift the test finds with {a['power']:.0%} power at alpha {a['alpha']:g} (at alpha "
        f"/ family size in brackets), from the SD of the claim's differences.",
        "",
        "| claim | protocol | fidelity, classifier | contrast, levels, units | estimate [CI] | p | Holm p | TOST p "
        "(Holm) | detectable | verdict |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results["claims"]:
        lines.append(
            f"| {r['text']} | {r['protocol']} | {_setting(r)} | {r['contrast']}, {_span(r['levels'], r['kind'])}, "
            f"{r['n']} {LEVEL_UNITS[r['kind']][2]} | {_interval(r)} | {r['p']:.2g} | {r['p_holm']:.2g} "
            f"({r['family_size']}) | "
            f"{r['p_equivalence']:.2g} ({r['p_equivalence_holm']:.2g}) | {r['mde']:.3f} ({r['mde_family']:.3f}) | "
            f"{r['verdict']} |"
        )
    for r in results["not_applicable"]:
        lines.append(f"| {r['text']} | {r['protocol']} | {_setting(r)} | {r['reason']} | - | - | - | - | - | not run |")
    for kind in LEVEL_UNITS:
        lines += _level_table(results["descriptions"], kind)
    types = [d for d in results["descriptions"] if d["by"] == "type"]
    if types:
        names = sorted({d["level"] for d in types})
        lines += [
            "",
            TYPE_NOTE + " Cells: estimate [interval, its confidence], wins/ties/losses.",
            "",
            "| contrast | protocol | levels | " + " | ".join(names) + " |",
            "|---|---|---|" + "---|" * len(names),
        ]
        for key in dict.fromkeys((d["contrast"], d["protocol"]) for d in types):
            cells = {d["level"]: d for d in types if (d["contrast"], d["protocol"]) == key}
            first = next(iter(cells.values()))
            lines.append(
                f"| {key[0]} | {key[1]} | {_span(first['levels'], 'count')} | "
                + " | ".join(_type_cell(cells[t]) if t in cells else "-" for t in names)
                + " |"
            )
    return "\n".join(lines) + "\n"


def _type_cell(row: dict) -> str:
    return (
        f"{row['estimate']:+.3f} [{row['ci_low']:+.3f}, {row['ci_high']:+.3f}; {row['coverage']:.1%}] "
        f"({row['n']} words) {_wtl(row)}"
    )


def _wtl(row: dict) -> str:
    return f"{row['wins']}/{row['ties']}/{row['losses']}"


def _level_table(descriptions: list[dict], kind: str) -> list[str]:
    rows = [d for d in descriptions if d["by"] == "level" and d["kind"] == kind]
    if not rows:
        return []
    name, unit, what = LEVEL_UNITS[kind]
    levels = sorted({d["level"] for d in rows})
    lines = [
        "",
        f"Per {name} (descriptions, not tests: the signed-rank estimate [95% interval] over the {what} at that "
        f"{name} alone, wins/ties/losses):",
        "",
        "| contrast | protocol | "
        + " | ".join(f"{name} {v:g}{unit}" if kind == "budget" else f"N = {v:g}" for v in levels)
        + " |",
        "|---|---|" + "---|" * len(levels),
    ]
    for key in dict.fromkeys((d["contrast"], d["protocol"]) for d in rows):
        cells = {d["level"]: d for d in rows if (d["contrast"], d["protocol"]) == key}
        lines.append(
            f"| {key[0]} | {key[1]} | "
            + " | ".join(f"{_interval(cells[v])} {_wtl(cells[v])}" if v in cells else "-" for v in levels)
            + " |"
        )
    return lines


def setting(config: dict, reference: dict) -> tuple[str, str]:
    """(fidelity, classifier) of a protocol: the classifier is 'reference' when it is the
    reference classifier of its kind (``reference``, docs/method.md), else its label."""
    from guided_exploration.method.classifiers import ClassifierSpec

    fidelity = config.get("fidelity") or "paper"
    spec = ClassifierSpec.from_params(config.get("classifier") or {})
    return fidelity, "reference" if spec == ClassifierSpec.from_params(reference) else spec.label()
