"""Stage beyond: past the paper, on a budget protocol's results (``beyond.<protocol>``,
conf/dataset/ispy32.yaml configures exp2's). Writes reports/<protocol>/adaptive.json
(fixed vs the test-time rules: kappa, AUC, seconds per object on the test and the training
objects, the 0-second trials), adaptive_tests.json (the declared tests of the rules: against
fixed, against best_one), priors.json (the annotation-free estimators' agreement with the
behavior annotations), ablations.json, a markdown summary beyond.md, and
reports/figures/<protocol>_kappa_vs_seconds.png."""

import argparse
from pathlib import Path

import pandas as pd
from _common import params, run

from guided_exploration import protocols
from guided_exploration.beyond import ablations, priors
from guided_exploration.beyond import report as beyond
from guided_exploration.common.errors import DataError
from guided_exploration.common.io import write_json, write_text
from guided_exploration.common.records import Tracked


def main() -> Tracked:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("protocol")
    name = parser.parse_args().protocol
    config = params()
    if name not in (config.get("beyond") or {}):
        raise DataError("params.yaml", f"no beyond.{name} section")
    protocol = protocols.load(name, config)
    if protocol.kind != "budget":
        raise DataError("params.yaml", f"beyond.{name}: protocol {name} is of kind {protocol.kind!r}, not budget")
    results = protocol.out / "results"
    # At the paper's budgets, where the adaptive rules and the ablation variants run.
    fixed = pd.read_parquet(results / "per_predicate.parquet")
    fixed = fixed[fixed["budget"].isin(protocol.paper_budgets)]
    policies = pd.read_parquet(protocol.out / "policies.parquet", columns=["variant", "estimator", "budget", "seconds"])
    policies = policies[(policies["variant"] == "base") & policies["budget"].isin(protocol.paper_budgets)]
    reports = protocol.reports
    # Section headings at level 3: docs/beyond.md quotes this file inside its own section.
    text = [f"**{name}: beyond the paper** (written by stage beyond@{name})\n"]
    metrics = {}

    if not protocol.rules:
        raise DataError(
            "params.yaml",
            f"beyond.{name} needs test-time policies: protocol.{name}.adaptive: [adaptive, adaptive_authors, best_one]",
        )
    tests = beyond.check_tests(config["beyond"][name].get("tests"), f"beyond.{name}")
    rules = pd.read_parquet(results / "adaptive_per_predicate.parquet")
    summary = beyond.adaptive_summary(
        fixed, policies, rules, protocol.seed, tests["margin"], len(protocol.setup.unexplored) - 1
    )
    tested = beyond.rule_tests(fixed, rules, tests)
    write_json(summary, reports / "adaptive.json")
    write_json(tested, reports / "adaptive_tests.json")
    beyond.kappa_vs_seconds(
        summary,
        Path("reports/figures") / f"{name}_kappa_vs_seconds.png",
        f"{name}: Cohen's kappa against the seconds spent per test object",
    )
    text += ["### Adaptive exploration at test time\n", beyond.adaptive_markdown(summary, tested)]
    metrics["adaptive_policies"] = len(summary) - 1

    annotations = protocol.ds.behavior_annotations
    if annotations is not None:
        values = pd.read_parquet(protocol.out / "surrogate" / "behavior_values.parquet")
        pivot = annotations.pivot(index="predicate", columns="behavior", values="score")
        agreement = priors.agreement(values, pivot, [e for e in protocol.estimators if e != "random"], protocol.seed)
        table = priors.markdown(agreement, title=None)
        text += ["### Priors without annotators: agreement with the behavior annotations\n", table]
        # The priors through the protocol itself, paired with ba (what they stand in for).
        through = [e for e in ("ba", "norms", "text", "text+lex", "lex") if e in protocol.estimators]
        if "ba" in through:
            versus_ba = ablations.table(
                fixed[fixed["estimator"].isin(through)].assign(variant="base"), "ba", protocol.seed
            )
            agreement["exp2_vs_ba"] = versus_ba
            text += [f"#### The priors through {name}, against ba\n", ablations.markdown(versus_ba)]
        write_json(agreement, reports / "priors.json")
    else:
        write_json({"skipped": f"{protocol.dataset_name} has no behavior annotations"}, reports / "priors.json")

    config_ablations = protocol.config.get("ablations") or {}
    if config_ablations:
        table = ablations.table(
            ablations.ablation_per_predicate(
                fixed,
                pd.read_parquet(results / "variants_per_predicate.parquet"),
                [protocol.reference, *(config_ablations.get("estimator_rows") or []), *protocol.ablation_estimators],
            ),
            protocol.reference,
            protocol.seed,
        )
        write_json(table, reports / "ablations.json")
        text += ["### Ablations\n", ablations.markdown(table)]
        metrics["ablation_rows"] = len(table["rows"])
    else:
        write_json({}, reports / "ablations.json")

    write_text("\n".join(text), reports / "beyond.md")
    # For the claims and track stages downstream (reports/verdicts/ is their dependency).
    write_json(
        {
            "adaptive": {
                policy: {
                    e: {b: {k: c[k] for k in ("kappa", "seconds_per_object")} for b, c in cells.items()}
                    for e, cells in by.items()
                }
                for policy, by in summary.items()
            }
        },
        Path("reports/verdicts") / f"{name}.beyond.json",
    )
    print("\n".join(text))
    return Tracked(f"beyond@{name}", protocol.dataset_name, metrics, [reports / "beyond.md"])


if __name__ == "__main__":
    run(main)
