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

import numpy as np

from . import stats

SUPPORTED, CONTRADICTED = "supported", "contradicted"
DIRECTIONS = ("greater", "less", "equivalent")
POWER = 0.8


def equivalent(margin: float) -> str:
    return f"equivalent within +-{margin:g}"


def inconclusive(mde: float) -> str:
    return f"inconclusive (detectable: {mde:.3f})"


def assess(
    differences: Sequence[float], direction: str, margin: float, alpha: float = stats.ALPHA,
    p_adjusted: float | None = None, p_equivalence_adjusted: float | None = None, power: float = POWER,
) -> dict:
    """One claim's test on its paired differences (one per unit): the keys of
    :func:`stats.signed_rank`, ``p_equivalence`` (TOST within +-``margin``), ``mde``
    and the ``verdict`` (the module's rules), decided from ``p_adjusted`` (the Holm p
    of the signed-rank test within the claim's family) and ``p_equivalence_adjusted``
    (the Holm p of the TOST) where given, else from the raw p's."""
    if direction not in DIRECTIONS:
        raise ValueError(f"a claim's direction must be one of {', '.join(DIRECTIONS)}, got {direction!r}")
    result = stats.signed_rank(differences)
    result["p_equivalence"] = stats.equivalence_p(differences, margin)
    result["mde"] = stats.detectable(result["sd"], result["n"], alpha, power)
    p = result["p"] if p_adjusted is None else float(p_adjusted)
    p_eq = result["p_equivalence"] if p_equivalence_adjusted is None else float(p_equivalence_adjusted)
    sign = np.sign(result["estimate"])
    if direction == "equivalent":
        if p_eq <= alpha:
            verdict = equivalent(margin)
        elif p <= alpha and sign > 0:
            verdict = CONTRADICTED
        else:
            verdict = inconclusive(result["mde"])
    else:
        claimed = 1 if direction == "greater" else -1
        if p <= alpha and sign == claimed:
            verdict = SUPPORTED
        elif p <= alpha and sign == -claimed:
            verdict = CONTRADICTED
        elif p_eq <= alpha:
            verdict = equivalent(margin)
        else:
            verdict = inconclusive(result["mde"])
    result["verdict"] = verdict
    return result
