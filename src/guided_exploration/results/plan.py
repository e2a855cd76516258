"""The declared analysis plan: each of the paper's claims as one confirmatory test, and
the rules that turn its test into a verdict.

A claim compares two estimators a and b on the units of its protocol (Exp 2: the test
predicates; Exp 1: the words), each unit's difference a - b averaged over the claim's
levels (budgets or numbers of behaviors). Its test is one Wilcoxon signed-rank test of
those differences (:func:`stats.signed_rank`: the Hodges-Lehmann shift, the test's own
interval and its two-sided p) beside the two one-sided tests of equivalence within the
claim's declared margin (:func:`stats.equivalence_p`, TOST). Both p's are adjusted by
Holm's method within the claim's family (the paper's claims of one protocol, nothing
else), each over the family's claims; :func:`assess` decides from the adjusted p's when
given, else from the raw ones.

Verdicts, with p the (adjusted) two-sided signed-rank p, p_eq the (adjusted) TOST p and
alpha the plan's level:

- a directional claim ("greater": a beats b; "less": b beats a):
  ``supported`` if p <= alpha and the estimate lies in the claim's direction;
  ``contradicted`` if p <= alpha and it lies in the opposite direction;
  else ``equivalent within +-m`` if p_eq <= alpha (the claimed effect, if any, is
  smaller than the margin); else ``inconclusive (detectable: x)``.
- an equivalence claim ("equivalent", written so that a is the estimator the paper
  says does *not* beat b, e.g. lex - uniform): ``equivalent within +-m`` if
  p_eq <= alpha; else ``contradicted`` if p <= alpha and a is better (the direction
  the claim denies); else ``inconclusive (detectable: x)`` (a significantly *worse*
  than b is not what the claim denies, and not equivalence either).

x, the smallest detectable effect (``mde``), is the shift the paired test over the
claim's n units detects with the plan's power at alpha, from the observed SD of the
claim's differences (:func:`stats.detectable`); ``mde_family`` is the same at alpha
divided by the family's size, the level Holm's first step asks of the smallest p."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from guided_exploration.common.errors import DataError
from guided_exploration.results import stats

SUPPORTED, CONTRADICTED = "supported", "contradicted"
DIRECTIONS = ("greater", "less", "equivalent")
KINDS = ("budget", "count")
POWER = 0.8
# The metric a claim names by default: the protocol's own (Cohen's kappa, or the authors'
# formula in their fidelity mode).
PRIMARY = "primary"


@dataclass(frozen=True)
class Claim:
    """One declared claim: ``a`` against ``b`` in ``direction`` on a protocol of ``kind``,
    each unit's difference averaged over ``levels``, Holm-adjusted within ``family``."""

    id: str
    text: str
    kind: str
    family: str
    a: str
    b: str
    direction: str
    levels: tuple[float, ...]
    margin: float
    metric: str = PRIMARY

    @property
    def contrast(self) -> str:
        return f"{self.a} - {self.b}"


@dataclass(frozen=True)
class Plan:
    claims: tuple[Claim, ...]
    alpha: float = stats.ALPHA
    power: float = POWER
    confidence: float = stats.CONFIDENCE


def load(config: dict | None) -> Plan:
    """The plan from params.yaml's ``analysis`` section; a DataError names the claim and
    the key that is wrong."""
    if not config or not config.get("claims"):
        raise DataError("params.yaml", "analysis.claims: no claim is declared (conf/analysis/paper.yaml)")
    levels_of = {"alpha": (0, 1), "power": (0, 1), "confidence": (0, 1)}
    settings = {}
    for key, (low, high) in levels_of.items():
        value = config.get(key, getattr(Plan, key))
        if not isinstance(value, int | float) or not low < value < high:
            raise DataError("params.yaml", f"analysis.{key} must be a number in ({low}, {high}), got {value!r}")
        settings[key] = float(value)
    claims, seen = [], set()
    for i, entry in enumerate(config["claims"]):
        where = f"analysis.claims[{i}]"
        if not isinstance(entry, dict):
            raise DataError("params.yaml", f"{where} must be a mapping, got {entry!r}")
        where = f"{where} ({entry.get('id', 'no id')})"
        missing = [
            k for k in ("id", "text", "kind", "family", "a", "b", "direction", "levels", "margin") if k not in entry
        ]
        if missing:
            raise DataError("params.yaml", f"{where}: missing {', '.join(missing)}")
        unknown = set(entry) - {f for f in Claim.__dataclass_fields__}
        if unknown:
            raise DataError("params.yaml", f"{where}: unknown keys {', '.join(sorted(unknown))}")
        if entry["id"] in seen:
            raise DataError("params.yaml", f"{where}: the id is declared twice")
        seen.add(entry["id"])
        if entry["kind"] not in KINDS:
            raise DataError("params.yaml", f"{where}.kind must be one of {', '.join(KINDS)}, got {entry['kind']!r}")
        if entry["direction"] not in DIRECTIONS:
            raise DataError(
                "params.yaml", f"{where}.direction must be one of {', '.join(DIRECTIONS)}, got {entry['direction']!r}"
            )
        if entry["a"] == entry["b"]:
            raise DataError("params.yaml", f"{where}: a and b are both {entry['a']!r}")
        levels = entry["levels"]
        if not isinstance(levels, list) or not levels or not all(isinstance(v, int | float) for v in levels):
            raise DataError("params.yaml", f"{where}.levels must be a non-empty list of numbers, got {levels!r}")
        margin = entry["margin"]
        if not isinstance(margin, int | float) or not margin > 0:
            raise DataError("params.yaml", f"{where}.margin must be a positive number, got {margin!r}")
        claims.append(Claim(**{**entry, "levels": tuple(float(v) for v in levels), "margin": float(margin)}))
    return Plan(tuple(claims), **settings)


def differences(claim: Claim, wide: pd.DataFrame) -> pd.Series | None:
    """Each unit's difference a - b averaged over the claim's levels, from a wide table
    (index: unit; columns: (estimator, level)); units missing a cell are left out.
    None when the table lacks a or b at one of the claim's levels: the claim does not
    apply to that protocol."""
    columns = [(e, level) for e in (claim.a, claim.b) for level in claim.levels]
    if any(c not in wide.columns for c in columns):
        return None
    a = wide[[(claim.a, level) for level in claim.levels]].to_numpy()
    b = wide[[(claim.b, level) for level in claim.levels]].to_numpy()
    d = pd.Series((a - b).mean(axis=1), index=wide.index)
    return d.dropna()


def family(plan: Plan, kind: str, wide: pd.DataFrame) -> list[dict]:
    """Every claim of the plan that applies to one protocol of ``kind`` (its per-unit
    table ``wide``, see :func:`differences`), assessed with Holm's adjustment within
    each family: the keys of :func:`assess`, ``p_holm``, ``p_equivalence_holm``,
    ``family``, ``family_size`` and ``mde_family``."""
    found = []
    for claim in plan.claims:
        if claim.kind != kind:
            continue
        d = differences(claim, wide)
        if d is not None and len(d):
            found.append((claim, d.to_numpy()))
    rows = []
    for name in dict.fromkeys(c.family for c, _ in found):
        members = [(c, d) for c, d in found if c.family == name]
        raw = [_test(d, c.margin, plan) for c, d in members]
        p_holm = stats.holm([r["p"] for r in raw])
        p_eq_holm = stats.holm([r["p_equivalence"] for r in raw])
        for (claim, d), r, p, p_eq in zip(members, raw, p_holm, p_eq_holm):
            r["verdict"] = _verdict(r, claim.direction, claim.margin, plan.alpha, float(p), float(p_eq))
            rows.append(
                {
                    "claim": claim.id,
                    "text": claim.text,
                    "contrast": claim.contrast,
                    "a": claim.a,
                    "b": claim.b,
                    "direction": claim.direction,
                    "levels": list(claim.levels),
                    "margin": claim.margin,
                    "metric": claim.metric,
                    **r,
                    "p_holm": float(p),
                    "p_equivalence_holm": float(p_eq),
                    "family": name,
                    "family_size": len(members),
                    "mde_family": stats.detectable(r["sd"], r["n"], plan.alpha / len(members), plan.power),
                }
            )
    return rows


def equivalent(margin: float) -> str:
    return f"equivalent within +-{margin:g}"


def inconclusive(mde: float) -> str:
    return f"inconclusive (detectable: {mde:.3f})"


def assess(
    differences: Sequence[float],
    direction: str,
    margin: float,
    alpha: float = stats.ALPHA,
    p_adjusted: float | None = None,
    p_equivalence_adjusted: float | None = None,
    power: float = POWER,
) -> dict:
    """One claim's test on its paired differences (one per unit): the keys of
    :func:`stats.signed_rank`, ``p_equivalence`` (TOST within +-``margin``), ``mde``
    and the ``verdict`` (the module's rules), decided from ``p_adjusted`` (the Holm p
    of the signed-rank test within the claim's family) and ``p_equivalence_adjusted``
    (the Holm p of the TOST) where given, else from the raw p's."""
    if direction not in DIRECTIONS:
        raise ValueError(f"a claim's direction must be one of {', '.join(DIRECTIONS)}, got {direction!r}")
    result = _test(differences, margin, Plan((), alpha, power))
    p = result["p"] if p_adjusted is None else float(p_adjusted)
    p_eq = result["p_equivalence"] if p_equivalence_adjusted is None else float(p_equivalence_adjusted)
    result["verdict"] = _verdict(result, direction, margin, alpha, p, p_eq)
    return result


def _test(differences: Sequence[float], margin: float, plan: Plan) -> dict:
    result = stats.signed_rank(differences, plan.confidence)
    result["p_equivalence"] = stats.equivalence_p(differences, margin)
    result["mde"] = stats.detectable(result["sd"], result["n"], plan.alpha, plan.power)
    return result


def _verdict(result: dict, direction: str, margin: float, alpha: float, p: float, p_eq: float) -> str:
    sign = np.sign(result["estimate"])
    if direction == "equivalent":
        if p_eq <= alpha:
            return equivalent(margin)
        if p <= alpha and sign > 0:
            return CONTRADICTED
        return inconclusive(result["mde"])
    claimed = 1 if direction == "greater" else -1
    if p <= alpha and sign == claimed:
        return SUPPORTED
    if p <= alpha and sign == -claimed:
        return CONTRADICTED
    if p_eq <= alpha:
        return equivalent(margin)
    return inconclusive(result["mde"])
