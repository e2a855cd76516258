"""The paper's claims, put to the test on our results.

Each report stage checks the claims its protocol can speak to, from its per-predicate
table, with paired tests over predicates (:mod:`stats`) and Holm's adjustment over the
comparisons the claims of that protocol make:

- Exp 1 (count protocols), per predicate type: *guided reaches kappa > threshold with
  fewer behaviors than random*. It holds when guided's smallest such N is below
  random's (never = infinitely many); the paired comparison is guided - random at the
  smaller of the two N (over the type's predicates).
- Exp 2 (budget protocols), per budget: *lex does not beat uniform* (it fails only if
  lex is significantly better), *ba beats uniform*, *ba+lex is best* (better than
  uniform, lex and ba).

A verdict is "holds", "does not hold" or "not significant" (the point estimate agrees
with the claim, the Holm p is above 0.05). :func:`markdown` lays every protocol's
claims side by side by (fidelity, classifier); the `claims` stage writes it to
reports/claims.md, which the README quotes."""

from __future__ import annotations

import numpy as np
import pandas as pd

from . import stats

HOLDS, FAILS, NOT_SIGNIFICANT, NOT_RUN = "holds", "does not hold", "not significant", "not run"
RIVALS = {"lex does not beat uniform": ("uniform",), "ba beats uniform": ("uniform",), "ba+lex is best": ("uniform", "lex", "ba")}


def _comparison(wide: pd.DataFrame, a: str, b: str, seed: int, key: tuple) -> dict | None:
    if a not in wide or b not in wide:
        return None
    both = wide[[a, b]].dropna()
    if both.empty:
        return None
    return stats.paired(both[a].to_numpy(), both[b].to_numpy(), seed, key)


def _adjust(comparisons: list[dict]) -> None:
    for c, p in zip(comparisons, stats.holm([c["p"] for c in comparisons])):
        c["p_holm"] = float(p)


def _significant(c: dict) -> bool:
    return c["p_holm"] <= stats.ALPHA


def budget_claims(per_predicate: pd.DataFrame, value: str = "kappa", seed: int = 0) -> list[dict]:
    """The Exp 2 claims per budget, from a per-predicate table [estimator, budget,
    predicate, <value>]."""
    pending = []
    for budget, part in per_predicate.groupby("budget", sort=True):
        wide = part.pivot_table(index="predicate", columns="estimator", values=value, aggfunc="mean", observed=True)
        level = f"{budget:g}"

        def compare(a, b):
            return _comparison(wide, a, b, seed, ("claim", value, level, a, b))

        level = f"{level} s"
        pending.append(("lex does not beat uniform", level, [compare("lex", "uniform")]))
        pending.append(("ba beats uniform", level, [compare("ba", "uniform")]))
        pending.append(("ba+lex is best", level, [compare("ba+lex", rival) for rival in RIVALS["ba+lex is best"]]))
    _adjust([c for _, _, cs in pending for c in cs if c is not None])
    rows = []
    for claim, level, comparisons in pending:
        if any(c is None for c in comparisons):
            rows.append({"claim": claim, "level": level, "verdict": NOT_RUN})
            continue
        # The numbers shown are those of the closest rival (the smallest difference).
        weakest = min(comparisons, key=lambda c: c["diff"])
        if claim == "lex does not beat uniform":
            verdict = FAILS if weakest["diff"] > 0 and _significant(weakest) else HOLDS
        elif weakest["diff"] <= 0:
            verdict = FAILS
        else:
            verdict = HOLDS if all(_significant(c) for c in comparisons) else NOT_SIGNIFICANT
        rival = RIVALS[claim][comparisons.index(weakest)]
        rows.append({"claim": claim, "level": level, "verdict": verdict, "against": rival, **_numbers(weakest)})
    return rows


# Exp 1's claim compares guided exploration (the estimator lex) with the random policy.
GUIDED_VS_RANDOM = {"guided": "lex", "random": "random"}


def count_claims(
    per_predicate: pd.DataFrame, types: dict[str, str], threshold: float, value: str = "kappa", seed: int = 0, sampling: str = "stratified"
) -> list[dict]:
    """The Exp 1 claim per predicate type, from a per-predicate table [estimator, budget
    (= N), predicate, <value>] and the predicates' types; the level names the type and,
    unless stratified, the sampling of the explored objects. Guided exploration is the
    estimator ``lex``."""
    table = per_predicate.assign(type=per_predicate["predicate"].map(types))
    pending = []
    for t in sorted(set(types.values())):
        part = table[table["type"] == t]
        means = part.groupby(["estimator", "budget"])[value].mean()
        reach = {}
        for method, estimator in GUIDED_VS_RANDOM.items():
            if estimator not in means.index.get_level_values(0):
                reach[method] = "missing"
                continue
            above = means.loc[estimator][means.loc[estimator] > threshold]
            reach[method] = int(above.index.min()) if len(above) else None
        if "missing" in reach.values():
            pending.append((t, reach, None, None))
            continue
        reached = [n for n in reach.values() if n is not None]
        n_star = min(reached) if reached else int(part["budget"].max())
        at = part[part["budget"] == n_star].pivot_table(index="predicate", columns="estimator", values=value, aggfunc="mean")
        at = at.rename(columns={v: k for k, v in GUIDED_VS_RANDOM.items()})
        pending.append((t, reach, n_star, _comparison(at, "guided", "random", seed, ("claim", value, t, n_star))))
    _adjust([c for *_, c in pending if c is not None])
    rows = []
    for t, reach, n_star, c in pending:
        claim = f"guided reaches kappa > {threshold:g} with fewer behaviors than random"
        if c is None:
            rows.append({"claim": claim, "level": _type_level(t, sampling), "verdict": NOT_RUN})
            continue
        g, r = (np.inf if reach[m] is None else reach[m] for m in ("guided", "random"))
        if not g < r:
            verdict = FAILS
        else:
            verdict = HOLDS if c["diff"] > 0 and _significant(c) else NOT_SIGNIFICANT
        rows.append({"claim": claim, "level": _type_level(t, sampling), "verdict": verdict, "guided_n": reach["guided"], "random_n": reach["random"],
                     "compared_at_n": n_star, **_numbers(c)})
    return rows


def _type_level(t: str, sampling: str) -> str:
    return t if sampling == "stratified" else f"{t} ({sampling} sampling)"


def _numbers(c: dict) -> dict:
    return {k: round(float(c[k]), 6) for k in ("diff", "ci_low", "ci_high", "p_holm")}


def cell_text(row: dict) -> str:
    """One claim's verdict with its difference, interval and Holm p."""
    if row["verdict"] == NOT_RUN:
        return NOT_RUN
    against = f" vs {row['against']}" if len(RIVALS.get(row["claim"], ())) > 1 else ""
    text = f"{row['verdict']}: {row['diff']:+.3f}{against} [{row['ci_low']:+.3f}, {row['ci_high']:+.3f}], p={row['p_holm']:.2g}"
    if "guided_n" in row:
        n = {m: "never" if row[f"{m}_n"] is None else f"N={row[f'{m}_n']}" for m in ("guided", "random")}
        text += f" (guided {n['guided']}, random {n['random']})"
    return text


def setting(config: dict, reference: dict) -> tuple[str, str]:
    """(fidelity, classifier) of a protocol: the classifier is 'reference' when it is the
    reference classifier of its kind (``reference``, METHOD.md), else its label."""
    from .classifiers import ClassifierSpec

    fidelity = config.get("fidelity") or "paper"
    spec = ClassifierSpec.from_params(config.get("classifier") or {})
    return fidelity, "reference" if spec == ClassifierSpec.from_params(reference) else spec.label()


def markdown(results: dict[str, dict]) -> str:
    """``results``: protocol -> {"fidelity", "classifier", "claims": [rows]} and, for a
    protocol on repeated splits, its ``design`` ("10 splits"). One row per (claim, level),
    one column per (fidelity, classifier, design) setting."""
    def column(r: dict) -> tuple[str, str, str]:
        return r["fidelity"], r["classifier"], r.get("design", "")

    settings = sorted({column(r) for r in results.values()}, key=lambda s: (s[0] != "paper", s[1] != "reference", s))
    cells: dict[tuple, dict] = {}
    order: list[tuple] = []
    for r in results.values():
        for row in r["claims"]:
            key = (row["claim"], row["level"])
            if key not in order:
                order.append(key)
            cells.setdefault(key, {})[column(r)] = row
    head = "| claim | level | " + " | ".join(f"{f}, {c} classifier" + (f", {d}" if d else "") for f, c, d in settings) + " |"
    lines = [head, "|---|---|" + "---|" * len(settings)]
    for key in order:
        row = [cell_text(cells[key][s]) if s in cells[key] else NOT_RUN for s in settings]
        lines.append(f"| {key[0]} | {key[1]} | " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"
