"""The command line, run from the repository root.

``guided-exploration plan WORD``: how to explore an object to learn a word the robot
does not know yet (advice.py: the nearest known predicates, the surrogate weights, the
behavior values and the exploration sequence chosen within the budget).

``guided-exploration ui``: the MLflow UI on every tracked run (``make ui``)."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

from guided_exploration import protocols, tracking
from guided_exploration.advice import (
    ANNOTATED,
    DESCRIBED,
    N_WALKS,
    NORMED,
    PLAN_ESTIMATORS,
    UsageError,
    adaptive_expectation,
    description_similarity,
    experiment_of,
    format_plan,
    known_weights,
    parse_annotation,
    plan,
    read_params,
    similarity_to_known,
)
from guided_exploration.common.errors import DataError
from guided_exploration.protocols.budget.setup import paper_budgets
from guided_exploration.synthetic import example


def run_plan(args: argparse.Namespace) -> dict:
    config = read_params()
    experiment, protocol = experiment_of(args.dataset, config)
    settings = config["estimator"]
    ds = protocols.base.ingested(protocol["dataset"], config)
    # Without --budget: the protocol's first paper budget (else its first budget) in seconds, or (none configured, or a
    # count protocol) the paper's rule's first: each behavior once.
    default = (
        (protocol.get("paper_budgets") or protocol.get("budgets") or [None])[0]
        if protocol.get("kind") == "budget"
        else None
    )
    budget = float(
        args.budget
        if args.budget is not None
        else default
        if default is not None
        else paper_budgets(ds.behaviors["seconds"])[0]
    )
    if not (math.isfinite(budget) and budget >= 0):
        raise UsageError(f"--budget must be a number of seconds >= 0, got {args.budget}")
    annotation = parse_annotation(args.annotation, list(ds.behaviors["behavior"]), ds.name)
    estimator = args.estimator or ("ba+lex" if annotation else "lex")
    if estimator in ANNOTATED and annotation is None:
        raise UsageError(
            f"estimator {estimator} needs --annotation: the behaviors a person would use to tell "
            f"whether an object is {args.word!r}, e.g. --annotation look,grasp"
        )
    if estimator in NORMED and ds.modality_norms is None:
        raise UsageError(
            f"estimator {estimator} needs modality norms and {ds.name} has none (modality_norms.csv of the own-data "
            "layout)"
        )
    descriptions = ((config.get("dataset") or {}).get(ds.name) or {}).get("descriptions")
    if estimator in DESCRIBED and descriptions is None:
        raise UsageError(
            f"estimator {estimator} needs behavior descriptions and dataset.{ds.name}.descriptions is not set"
        )
    known = known_weights(ds, experiment)
    poscos, status = similarity_to_known(args.word, list(known.index), config)
    behavior_similarity = None
    if estimator in DESCRIBED:
        behavior_similarity = description_similarity(
            args.word, list(ds.behaviors["behavior"]), descriptions, config, ds.name
        )
    result = plan(
        args.word,
        ds,
        known,
        poscos,
        annotation,
        estimator,
        budget,
        protocol.get("k", settings["k"]),
        settings["epsilon"],
        settings["value"],
        protocol.get("n_walks", N_WALKS),
        config["seed"],
        behavior_similarity,
    )
    result["experiment"] = experiment
    result["embedding"] = {"backend": config["embedding"]["backend"], "status": status}
    if args.adaptive:
        result["adaptive"] = adaptive_expectation(experiment, estimator, budget)
    return result


def run_ui(args: argparse.Namespace) -> None:
    uri = tracking.tracking_uri()
    command, env = tracking.ui_command(uri, args.port)
    url = f"http://127.0.0.1:{args.port}/"
    exp2 = tracking.experiment_id(uri, tracking.results_experiment("exp2"))
    if exp2:
        page = tracking.view_page(exp2)
        print(f"MLflow UI: the paper's estimators on exp2, kappa against the budget: {url}{page}")
    print(f"every protocol's results (an experiment each) and the stage runs: {url}{tracking.EXPERIMENTS_PAGE}")
    print(f"(store {uri}; Ctrl+C stops it)", flush=True)
    if not tracking.experiment_id(uri) and not exp2:
        print("no run tracked yet: `dvc repro` (or `make repro`) tracks every stage it runs", flush=True)
    os.execvpe(command[0], command, env)


def parser() -> argparse.ArgumentParser:
    root = argparse.ArgumentParser(prog="guided-exploration", description=__doc__.split("\n\n")[0])
    commands = root.add_subparsers(dest="command", required=True)
    p = commands.add_parser("plan", help="plan the exploration of a word the robot does not know")
    p.add_argument("word")
    p.add_argument("--annotation", metavar="B1,B2", help="the behaviors a person would use for WORD (A = 1, others 0)")
    p.add_argument("--budget", type=float, help="seconds per object (default: the experiment's first budget)")
    p.add_argument(
        "--dataset", help="the dataset of an experiment in params.yaml (default: that of the first with time budgets)"
    )
    p.add_argument("--estimator", choices=PLAN_ESTIMATORS, help="default: ba+lex with --annotation, else lex")
    p.add_argument(
        "--adaptive",
        action="store_true",
        help="also print the seconds per object adaptive test-time exploration spent (stage beyond's measurement)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    e = commands.add_parser(
        "example", help='write an example robot\'s features in the generic layout (docs/data.md, "Your own data")'
    )
    e.add_argument("folder", type=Path, help="a new folder to write")
    u = commands.add_parser("ui", help="start the MLflow UI on the tracked runs, on 127.0.0.1")
    u.add_argument("--port", type=int, default=5000)
    return root


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    if args.command == "ui":
        run_ui(args)
        return 0
    try:
        if args.command == "example":
            root = example.write_example(args.folder)
            print(
                f"{root}: {len(example.OBJECTS)} objects, {len(example.CONTEXTS)} behaviors, {len(example.WORDS)} "
                "words; run the method on it with\n"
                f"  dvc exp run -S dataset=custom -S dataset.custom.path={root.resolve()}"
            )
            return 0
        result = run_plan(args)
    except (DataError, UsageError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(result, indent=2) if args.json else format_plan(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
