"""The real pipeline, run by DVC in a temporary copy of the repository."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from guided_exploration.common.records import stage_address
from guided_exploration.config import stage_deps
from guided_exploration.config.params import compose
from tests.helpers import ROOT, run, working_copy

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def repo(tmp_path_factory, mirror) -> Path:
    """A fresh git repository holding the project's files (as a clean clone would)."""
    if mirror is None:
        pytest.skip("needs the local mirror")
    return working_copy(tmp_path_factory.mktemp("clone") / "repo")


def test_repro_twice_reruns_nothing(repo):
    # Untracked (MLflow logging is test_tracking.py's and the exp run's below).
    first = run(["dvc", "repro", stage_address("ingest")], repo, GUIDED_EXPLORATION_TRACKING="0")
    assert (
        f"Running stage '{stage_address('fetch', 'perception_classifiers')}'" in first.stdout
        and f"Running stage '{stage_address('ingest', 'ispy32')}'" in first.stdout
    )
    report = json.loads((repo / "reports" / "data" / "ispy32.json").read_text())
    assert report["n_test_predicates"] == 48
    assert all(
        (repo / "data" / "raw" / s / "manifest.json").is_file()
        for s in ("perception_classifiers", "object_exploration", "perception_pomdp")
    )
    second = run(["dvc", "repro", stage_address("ingest")], repo, GUIDED_EXPLORATION_TRACKING="0")
    assert "Running stage" not in second.stdout
    assert "didn't change" in second.stdout


# The quick profile on one protocol of each kind, exp2 and exp1 (the others are the same
# code on other settings: the authors' fidelity mode, the balanced classifier, repeated
# splits (test_splits.py), random explored objects; the fidelity modes are held to each other in test_fidelity.py and
# test_exp2_engine.py), with the classifier study on a few known predicates and two of its
# candidates.
DROPPED = ["exp2_authors", "exp2_balanced", "exp2_authors_balanced", "exp2_splits", "exp1_random"]
CANDIDATES = [
    "linear_std",
    "linear_std_balanced",
    "linear_std_balanced_C0p1",
    "rbf_std_balanced",
    "rbf_std_balanced_C10",
    "logreg_std_balanced",
]
# The stages the assertions read: track, after every stage whose record it logs (claims,
# which reads every report stage's verdicts and beyond@exp2's, the classifier study and the
# controls, whose reduced run is tests/test_controls.py's). exp2's walks per policy choice
# cut to 20 (from 100): no assertion reads a policy's Monte-Carlo precision.
TARGETS = ["track"]
QUICK = [
    "-S",
    "profile=quick",
    "-S",
    "+protocol.exp2.profiles.quick.n_walks=20",
    "-S",
    "classifier_study.exp2.known=[blue,brown,can,cup,bottle,container]",
    "-S",
    "classifier_study.exp2.context_only=[]",
    *(arg for name in DROPPED for arg in ("-S", f"~protocol.{name}")),
    *(arg for c in CANDIDATES for arg in ("-S", f"~classifier_study.exp2.candidates.{c}")),
    # The balanced fit set serves only the dropped protocols here (the study fits its candidate itself).
    "-S",
    "~fits.ispy32_linear_balanced",
]


def test_quick_profile_through_dvc_exp_run(repo):
    """Both experiments through the same stages on the reduced profile, as
    `dvc exp run -S profile=quick` (the other protocols removed with ``~protocol.<name>``,
    the stages up to ``TARGETS``). The first run untracked (each stage's MLflow run is
    test_tracking.py's), the second tracked: its track stage logs the results to MLflow."""
    result = run(["dvc", "exp", "run", *TARGETS, *QUICK], repo, GUIDED_EXPLORATION_TRACKING="0")
    assert not any(f"@{name}'" in line for name in DROPPED for line in result.stdout.splitlines()), result.stdout
    for stage in ("contexts", "surrogate", "policies", "evaluate", "report"):
        for experiment in ("exp1", "exp2"):
            # A stage whose inputs come out identical to the committed lock is skipped.
            name = stage_address(stage, experiment)
            assert f"Running stage '{name}'" in result.stdout or f"Stage '{name}' didn't change" in result.stdout
    assert f"Running stage '{stage_address('policies', 'exp2')}'" in result.stdout
    # track logs the records of this run: it runs last, after the stages claims does not read.
    ran = [line for line in result.stdout.splitlines() if line.startswith("Running stage")]
    assert ran[-1] == "Running stage 'track':" and {
        f"Running stage '{stage_address('classifiers', 'exp2')}':",
        "Running stage 'controls':",
    } <= set(ran)
    metrics = json.loads((repo / "reports" / "exp2" / "metrics.json").read_text())
    paper = ["uniform", "lex", "ba", "ba+lex", "oracle", "oracle_upper", "random"]
    # exp2 names its own estimators: the paper's, the annotation-free priors, the authors' ablations.
    assert sorted(metrics) == sorted([*paper, "norms", "text", "text+lex", "prior", "lex_all", "majority"])
    for name, cells in metrics.items():
        # The sweep's tight budgets beside the paper's (paper_budgets: 108, 212, 316).
        assert sorted(cells, key=float) == ["5", "10", "20", "40", "60", "108", "212", "316"]
        for cell in cells.values():
            assert {
                "kappa",
                "kappa_spread",
                "kappa_reference",
                "accuracy",
                "f1",
                "n_predicates",
                "repetitions",
                "ci_low",
                "ci_high",
            } <= set(cell)
            assert set(cell["vs_random" if name != "random" else "vs_uniform"]) == {
                "diff",
                "ci_low",
                "ci_high",
                "p",
                "wins",
                "ties",
                "losses",
            }
            assert cell["n_predicates"] == 4 and cell["repetitions"] == (1 if name == "majority" else 3)
            assert -1 <= cell["ci_low"] <= cell[cell["primary"]] <= cell["ci_high"] <= 1
            assert cell["kappa_reference"] >= cell["kappa"] - 1e-9
            # The AUC of the Eq. 1 vote beside kappa; the majority casts no vote.
            assert (cell["auc"] is None) == (name == "majority")
            if cell["auc"] is not None:
                assert (
                    0 <= cell["auc_ci_low"] <= cell["auc"] <= cell["auc_ci_high"] <= 1 and cell["auc_n_predicates"] == 4
                )
    assert all(abs(c["kappa"]) < 1e-9 for c in metrics["majority"].values())
    exp1 = json.loads((repo / "reports" / "exp1" / "metrics.json").read_text())
    # icra2014 has no behavior annotations: every estimator but ba and ba+lex, and the majority.
    assert sorted(exp1) == ["lex", "majority", "oracle", "oracle_upper", "random", "uniform"]
    assert sorted(exp1["lex"], key=int) == [str(n) for n in range(1, 12)]
    assert set(exp1["random"]["1"]["by_type"]) == {"color", "weight", "contents"}
    assert set(exp1["lex"]["1"]["vs_random"]) >= {"diff", "p", "wins"}
    summary = json.loads((repo / "reports" / "exp1" / "summary.json").read_text())
    reach = summary["reach"]
    assert reach["threshold"] == 0.95 and set(reach["smallest_n"]) == set(exp1)
    assert (
        summary["sampling"]["explored_sampling"] == "stratified"
        and summary["sampling"]["runs_with_a_word_below_2_2"] == 0
    )
    claimed = json.loads((repo / "reports" / "claims.json").read_text())["claims"]
    assert {(r["protocol"], r["claim"]) for r in claimed} >= {("exp1", "lex_vs_random"), ("exp2", "ba_vs_uniform")}
    assert "| guided exploration (lex) beats random behaviors | exp1 |" in (repo / "reports" / "claims.md").read_text()
    for figure in (
        "exp2/figures/kappa_by_budget",
        "exp2/figures/kappa_by_budget_others",
        "exp2/figures/differences_vs_uniform",
        "exp1/figures/kappa_by_behaviors",
        "exp1/figures/kappa_n1",
        "exp2/sensorimotor_mds",
        "exp1/sensorimotor_mds",
        "figures/exp2_classifiers",
    ):
        assert (repo / "reports" / f"{figure}.png").stat().st_size > 10_000, figure
    # Every file the pipeline wrote under reports/ and data/processed/ lies in a declared output.
    locks = [yaml.safe_load(lock.read_text())["stages"] for lock in stage_deps.lock_files(repo)]
    outs = [repo / o["path"] for lock in locks for stage in lock.values() for o in stage.get("outs", [])]
    written = [f for top in ("reports", "data/processed") for f in (repo / top).rglob("*") if f.is_file()]
    undeclared = sorted(
        str(f.relative_to(repo)) for f in written if not any(f == o or f.is_relative_to(o) for o in outs)
    )
    committed = set(run(["git", "ls-files", "reports"], repo).stdout.split())
    # What `make bench` and `make bench-scale` write (committed; no DVC stage makes them).
    benchmarks = {"reports/bench.json", "reports/bench_scale.json", "reports/figures/bench_scale.png"}
    assert [f for f in undeclared if f not in benchmarks and (f not in committed or "figures" in f)] == [], undeclared
    assert "| ba+lex |" in (repo / "reports" / "exp2" / "summary.md").read_text()
    # Beyond the paper (stage beyond@exp2): fixed and adaptive test-time policies, the priors
    # against the annotators, the ablation table and the kappa-vs-seconds figure.
    adaptive = json.loads((repo / "reports" / "exp2" / "adaptive.json").read_text())
    assert sorted(adaptive) == ["adaptive", "adaptive_authors", "best_one", "fixed"]
    for policy, by in adaptive.items():
        assert sorted(by) == sorted(e for e in metrics if e != "majority") and all(
            sorted(cells, key=float) == ["108", "212", "316"] for cells in by.values()
        )
        for estimator, cells in by.items():
            for budget, cell in cells.items():
                assert -1 <= cell["ci_low"] <= cell["kappa"] <= cell["ci_high"] <= 1 and cell["n_predicates"] == 4
                assert 0 <= cell["seconds_per_object"] <= float(budget)
                assert (
                    cell["training_seconds_per_object"]
                    == adaptive["fixed"][estimator][budget]["training_seconds_per_object"]
                )
                assert 0 <= cell["idle_unweighted_share"] <= cell["idle_share"] <= 1
                if policy != "fixed":
                    assert (
                        cell["seconds_per_object"] <= adaptive["fixed"][estimator][budget]["seconds_per_object"] + 1e-6
                    )
                    assert {"estimate", "ci_low", "ci_high", "p", "p_equivalence", "mde"} <= set(cell["vs_fixed"])
    tested = json.loads((repo / "reports" / "exp2" / "adaptive_tests.json").read_text())
    assert sorted(tested["vs_fixed"]) == ["adaptive", "adaptive_authors", "best_one"]
    assert sorted(tested["vs_best_one"]) == ["adaptive", "adaptive_authors"]
    priors = json.loads((repo / "reports" / "exp2" / "priors.json").read_text())
    assert {"norms", "text", "lex"} <= set(priors) and priors["norms"]["n_predicates"] == 4
    ablations = json.loads((repo / "reports" / "exp2" / "ablations.json").read_text())
    assert {"lex · uniform_costs", "lex · no_preconditions", "prior", "lex_all"} <= set(ablations["rows"])
    assert (repo / "reports" / "figures" / "exp2_kappa_vs_seconds.png").stat().st_size > 10_000
    again = run(["dvc", "exp", "run", *TARGETS, *QUICK], repo)
    # Only the tracking stage runs again (always).
    assert [line for line in again.stdout.splitlines() if line.startswith("Running stage")] == [
        "Running stage 'track':"
    ]
    shown = run(["dvc", "metrics", "show", "--json"], repo).stdout
    assert "kappa_reference" in shown


def test_params_yaml_is_the_composed_conf(tmp_path):
    composed = compose(ROOT, output=tmp_path / "params.yaml")
    assert yaml.safe_load(composed.read_text()) == yaml.safe_load((ROOT / "params.yaml").read_text())


def test_custom_dataset_override_composes(tmp_path):
    out = compose(ROOT, ["dataset=custom", "dataset.custom.path=/somewhere"], output=tmp_path / "p.yaml")
    config = yaml.safe_load(out.read_text())
    assert list(config["dataset"]) == ["custom"] and config["dataset"]["custom"]["path"] == "/somewhere"
