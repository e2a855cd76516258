"""Beyond the paper, on a budget protocol's results (stage ``beyond``): the test-time
rules (adaptive.py) against the fixed policy and against ``best_one``, their kappa and
AUC against the seconds each spends per object, on the test object and on the training
objects, with the declared tests of the rules; and the ablation table (ablations.py)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from guided_exploration.common.errors import DataError
from guided_exploration.common.plotting import pyplot, save
from guided_exploration.results import plan, stats

FIXED = "fixed"
BASELINE = "best_one"  # adaptive.py: one observation of the behavior worth most per second
SHARES = ("idle", "unweighted", "idle_unweighted")


def check_tests(config: dict | None, where: str) -> dict:
    """The declared tests of the rules (``beyond.<protocol>.tests``): margin > 0 in kappa,
    the budgets each predicate's difference is averaged over, the estimators tested."""
    config = config or {}
    margin = config.get("margin")
    if isinstance(margin, bool) or not isinstance(margin, (int, float)) or not margin > 0:
        raise DataError("params.yaml", f"{where}.tests.margin must be a kappa difference > 0, got {margin!r}")
    for key in ("budgets", "estimators"):
        if not isinstance(config.get(key), list) or not config[key]:
            raise DataError("params.yaml", f"{where}.tests.{key} must be a non-empty list, got {config.get(key)!r}")
    return config


def _described(d: np.ndarray, margin: float) -> dict:
    """A cell's paired difference as a description: the signed-rank estimate, interval and
    p, the TOST p and the detectable effect, no verdict (the cells are not a family)."""
    out = plan.assess(d, "equivalent", margin)
    out.pop("verdict")
    return out


def adaptive_summary(
    fixed: pd.DataFrame,
    fixed_seconds: pd.DataFrame,
    adaptive: pd.DataFrame,
    seed: int = 0,
    margin: float = 0.05,
    training_objects: int = 15,
) -> dict:
    """{policy: {estimator: {budget: cell}}} for the fixed policy and each test-time rule.
    ``fixed``: the protocol's per-predicate table; ``fixed_seconds``: its policies
    [estimator, budget, seconds]; ``adaptive``: the rules' per-predicate table
    (budget.side_per_predicate: kappa, auc, seconds and the SHARES per predicate).

    A cell: ``kappa`` and ``auc`` (where the rows carry a vote margin) with the 95%
    bootstrap interval of their mean over predicates; ``seconds_per_object`` spent on the
    held-out object; ``training_seconds_per_object``: every rule's classifiers come from
    the training policy run on each of the fold's ``training_objects``, so each decision
    also costs that policy's seconds times ``training_objects``; ``total_seconds_per_object``
    the two; the share of trials that spend 0 s (``idle``), that have every training-fold
    weight 0 (``unweighted``: every rule decides "no" there) and both, and as counts of
    the cell's ``decisions`` (``<share>_decisions``); ``vs_fixed`` (the
    rules) the per-predicate kappa difference from the fixed policy and ``vs_best_one``
    (the stepwise rules) from best_one, described by :func:`_described` with ``margin``.
    Every predicate has as many trials, so a mean of per-predicate means is the mean over
    trials."""
    rules = list(pd.unique(adaptive["policy"]))
    keys = ["estimator", "budget"]
    policy_seconds = fixed_seconds.groupby(keys, observed=True)["seconds"]
    # Trial-level facts, the same for every rule: the training policy and its weights.
    training = policy_seconds.mean() * training_objects
    first = adaptive[adaptive["policy"] == rules[0]].groupby(keys, observed=True)
    fixed_facts = pd.DataFrame(
        {
            "seconds": policy_seconds.mean(),
            "idle": policy_seconds.apply(lambda s: float((s == 0).mean())),
            "unweighted": first["unweighted"].mean(),
        }
    )
    # The fixed policy spends 0 s only on an empty policy, whose weights are all 0.
    fixed_facts["idle_unweighted"] = fixed_facts["idle"]
    facts = {
        FIXED: fixed_facts,
        **{
            rule: part.groupby(keys, observed=True)[["seconds", *SHARES]].mean()
            for rule, part in adaptive.groupby("policy", sort=False)
        },
    }
    per_predicate = pd.concat([fixed.assign(policy=FIXED), adaptive], ignore_index=True)
    kappas = per_predicate.set_index(["policy", "estimator", "budget", "predicate"])["kappa"].sort_index()
    estimators = set(adaptive["estimator"])
    out: dict = {}
    for (policy, estimator, budget), part in per_predicate.groupby(["policy", *keys], sort=False):
        if estimator not in estimators:
            continue
        values = part.set_index("predicate")["kappa"]
        mean, low, high = stats.mean_interval(values.to_numpy(), seed, ("adaptive", policy, estimator, budget))
        cell = {"kappa": mean, "ci_low": low, "ci_high": high}
        if "auc" in part and part["auc"].notna().all():
            cell["auc"], cell["auc_ci_low"], cell["auc_ci_high"] = stats.mean_interval(
                part["auc"].to_numpy(), seed, ("adaptive auc", policy, estimator, budget)
            )
        f = facts[policy].loc[(estimator, budget)]
        cell |= {
            "seconds_per_object": float(f["seconds"]),
            "training_seconds_per_object": float(training.loc[(estimator, budget)]),
            "total_seconds_per_object": float(f["seconds"] + training.loc[(estimator, budget)]),
            **{f"{share}_share": float(f[share]) for share in SHARES},
            "n_predicates": int(len(values)),
        }
        # Decisions (trials x held-out objects), and how many of them the shares are.
        cell["decisions"] = int(part["repetitions"].sum()) * (training_objects + 1)
        cell |= {f"{share}_decisions": int(round(cell[f"{share}_share"] * cell["decisions"])) for share in SHARES}
        for name, against in ((FIXED, policy != FIXED), (BASELINE, policy not in (FIXED, BASELINE))):
            if against and (name, estimator, budget) in kappas:
                both = pd.concat([values, kappas.loc[(name, estimator, budget)]], axis=1, join="inner")
                cell[f"vs_{name}"] = _described(both.iloc[:, 0].to_numpy() - both.iloc[:, 1].to_numpy(), margin)
        out.setdefault(policy, {}).setdefault(estimator, {})[stats.level(budget)] = cell
    return stats.rounded(out)


def _averaged(per_predicate: pd.DataFrame, policy: str, estimator: str, budgets: list[float]) -> pd.Series:
    """Per predicate: its kappa under ``policy`` averaged over ``budgets``."""
    part = per_predicate[
        (per_predicate["policy"] == policy)
        & (per_predicate["estimator"] == estimator)
        & per_predicate["budget"].isin(budgets)
    ]
    if part["budget"].nunique() != len(budgets):
        raise DataError(
            "params.yaml",
            f"beyond tests: {policy} · {estimator} lacks budgets "
            f"{sorted(set(budgets) - set(part['budget']))} of tests.budgets",
        )
    return part.groupby("predicate")["kappa"].mean()


def rule_tests(fixed: pd.DataFrame, adaptive: pd.DataFrame, tests: dict) -> dict:
    """The declared tests (``tests``: :func:`check_tests`), two families, Holm within each:
    ``vs_fixed``: each rule against the fixed policy, equivalence within +-margin;
    ``vs_best_one``: each stepwise rule against best_one, greater. Per (rule, estimator):
    the per-predicate kappa difference averaged over ``tests.budgets``; plan.assess's
    keys, its verdict decided from ``p_holm`` and ``p_equivalence_holm`` (both p's
    adjusted within the family), ``direction`` and ``against``."""
    budgets = [float(b) for b in tests["budgets"]]
    margin = float(tests["margin"])
    per_predicate = pd.concat([fixed.assign(policy=FIXED), adaptive], ignore_index=True)
    rules = list(pd.unique(adaptive["policy"]))
    families = {
        "vs_fixed": ("equivalent", FIXED, rules),
        "vs_best_one": ("greater", BASELINE, [r for r in rules if r != BASELINE] if BASELINE in rules else []),
    }
    out: dict = {
        "margin": margin,
        "budgets": [stats.level(b) for b in budgets],
        "estimators": list(tests["estimators"]),
    }
    for family, (direction, against, tested) in families.items():
        cases = {}
        for rule in tested:
            for estimator in tests["estimators"]:
                both = pd.concat(
                    [
                        _averaged(per_predicate, rule, estimator, budgets),
                        _averaged(per_predicate, against, estimator, budgets),
                    ],
                    axis=1,
                    join="inner",
                )
                cases[(rule, estimator)] = both.iloc[:, 0].to_numpy() - both.iloc[:, 1].to_numpy()
        raw = [plan.assess(d, direction, margin) for d in cases.values()]
        holm = stats.holm([r["p"] for r in raw])
        holm_equivalence = stats.holm([r["p_equivalence"] for r in raw])
        table: dict = {}
        for (rule, estimator), d, adjusted, adjusted_eq in zip(cases, cases.values(), holm, holm_equivalence):
            result = plan.assess(
                d, direction, margin, p_adjusted=float(adjusted), p_equivalence_adjusted=float(adjusted_eq)
            )
            result |= {
                "p_holm": float(adjusted),
                "p_equivalence_holm": float(adjusted_eq),
                "direction": direction,
                "against": against,
            }
            table.setdefault(rule, {})[estimator] = result
        out[family] = table
    return stats.rounded(out)


def _pct(x: float) -> str:
    return f"{100 * x:.0f}%"


def _p(p: float) -> str:
    return "<0.0001" if p < 1e-4 else f"{p:.2g}"


def adaptive_markdown(summary: dict, tests: dict) -> str:
    """The tables of :func:`adaptive_summary` and :func:`rule_tests`, and what they say
    about best_one and about the trials whose weights are all 0."""
    policies = list(summary)
    estimators = list(summary[FIXED])
    budgets = list(summary[FIXED][estimators[0]])

    def rows(text, zero: bool = False) -> list[str]:
        extra = ["all weights 0"] if zero else []
        lines = [
            "| estimator | budget | " + " | ".join([*extra, *policies]) + " |",
            "|---|---|" + "---|" * (len(extra) + len(policies)),
        ]
        for estimator in estimators:
            for budget in budgets:
                cells = ["" if (c := summary[p].get(estimator, {}).get(budget)) is None else text(c) for p in policies]
                if zero:
                    cells.insert(0, _pct(summary[FIXED][estimator][budget]["unweighted_share"]))
                lines.append(f"| {estimator} | {budget} s | " + " | ".join(cells) + " |")
        return lines

    def quality(c: dict) -> str:
        auc = f"; AUC {c['auc']:.3f}" if "auc" in c else ""
        return f"{c['kappa']:.3f} [{c['ci_low']:.3f}, {c['ci_high']:.3f}]{auc}"

    def cost(c: dict) -> str:
        return (
            f"{c['seconds_per_object']:.1f} + {c['training_seconds_per_object']:.0f} s; "
            f"0 s: {_pct(c['idle_share'])} ({_pct(c['idle_unweighted_share'])})"
        )

    lines = [
        "`fixed` spends the training policy on the test object; `adaptive` and `adaptive_authors` explore it "
        "one behavior at a time and stop once the vote is settled; `best_one` reads one observation of the "
        "behavior with the highest training-fold weight per second, its precondition moves counted "
        "(src/guided_exploration/beyond/adaptive.py). Every rule decides from the classifiers trained with the "
        "training policy on the other objects of the fold.",
        "",
        "Cohen's kappa [95% interval of the mean over predicates]; AUC of the vote margin against the labels "
        "(per repetition, averaged per predicate, then over predicates):",
        "",
        *rows(quality),
        "",
        "Seconds per held-out object: on the test object + on the training objects (the training policy on each "
        "of the fold's training objects, the same for every rule); the share of trials that spend 0 s on the test "
        "object (in brackets: those of them with every training-fold weight 0, as a share of all trials). "
        "`all weights 0`: the share of trials whose training-fold weights are all 0, where every rule's "
        'decision is a forced "no":',
        "",
        *rows(cost, zero=True),
        "",
    ]
    lines += _tests_markdown(tests)
    lines += _reading(summary, tests)
    return "\n".join(lines) + "\n"


def _tests_markdown(tests: dict) -> list[str]:
    budgets = "/".join(tests["budgets"])
    lines = []
    for family, title in (
        ("vs_fixed", f"each rule against `fixed`, equivalence within ±{tests['margin']:g}"),
        ("vs_best_one", "the stepwise rules against `best_one`, greater"),
    ):
        if not tests.get(family):
            continue
        lines += [
            f"Tests, {title} (the per-predicate kappa difference averaged over {budgets} s; "
            "Wilcoxon signed-rank: Hodges-Lehmann estimate, its interval and p; TOST p; Holm within the family; "
            "the smallest effect detectable with 80% power):",
            "",
            "| rule | estimator | estimate [95% interval] | wins/ties/losses | p (Holm) | TOST p (Holm) | detectable "
            "| verdict |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for rule, by in tests[family].items():
            for estimator, t in by.items():
                lines.append(
                    f"| {rule} | {estimator} | {t['estimate']:+.3f} [{t['ci_low']:+.3f}, {t['ci_high']:+.3f}] | "
                    f"{t['wins']}/{t['ties']}/{t['losses']} | {_p(t['p'])} ({_p(t['p_holm'])}) | "
                    f"{_p(t['p_equivalence'])} ({_p(t['p_equivalence_holm'])}) | {t['mde']:.3f} | {t['verdict']} |"
                )
        lines.append("")
    return lines


def _reading(summary: dict, tests: dict) -> list[str]:
    """What the numbers say, over the tested estimators and budgets."""
    cells = {
        p: [
            summary[p][e][b]
            for e in tests["estimators"]
            if e in summary[p]
            for b in tests["budgets"]
            if b in summary[p][e]
        ]
        for p in summary
    }

    def mean(policy: str, key: str) -> float:
        return float(np.mean([c[key] for c in cells[policy]]))

    scope = f"{', '.join(tests['estimators'])} at {'/'.join(tests['budgets'])} s"
    lines = []
    if BASELINE in summary:
        one = mean(BASELINE, "seconds_per_object")
        said = []
        for rule in (r for r in summary if r not in (FIXED, BASELINE)):
            by = tests.get("vs_best_one", {}).get(rule, {})
            estimates = ", ".join(
                f"{e} {t['estimate']:+.3f} [{t['ci_low']:+.3f}, {t['ci_high']:+.3f}] ({t['verdict']})"
                for e, t in by.items()
            )
            spent = mean(rule, "seconds_per_object")
            said.append(
                f"`{rule}` spends {spent:.1f} s per test object against `best_one`'s {one:.1f} s "
                f"({spent / one:.1f} times as long) for a mean kappa of {mean(rule, 'kappa'):.3f} against "
                f"{mean(BASELINE, 'kappa'):.3f}; paired over predicates, {rule} - best_one: {estimates}."
            )
        auc = ""
        if all("auc" in c for p in cells for c in cells[p]):
            auc = (
                "Mean AUC of the vote: "
                + ", ".join(f"{p} {mean(p, 'auc'):.3f}" for p in summary)
                + " (a description, not tested). "
            )
        lines += [
            f"**What the adaptive rules buy over `best_one`** ({scope}): "
            + " ".join(said)
            + f" `fixed` spends {mean(FIXED, 'seconds_per_object'):.1f} s for {mean(FIXED, 'kappa'):.3f}. "
            + auc
            + "That `adaptive` matches `fixed` holds by construction (it stops only once the rest of the fixed "
            "policy's observations cannot change the vote), so its equivalence with `fixed` is no evidence for "
            "the rule; the comparison that can show a gain is the one with `best_one`. "
            f"Counted with the training objects ({mean(FIXED, 'training_seconds_per_object'):.0f} s per held-out "
            f"object, the same for every rule), a decision costs {mean(FIXED, 'total_seconds_per_object'):.0f} s "
            f"with `fixed` and {mean(BASELINE, 'total_seconds_per_object'):.0f} s with `best_one`: a test-time "
            "rule saves at most the test object's share of it.",
            "",
        ]
    unweighted = [c["unweighted_share"] for c in cells[FIXED]]
    forced = sum(c["unweighted_decisions"] for c in cells[FIXED])
    rule = "adaptive" if "adaptive" in summary else next(p for p in summary if p != FIXED)
    idle = mean(rule, "idle_share")
    from_zero = mean(rule, "idle_unweighted_share") / idle if idle > 0 else 0.0
    lines += [
        f"**When every weight is 0** ({scope}): {_pct(min(unweighted))}-{_pct(max(unweighted))} of the trials per cell "
        f"({forced} of {sum(c['decisions'] for c in cells[FIXED])} decisions) have every training-fold weight of the "
        "training policy's contexts at 0 (no context beat chance in the nested folds). Every rule then decides "
        '"no" at 0 s, whatever the object, while `fixed` spends its policy on the object for the same forced '
        f'"no"; {_pct(idle)} of `{rule}`\'s trials spend 0 s, {_pct(from_zero)} of them for that reason. '
        'Such a "no" is Eq. 1\'s tie rule, not evidence. What the robot should do then '
        "(described, not done: the rules above are unchanged): say that it cannot decide from what it has "
        "learned, or answer the prior (the training objects' majority label) and say so; or fall back to the "
        "surrogate weights w_{q,c} that chose the policy (lex, ba, ...) to pick the behavior and weigh the vote, "
        "though they were never validated on q; or spend more on training (observations or objects) until a "
        "context earns a weight.",
        "",
    ]
    return lines


def kappa_vs_seconds(summary: dict, path: Path, title: str) -> None:
    """One panel per estimator: kappa (95% interval) against the seconds spent per
    object, a line per policy, a point per budget."""
    plt = pyplot()
    estimators = list(summary[FIXED])
    columns = min(4, len(estimators))
    rows = int(np.ceil(len(estimators) / columns))
    fig, axes = plt.subplots(
        rows, columns, figsize=(3.6 * columns, 3.0 * rows), sharex=True, sharey=True, squeeze=False
    )
    for ax, estimator in zip(axes.ravel(), estimators):
        for policy, marker in zip(summary, "osd^v"):
            cells = summary[policy].get(estimator)
            if not cells:
                continue
            x = np.array([c["seconds_per_object"] for c in cells.values()])
            y = np.array([c["kappa"] for c in cells.values()])
            low = np.array([c["ci_low"] for c in cells.values()])
            high = np.array([c["ci_high"] for c in cells.values()])
            ax.errorbar(x, y, yerr=[y - low, high - y], marker=marker, capsize=2, label=policy)
        ax.set_title(estimator, fontsize=9)
        ax.axhline(0, color="grey", lw=0.5)
        ax.grid(alpha=0.3)
    for ax in axes.ravel()[len(estimators) :]:
        ax.axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("seconds spent on the test object")
    for ax in axes[:, 0]:
        ax.set_ylabel("Cohen's kappa")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    # Below the panels, outside the data (best_one's points sit at ~10 s, under any inset legend).
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout(rect=(0, 0.06 / rows, 1, 1))
    save(fig, path, dpi=110)
