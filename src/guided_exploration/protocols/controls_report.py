"""What the controls stage writes beside reports/controls.json (controls.study): the power
curve figure and reports/controls.md."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from guided_exploration.common.plotting import pyplot, save

# One colour per estimator, the same in both panels.
COLOURS = {"ba": "tab:green", "ba+lex": "tab:purple", "lex": "tab:orange", "random": "tab:gray"}


def _colour(contrast: str, i: int) -> str:
    return COLOURS.get(contrast.split(" - ")[0], f"C{i}")


def power_figure(report: dict, path: str | Path) -> None:
    """Left: each seed's detected difference against uniform (the Hodges-Lehmann shift of
    the per-word kappa difference, averaged over the budgets) with its signed-rank
    interval, by planted strength, the plan's margin shaded. Right: the share of seeds
    the plan calls ``supported``, with its Clopper-Pearson interval. Every interval lies
    inside its metric's range (a shift between two kappas within [-2, 2], a share
    within [0, 1]); the legend sits below the panels, off the data."""
    plt = pyplot()
    curve = report["curve"]
    contrasts = list(dict.fromkeys(row["contrast"] for row in curve["summary"]))
    strengths = sorted({p["strength"] for p in curve["points"]})
    step = min(np.diff(strengths)) if len(strengths) > 1 else 1.0
    # Contrasts side by side at each strength, never wider than 0.6 strength units in all.
    width = min(0.6 * step, 0.6) / max(len(contrasts), 1)
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4.4))
    margins = report["settings"]["margins"]
    margin = max(margins.values())
    left.axhspan(-margin, margin, color="0.85", alpha=0.6, lw=0, label=f"equivalence margin +-{margin:g}")
    left.axhline(0, color="0.4", lw=0.8)
    for i, contrast in enumerate(contrasts):
        colour = _colour(contrast, i)
        offset = (i - (len(contrasts) - 1) / 2) * width
        rows = [(p["strength"], c) for p in curve["points"] for c in p["claims"] if c["contrast"] == contrast]
        n_seeds = max(1, len(rows) // max(len(strengths), 1))
        for j, (strength, c) in enumerate(rows):
            x = strength + offset + ((j % n_seeds) - (n_seeds - 1) / 2) * width / max(n_seeds, 1) * 0.8
            left.errorbar(
                x,
                c["estimate"],
                yerr=[[c["estimate"] - c["ci_low"]], [c["ci_high"] - c["estimate"]]],
                fmt="o",
                ms=3,
                color=colour,
                lw=0.8,
                capsize=1.5,
            )
        summary = [r for r in curve["summary"] if r["contrast"] == contrast]
        xs = [r["strength"] + offset for r in summary]
        left.plot(xs, [r["estimate"] for r in summary], color=colour, lw=1.2, label=f"{contrast} (median over seeds)")
        share = np.array([r["share_supported"] for r in summary])
        low = share - np.array([r["share_ci_low"] for r in summary])
        high = np.array([r["share_ci_high"] for r in summary]) - share
        right.errorbar(xs, share, yerr=[low, high], fmt="o-", color=colour, ms=4, lw=1.2, capsize=2)
    budgets = "/".join(f"{b:g}" for b in report["settings"]["budgets"])
    left.set_xlabel("planted strength (signal-to-noise of the planted contexts)")
    left.set_ylabel(f"difference in Cohen's kappa, mean over {budgets} s")
    left.set_title("detected difference per seed: Hodges-Lehmann shift, 95% signed-rank interval", fontsize=9)
    right.set_xlabel("planted strength (signal-to-noise of the planted contexts)")
    right.set_ylabel("share of seeds called supported")
    right.set_ylim(-0.03, 1.03)
    right.set_title("the plan's verdict: share supported, Clopper-Pearson 95% interval", fontsize=9)
    for ax in (left, right):
        ax.set_xticks(strengths)
        ax.grid(alpha=0.3)
    handles, labels = left.get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    fig.suptitle(
        f"Planted positive control: {report['settings']['words_per_dataset']} test words a dataset, "
        f"one dataset a seed, tight budgets {budgets} s",
        fontsize=10,
    )
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    save(fig, path)


def _claim_rows(result: dict) -> list[str]:
    rows = [
        "| contrast | estimate [95% interval] | p | Holm p | TOST Holm p | detectable | verdict |",
        "|---|---|---|---|---|---|---|",
    ]
    for c in result["claims"]:
        rows.append(
            f"| {c['contrast']} | {c['estimate']:+.3f} [{c['ci_low']:+.3f}, {c['ci_high']:+.3f}] | {c['p']:.3g} | "
            f"{c['p_holm']:.3g} | {c['p_equivalence_holm']:.3g} | {c['mde']:.3f} | {c['verdict']} |"
        )
    return rows


def _means(result: dict) -> list[str]:
    budgets = list(next(iter(result["means"].values())))
    rows = ["| estimator | " + " | ".join(f"{b} s" for b in budgets) + " |", "|---|" + "---|" * len(budgets)]
    rows += [
        f"| {e} | " + " | ".join(f"{cells[b]:.3f}" for b in budgets) + " |" for e, cells in result["means"].items()
    ]
    return rows


def markdown(report: dict) -> str:
    s = report["settings"]
    budgets = "/".join(f"{b:g}" for b in s["budgets"])
    lines = [
        "# Controls with a known answer",
        "",
        "Synthetic Exp 2 datasets (src/guided_exploration/protocols/controls.py) through the budget protocol's "
        f"own functions at "
        f"{budgets} s, {s['objects']} objects ({s['objects'] // 2} held out), {s['trials']} observation per object and "
        f"behavior, {s['words_per_dataset']} test words a dataset, {s['repetitions']} repetitions. The plan's claims "
        f"against uniform are tested on them (each word's kappa difference averaged over the budgets, one Wilcoxon "
        f"signed-rank test over the words, Holm over these {len(s['margins'])} claims, TOST within the plan's margin, "
        f"alpha {s['alpha']:g}). In the positive each word's signal lives in one behavior (press or push), its "
        f"embedding neighbours share it and the annotators mark it; in the null the signal is in every behavior, the "
        f"neighbours are unrelated words and the annotators mark a behavior drawn at random.",
        "",
    ]
    for kind, title in (("positive", "Planted positive"), ("null", "Null")):
        r = report[kind]
        outcome = "as expected" if r["passed"] else "NOT as expected"
        lines += [
            f"## {title}: every claim must come out `{r['expected']}` ({outcome})",
            "",
            f"Strength {r['strength']:g}; {len(r['datasets'])} datasets, {r['n_words']} words.",
            "",
            *_claim_rows(r),
            "",
            "Mean kappa over the words:",
            "",
            *_means(r),
            "",
        ]
    lines += [
        "## Power curve (planted positive, one dataset a seed)",
        "",
        "Per planted strength and contrast: the median over seeds of the Hodges-Lehmann shift and of its interval's "
        "ends, and the seeds the plan calls `supported` with the Clopper-Pearson 95% interval of that share. "
        "Figure: reports/figures/controls_power.png.",
        "",
        "| strength | contrast | estimate [interval], medians | supported | share [95% interval] |",
        "|---|---|---|---|---|",
    ]
    for row in report["curve"]["summary"]:
        lines.append(
            f"| {row['strength']:g} | {row['contrast']} | {row['estimate']:+.3f} [{row['ci_low']:+.3f}, "
            f"{row['ci_high']:+.3f}] | "
            f"{row['supported']}/{row['seeds']} | {row['share_supported']:.2f} [{row['share_ci_low']:.2f}, "
            f"{row['share_ci_high']:.2f}] |"
        )
    return "\n".join(lines) + "\n"
