"""`guided-exploration plan WORD` in a workspace built from the real ispy32 data: the
ingested tables, the known predicates' reliability weights and the repository's
params.yaml (a clean clone has no data/processed/). The plans run as subprocesses; the
quick refusals call the same ``main`` in this process."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from guided_exploration import cli, datasets
from guided_exploration.common.io import write_parquet
from guided_exploration.method.classifiers import ClassifierSpec
from guided_exploration.method.reliability import reliability_weights
from guided_exploration.protocols.budget import setup as exp2_setup

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def workspace(tmp_path_factory, ispy32, params) -> Path:
    """What `dvc repro contexts` leaves for the plan command, for the known predicates only."""
    root = tmp_path_factory.mktemp("plan")
    shutil.copy(ROOT / "params.yaml", root / "params.yaml")
    datasets.write(ispy32, root / "data" / "processed" / "ispy32")
    setup = exp2_setup.Setup.of(ispy32)
    wide = reliability_weights(
        ispy32,
        setup.known,
        setup.explored,
        ClassifierSpec.from_params(params["protocol"]["exp2"]["classifier"]),
        n_jobs=2,
    )
    long = (
        wide.reset_index()
        .melt(id_vars="predicate", var_name="context", value_name="weight")
        .assign(objects=datasets.EXPLORED)
    )
    write_parquet(long, root / "data" / "processed" / "protocols" / "exp2" / "contexts" / "reliability.parquet")
    return root


def plan(cwd: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "guided_exploration.cli", "plan", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=120,
    )


def plan_here(workspace: Path, monkeypatch, capsys, *args: str) -> tuple[int, str, str]:
    monkeypatch.chdir(workspace)
    status = cli.main(["plan", *args])
    out = capsys.readouterr()
    return status, out.out, out.err


def respects_the_graph(ds: datasets.Dataset, sequence: list[str]) -> bool:
    """Each behavior is available where the previous one left the object, used at most max_uses times."""
    moves = {(t.behavior, t.from_state): t.to_state for t in ds.transitions.itertuples()}
    state = ds.initial_state
    for behavior in sequence:
        if (behavior, state) not in moves or sequence.count(behavior) > ds.max_uses:
            return False
        state = moves[behavior, state]
    return True


def test_plan_with_an_annotation_fits_the_budget_and_the_state_graph(workspace, ispy32, monkeypatch, capsys):
    result = plan(workspace, "squishy", "--annotation", "press,grasp", "--json")
    assert result.returncode == 0, result.stderr
    out = json.loads(result.stdout)
    assert out["estimator"] == "ba+lex" and out["annotation"] == ["press", "grasp"] and out["budget"] == 108
    seconds = ispy32.behaviors.set_index("behavior")["seconds"]
    assert out["sequence"] and sum(seconds[b] for b in out["sequence"]) <= 108 + 1e-9
    assert out["seconds"] == pytest.approx(sum(seconds[b] for b in out["sequence"]))
    assert respects_the_graph(ispy32, out["sequence"])
    # ba: A = 0 outside press and grasp, so those get epsilon only.
    values = {b["behavior"]: b["value"] for b in out["behaviors"]}
    assert max(values, key=values.get) in ("press", "grasp")
    assert all(v == pytest.approx(0.001) for b, v in values.items() if b not in ("press", "grasp"))
    assert set(out["sequence"]) <= {"press", "grasp", "drop", "lift", "hold", "lower", "look", "push"}

    status, text, _ = plan_here(workspace, monkeypatch, capsys, "squishy", "--annotation", "press,grasp")
    assert status == 0 and "Nearest known predicates" in text and "Behavior values v(b)" in text
    assert " -> ".join(out["sequence"]) in text  # the same seeded plan


def test_plan_json_lists_the_nearest_known_predicates(workspace, ispy32):
    result = plan(workspace, "heavy", "--json", "--budget", "212")
    assert result.returncode == 0, result.stderr
    out = json.loads(result.stdout)
    known = set(ispy32.predicates.loc[ispy32.predicates["known"], "predicate"])
    neighbours = [n["predicate"] for n in out["neighbours"]]
    assert out["estimator"] == "lex" and len(neighbours) >= 3 and set(neighbours) <= known - {"heavy"}
    assert "light" in neighbours  # glove50's nearest known word to "heavy"
    scores = [n["poscos"] for n in out["neighbours"]]
    assert scores == sorted(scores, reverse=True) and all(0 <= s <= 1 for s in scores)
    assert any("'heavy' is a known predicate" in note for note in out["notes"])
    assert sum(out["context_weights"].values()) > 0 and len(out["context_weights"]) == 17
    assert 0 < out["seconds"] <= 212 and respects_the_graph(ispy32, out["sequence"])


def test_a_word_without_vector_or_annotation_falls_back_to_uniform(workspace, monkeypatch, capsys):
    result = plan(workspace, "zzqxv")
    assert result.returncode == 0, result.stderr
    assert "missing (not in the vocabulary)" in result.stdout
    assert "no word vector for 'zzqxv'" in result.stdout and "falls back to uniform" in result.stdout
    status, text, _ = plan_here(workspace, monkeypatch, capsys, "zzqxv", "--json")
    out = json.loads(text)
    assert status == 0 and out["neighbours"] == [] and len(set(out["context_weights"].values())) == 1


def test_plan_with_the_estimators_that_need_no_annotator(workspace, monkeypatch, capsys):
    """norms reads the ingested modality norms (any word of them, not only the dataset's),
    text the configured behavior descriptions; a word outside the norms falls back."""
    status, text, _ = plan_here(workspace, monkeypatch, capsys, "abrasive", "--estimator", "norms", "--json")
    out = json.loads(text)
    assert status == 0 and not out["notes"]
    assert next(iter(out["context_weights"])).endswith("__haptics")  # Lynott & Connell: abrasive is mostly haptic
    status, text, _ = plan_here(workspace, monkeypatch, capsys, "rattles", "--estimator", "norms", "--json")
    out = json.loads(text)
    assert status == 0 and any("not in ispy32's modality norms: norms falls back to uniform" in n for n in out["notes"])
    assert len(set(out["context_weights"].values())) == 1
    for estimator in ("text", "text+lex", "prior", "lex_all"):
        status, text, err = plan_here(workspace, monkeypatch, capsys, "heavy", "--estimator", estimator, "--json")
        out = json.loads(text)
        assert status == 0, err
        assert sum(out["context_weights"].values()) > 0 and out["sequence"]


def test_a_budget_below_every_behavior_gives_an_empty_sequence(workspace):
    result = plan(workspace, "heavy", "--budget", "0.5")
    assert result.returncode == 0, result.stderr
    assert (
        "(empty)" in result.stdout and "below every behavior" in result.stdout and "look, takes 0.8 s" in result.stdout
    )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["heavy", "--annotation", "look,fly"], "unknown behavior 'fly'; ispy32's behaviors: look, press"),
        (["heavy", "--dataset", "nope"], "unknown dataset 'nope'; ingested: ispy32"),
        (["heavy", "--estimator", "ba"], "estimator ba needs --annotation"),
        (["heavy", "--budget", "-3"], "--budget must be a number of seconds >= 0"),
    ],
)
def test_bad_arguments_exit_2_with_a_message(workspace, monkeypatch, capsys, args, message):
    status, out, err = plan_here(workspace, monkeypatch, capsys, *args)
    assert status == 2 and message in err and out == ""


def test_an_oracle_cannot_plan_a_new_word(workspace, monkeypatch, capsys):
    with pytest.raises(SystemExit) as exit_:
        plan_here(workspace, monkeypatch, capsys, "heavy", "--estimator", "oracle")
    assert exit_.value.code == 2 and "invalid choice: 'oracle'" in capsys.readouterr().err


def test_missing_reliability_weights_say_which_stage_to_run(workspace, tmp_path, monkeypatch, capsys):
    shutil.copy(workspace / "params.yaml", tmp_path / "params.yaml")
    shutil.copytree(workspace / "data" / "processed" / "ispy32", tmp_path / "data" / "processed" / "ispy32")
    status, _, err = plan_here(tmp_path, monkeypatch, capsys, "heavy")
    assert status == 2 and "exp2/contexts/reliability.parquet: no reliability weights" in err
    assert "dvc repro pipelines/contexts/dvc.yaml:contexts@exp2" in err
    shutil.rmtree(tmp_path / "data" / "processed" / "ispy32")
    status, _, err = plan_here(tmp_path, monkeypatch, capsys, "heavy")
    ingest = "pipelines/ingest/dvc.yaml:ingest@ispy32"
    assert status == 2 and f"dataset 'ispy32' is not ingested yet: run `dvc repro {ingest}`" in err


def test_the_console_script_runs_the_same_command(workspace):
    script = Path(sys.executable).with_name("guided-exploration")
    if not script.is_file():
        pytest.skip("the package is not installed with its console script (pip install -e .)")
    result = subprocess.run(
        [str(script), "plan", "heavy", "--annotation", "look,fly"],
        cwd=workspace,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2 and "unknown behavior 'fly'" in result.stderr


def test_adaptive_expectation_reads_stage_beyonds_measurement(tmp_path, monkeypatch):
    from guided_exploration import advice

    monkeypatch.chdir(tmp_path)
    with pytest.raises(advice.UsageError, match=r"run `dvc repro pipelines/beyond/dvc.yaml:beyond@exp2`"):
        advice.adaptive_expectation("exp2", "lex", 108.0)
    cell = {"kappa": 0.1, "ci_low": 0.0, "ci_high": 0.2}
    measured = {
        "fixed": {"lex": {"108": {**cell, "seconds_per_object": 101.0}, "212": {**cell, "seconds_per_object": 205.0}}},
        "adaptive": {"lex": {"108": {**cell, "seconds_per_object": 14.0}, "212": {**cell, "seconds_per_object": 33.0}}},
    }
    (tmp_path / "reports" / "exp2").mkdir(parents=True)
    (tmp_path / "reports" / "exp2" / "adaptive.json").write_text(json.dumps(measured))
    found = advice.adaptive_expectation("exp2", "lex", 200.0)
    assert found["budget"] == 212.0
    assert {p: c["seconds_per_object"] for p, c in found["policies"].items()} == {"fixed": 205.0, "adaptive": 33.0}
    with pytest.raises(advice.UsageError, match=r"no estimator 'norms'"):
        advice.adaptive_expectation("exp2", "norms", 108.0)
