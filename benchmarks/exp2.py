"""make bench: time the full Exp 2 protocol and check the fast evaluator on a subset, in
each fidelity mode (``--fidelity``, default both: paper and authors; fidelity.py).

Full protocol: the exp2 protocol of params.yaml as configured (its estimators x its budgets,
its ablation variants, its adaptive test-time policies) x ``--repetitions`` (100, the
paper's) x every test predicate of the dataset, from the ingested data, through the
protocol interface the DVC stages call (contexts, surrogate, policies, evaluate_tables,
then scores and summary) with n_jobs() workers.

Subset: the reference evaluator (evaluation.reference_decisions, one trial at a time,
every classifier fitted from raw features, the mode's weight metric) against the fast
one (exp2_evaluate.evaluate: fold_tables + decisions, its fits included) on the same policies;
both on the same workers. Exits 1 when a decision differs in either mode.

Peak memory: a thread samples the resident set (RSS) of this process and all its
descendants (the loky workers) every ``--sample-seconds`` and keeps the largest sum. The
sum counts shared pages (libraries, memory maps) once per process, so it errs high;
sampling can miss a spike shorter than the interval, so the report also gives each
process's own maximum from getrusage (RUSAGE_SELF; RUSAGE_CHILDREN once the workers are
shut down and reaped: the largest single worker, not a sum) and the bound
parent max + workers x largest worker max.

Writes reports/bench.json and prints a table."""

from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import time
from pathlib import Path

import pandas as pd
import yaml
from joblib import Parallel, delayed
from measure import Phases, TreeMemory, machine, warm_up

from guided_exploration import datasets, protocols
from guided_exploration.common.io import write_json
from guided_exploration.common.parallel import keep_freed_memory, n_jobs
from guided_exploration.common.progress import progress
from guided_exploration.embedding.similarity import read_similarity
from guided_exploration.method.classifiers import ClassifierSpec
from guided_exploration.method.evaluation import reference_decisions
from guided_exploration.method.reliability import label_vector
from guided_exploration.method.surrogate import values as exp2_values
from guided_exploration.protocols.budget import contexts as exp2_contexts
from guided_exploration.protocols.budget import evaluate as exp2_evaluate
from guided_exploration.protocols.budget import policies as exp2_policies
from guided_exploration.protocols.budget import setup as exp2_setup
from guided_exploration.protocols.budget import surrogate as exp2_surrogate
from guided_exploration.protocols.fidelity import MODES, Fidelity
from guided_exploration.results import budget_summary as exp2_summary

ROOT = Path(__file__).resolve().parents[1]
# Issue 13: the full protocol within 60 s on 2 cores (an earlier issue asked for 600 s).
TARGET_SECONDS, TARGET_MIB, TARGET_SPEEDUP = 60, 4096, 20


def as_policy(text: str) -> tuple[str, ...]:
    return tuple(text.split(",")) if text else ()


def reference_subset(setup: exp2_setup.Setup, policies: pd.DataFrame, spec: ClassifierSpec, jobs: int) -> pd.DataFrame:
    """reference_decisions for every (estimator, budget, predicate, repetition) trial of
    ``policies``, one task per trial; rows in the order of ``policies``."""
    cubes = setup.cubes()
    context_behavior = dict(setup.context_behavior)
    keys = ["estimator", "budget", "predicate", "repetition"]
    trials = []
    for key, part in policies.groupby(keys, sort=True, observed=True):
        part = part.set_index("object").loc[setup.unexplored]
        trials.append((key, [as_policy(p) for p in part["policy"]]))
    labels = {q: label_vector(setup.ds, q, setup.unexplored) for q in setup.test}
    metric = setup.fidelity.weight_metric
    tasks = (
        delayed(reference_decisions)(cubes, labels[key[2]], context_behavior, pols, spec, metric)
        for key, pols in trials
    )
    results = Parallel(n_jobs=jobs, return_as="generator")(tasks)
    frames = [
        pd.DataFrame(dict(zip(keys, key)) | {"object": setup.unexplored, "decision": decided})
        for (key, _), decided in zip(trials, progress(results, total=len(trials), desc="reference trials"))
    ]
    return pd.concat(frames, ignore_index=True)


def full_protocol(
    args, config, ds, similarity, spec, jobs, memory, fidelity
) -> tuple[dict, pd.DataFrame, pd.DataFrame, dict]:
    # The exp2 protocol as configured (its estimators, ablation variants and adaptive
    # test-time policies), in this fidelity mode, with --repetitions.
    protocol = {
        **config["protocol"]["exp2"],
        "fidelity": fidelity.mode,
        "repetitions": args.repetitions,
        "profiles": {},
    }
    params = {**config, "profile": "paper", "protocol": {**config["protocol"], "exp2": protocol}}
    phases = Phases(memory)
    start = time.perf_counter()
    engine = phases.run("setup", protocols.load, "exp2", params)
    setup = engine.setup
    tables = phases.run("contexts (weights, held-out weights)", exp2_contexts.run, engine, jobs)
    weights = tables["reliability"]
    surrogate = phases.run("surrogate_values", exp2_surrogate.run, engine, tables)
    policies = phases.run("sample_policies", exp2_policies.run, engine, surrogate, jobs)
    n_policies = len(policies)
    # The subset check's rows (it reads their sequences), then the table as the evaluate
    # stage reads it: without the columns it does not read (protocol.read_policies).
    subset = subset_rows(args, policies)
    policies = policies.drop(columns=list(engine.unread_policy_columns))
    results = phases.run(
        "evaluate (fixed, variants, adaptive)",
        lambda p, j: exp2_evaluate.evaluate_all(
            setup, p, engine.spec, j, rules=engine.rules, rule_budgets=engine.paper_budgets
        ),
        policies,
        jobs,
    )
    decided = results["decisions"]
    metrics = phases.run(
        "scores_summary", lambda d: exp2_summary.summary(exp2_evaluate.per_predicate(exp2_evaluate.scores(d))), decided
    )
    seconds = round(time.perf_counter() - start, 3)
    estimator = {"names": engine.estimators}
    report = {
        "primary_metric": fidelity.primary_metric,
        "full_protocol_seconds": seconds,
        "full_protocol_cpu_seconds": round(sum(phases.cpu_seconds.values()), 3),
        "full_protocol": {
            "estimators": list(estimator["names"]),
            "budgets": [float(b) for b in engine.budgets],
            "ablation_variants": {v: engine.ablation_estimators for v in engine.variants},
            "adaptive": list(engine.rules),
            "repetitions": args.repetitions,
            "n_test_predicates": len(setup.test),
            "n_known_predicates": len(setup.known),
            "n_walks": protocol["n_walks"],
            "n_objects": len(setup.unexplored),
            "n_policies": n_policies,
            "n_decisions": len(decided),
        },
        "phase_seconds": phases.seconds,
        "phase_cpu_seconds": phases.cpu_seconds,
        "phase_peak_memory_mib": phases.peak_mib,
    }
    return report, weights, subset, metrics


def subset_rows(args, policies: pd.DataFrame) -> pd.DataFrame:
    """The rows of the full protocol's policy table that the subset check evaluates."""
    return policies[
        (policies["variant"] == exp2_setup.BASE)
        & policies["estimator"].isin(args.subset_estimators)
        & (policies["budget"] == float(args.subset_budget))
        & policies["predicate"].isin(args.subset_predicates)
        & (policies["repetition"] < args.subset_repetitions)
    ].copy()


def subset_check(args, config, ds, similarity, spec, jobs, weights, full_policies, fidelity) -> tuple[dict, bool]:
    """The fast evaluator against the reference on a subset: ``full_policies`` the full
    protocol's rows of it (subset_rows), or None to sample them here."""
    estimator, protocol = config["estimator"], config["protocol"]["exp2"]
    predicates = args.subset_predicates
    names = args.subset_estimators
    budget = float(args.subset_budget)
    setup = exp2_setup.Setup.of(ds, predicates, fidelity)
    if full_policies is not None:
        chosen = full_policies
        source = "the full protocol's policies"
    else:
        weights = exp2_contexts.context_weights(setup, spec, jobs)
        _, values = exp2_values.surrogate_values(
            setup,
            weights,
            similarity,
            names,
            estimator["k"],
            estimator["epsilon"],
            estimator["value"],
            args.subset_repetitions,
            config["seed"],
            exp2_contexts.heldout_weights(setup, spec, jobs),
        )
        chosen = exp2_policies.sample_policies(
            setup, values, [budget], args.subset_repetitions, protocol["n_walks"], config["seed"], jobs
        )
        source = "sampled for the subset"
    for column in ("estimator", "predicate", "policy"):
        chosen[column] = chosen[column].astype(str)
    n_trials = chosen.groupby(["estimator", "budget", "predicate", "repetition"]).ngroups
    print(
        f"[bench] subset: {len(predicates)} predicates x {len(names)} estimators x budget {budget:g} x "
        f"{args.subset_repetitions} repetitions = {n_trials} trials ({len(chosen)} decisions)",
        file=sys.stderr,
        flush=True,
    )
    warm_up(jobs)
    start = time.perf_counter()
    fast = exp2_evaluate.evaluate(setup, chosen, spec, jobs, majority=False)
    fast_seconds = time.perf_counter() - start
    start = time.perf_counter()
    reference = reference_subset(setup, chosen, spec, jobs)
    reference_seconds = time.perf_counter() - start
    keys = ["estimator", "budget", "predicate", "repetition", "object"]
    fast = fast.astype({"estimator": str, "predicate": str, "object": int})
    reference = reference.astype({"object": int})
    both = fast.merge(reference, on=keys, how="outer", suffixes=("_fast", "_reference"), indicator=True)
    identical = bool((both["_merge"] == "both").all() and (both["decision_fast"] == both["decision_reference"]).all())
    differing = int((both["decision_fast"] != both["decision_reference"]).sum())
    return {
        "subset": {
            "predicates": predicates,
            "estimators": names,
            "budget": budget,
            "repetitions": args.subset_repetitions,
            "n_trials": n_trials,
            "n_decisions": len(chosen),
            "policies": source,
            "workers": jobs,
            "fast_includes": (
                "exp2_evaluate.evaluate: setup.cubes, fold_tables fits for the subset's predicates, decisions"
            ),
        },
        "subset_reference_seconds": round(reference_seconds, 3),
        "subset_fast_seconds": round(fast_seconds, 3),
        "subset_speedup": round(reference_seconds / fast_seconds, 1),
        "identical_decisions": identical,
        "differing_decisions": differing,
    }, identical


def table(report: dict) -> str:
    rows = []
    for mode, entry in report["fidelity"].items():
        if "full_protocol_seconds" in entry:
            f = entry["full_protocol"]
            rows.append(
                (
                    f"[{mode}] full protocol",
                    f"{len(f['estimators'])} est x {len(f['budgets'])} budgets x {f['repetitions']} reps x "
                    f"{f['n_test_predicates']} predicates = {f['n_policies']:,} policies",
                )
            )
            for name, seconds in entry["phase_seconds"].items():
                rows.append(
                    (
                        f"  {name}",
                        f"{seconds:8.1f} s   {entry['phase_cpu_seconds'][name]:8.1f} CPU s   "
                        f"tree RSS peak {entry['phase_peak_memory_mib'][name]:7.0f} MiB",
                    )
                )
            ok = "ok" if entry["full_protocol_seconds"] < TARGET_SECONDS else "MISSED"
            rows.append(
                (
                    "  total",
                    f"{entry['full_protocol_seconds']:8.1f} s   {entry['full_protocol_cpu_seconds']:8.1f} CPU s   "
                    f"(target < {TARGET_SECONDS} s: {ok})",
                )
            )
            ok = "ok" if entry["peak_memory_mib"] < TARGET_MIB else "MISSED"
            rows.append(
                (
                    "  peak memory",
                    f"{entry['peak_memory_mib']:8.0f} MiB (sampled tree RSS; target < {TARGET_MIB}: {ok})",
                )
            )
        if "subset_speedup" in entry:
            s = entry["subset"]
            rows.append(
                (
                    f"[{mode}] subset",
                    f"{'+'.join(s['predicates'])} x {'+'.join(s['estimators'])} x {s['budget']:g} s x "
                    f"{s['repetitions']} reps = {s['n_trials']} trials",
                )
            )
            rows.append(("  reference", f"{entry['subset_reference_seconds']:8.1f} s"))
            rows.append(("  fast", f"{entry['subset_fast_seconds']:8.1f} s"))
            ok = "ok" if entry["subset_speedup"] >= TARGET_SPEEDUP else "MISSED"
            rows.append(("  speedup", f"{entry['subset_speedup']:8.1f} x  (target >= {TARGET_SPEEDUP}: {ok})"))
            rows.append(("  identical", f"{entry['identical_decisions']} ({entry['differing_decisions']} differ)"))
    if "memory" in report:
        rows.append(
            (
                "memory bound",
                f"{report['memory']['upper_bound_mib']:8.0f} MiB (parent max + workers x largest worker max)",
            )
        )
    load = report["machine"]["load_average_1min"]
    rows.append(
        (
            "workers",
            f"{report['workers']} of {report['machine']['cpu_count']} cores; "
            f"1-min load average {load['start']:.1f} at start, {load['end']:.1f} at the end",
        )
    )
    width = max(len(r[0]) for r in rows)
    return "\n".join(f"{a:<{width}}  {b}" for a, b in rows)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--params", default=str(ROOT / "params.yaml"))
    parser.add_argument("--repetitions", type=int, default=100, help="repetitions of the full protocol (default 100)")
    parser.add_argument("--subset-predicates", nargs="+", default=["heavy", "red"])
    parser.add_argument("--subset-estimators", nargs="+", default=["ba+lex", "random"])
    parser.add_argument("--subset-budget", type=float, default=212.0)
    parser.add_argument("--subset-repetitions", type=int, default=10)
    parser.add_argument(
        "--fidelity", nargs="+", choices=MODES, default=list(MODES), help="the fidelity modes to run (default: both)"
    )
    parser.add_argument("--skip-full", action="store_true", help="only the subset check")
    parser.add_argument("--skip-subset", action="store_true", help="only the full protocol")
    parser.add_argument("--sample-seconds", type=float, default=0.05, help="memory sampling interval")
    parser.add_argument("--out", default=str(ROOT / "reports" / "bench.json"))
    args = parser.parse_args()
    keep_freed_memory()  # as every stage does (stages/_common.py): the bench times what the stages run

    os.chdir(ROOT)
    config = yaml.safe_load(Path(args.params).read_text())
    name = config["protocol"]["exp2"]["dataset"]
    jobs = n_jobs()
    spec = ClassifierSpec.from_params(config["protocol"]["exp2"].get("classifier") or config["classifier"])
    memory = TreeMemory(args.sample_seconds)
    memory.start()
    start = time.perf_counter()
    ds = datasets.load(Path("data/processed") / name)
    similarity = read_similarity(Path("data/processed/embedding") / name / "similarity.parquet")
    load_seconds = time.perf_counter() - start
    report: dict = {
        "dataset": name,
        "workers": jobs,
        "machine": machine(),
        "load_seconds": round(load_seconds, 3),
    }
    report["machine"]["load_average_1min"] = {"start": round(os.getloadavg()[0], 2)}
    ok = True
    report["fidelity"] = {}
    for mode in args.fidelity:
        fidelity = Fidelity.of(mode, "--fidelity")
        entry: dict = {}
        weights = policies = None
        if not args.skip_full:
            warm_up(jobs)
            memory.reset()
            full, weights, policies, metrics = full_protocol(args, config, ds, similarity, spec, jobs, memory, fidelity)
            entry.update(full)
            entry["peak_memory_mib"] = round(max(full["phase_peak_memory_mib"].values()), 1)
            entry["kappa_at_middle_budget"] = {
                est: {
                    key: cells[sorted(cells, key=float)[len(cells) // 2]][key] for key in ("kappa", "kappa_reference")
                }
                for est, cells in metrics.items()
            }
            ok &= full["full_protocol_seconds"] < TARGET_SECONDS and entry["peak_memory_mib"] < TARGET_MIB
        if not args.skip_subset:
            subset, identical = subset_check(args, config, ds, similarity, spec, jobs, weights, policies, fidelity)
            entry.update(subset)
            ok &= identical
        report["fidelity"][mode] = entry
        del weights, policies
    # Reap the workers so that RUSAGE_CHILDREN holds their maxima.
    from joblib.externals.loky import get_reusable_executor

    get_reusable_executor().shutdown(wait=True)
    memory.stop()
    parent = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB on Linux
    child = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    report["memory"] = {
        "measured": "peak_memory_mib: the largest sum of RSS over this process and its descendants, sampled "
        f"every {args.sample_seconds} s during the full protocol",
        "parent_max_rss_mib": round(parent, 1),
        "largest_worker_max_rss_mib": round(child, 1),
        "upper_bound_mib": round(parent + jobs * child, 1),
        "samples": memory.samples,
    }
    report["machine"]["load_average_1min"]["end"] = round(os.getloadavg()[0], 2)
    report["targets"] = {
        "full_protocol_seconds": TARGET_SECONDS,
        "peak_memory_mib": TARGET_MIB,
        "subset_speedup": TARGET_SPEEDUP,
    }
    # The whole pipeline's sections (benchmarks/pipeline.py, the second part of make bench:
    # HEAD's run and an earlier commit's beside it) are kept.
    previous = json.loads(Path(args.out).read_text()) if Path(args.out).is_file() else {}
    for section in ("pipeline", "baseline"):
        if section in previous:
            report[section] = previous[section]
    write_json(report, Path(args.out))
    print(json.dumps({k: v for k, v in report.items() if not isinstance(v, dict)}, indent=2))
    print()
    print(table(report))
    print(f"\nwritten: {Path(args.out).relative_to(ROOT) if Path(args.out).is_relative_to(ROOT) else args.out}")
    if any(entry.get("identical_decisions") is False for entry in report["fidelity"].values()):
        print("error: the fast evaluator's decisions differ from the reference", file=sys.stderr)
        return 1
    if not ok:
        print("warning: a target was missed (see the table)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
