"""MLflow tracking: a stage's Tracked record written by stages/_common.run (its record file,
data/processed/records/<stage>.json) and logged by the track stage into a real SQLite store
(parent run, params, tags, artifacts, nested runs), once; a store that is locked or cannot be
written (a warning, the outputs kept), and a real `dvc exp run`."""

from __future__ import annotations

import json
import os
import re
import shutil
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest
from mlflow import MlflowClient

from guided_exploration import tracking
from guided_exploration.common import records
from guided_exploration.tracking import Nested, Tracked, TrackingWarning

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "stages"))
import _common  # noqa: E402

ESTIMATORS = ["uniform", "lex", "ba", "ba+lex"]
DVC_ENV = ("DVC_ROOT", "DVC_EXP_NAME", "DVC_EXP_BASELINE_REV", "DVC_STAGE", "MLFLOW_TRACKING_URI", tracking.SWITCH)


@pytest.fixture(autouse=True)
def outside_dvc(monkeypatch):
    for name in DVC_ENV:
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setattr(sys, "argv", ["stages/report.py", "exp2"])  # the stage _common.run runs as


def track(root: Path | None = None) -> dict[str, int]:
    """What stage track does first: log the stages' records (those that name no params with params.yaml's)."""
    config = _common.params() if Path("params.yaml").is_file() else None
    return tracking.log_records(records.present(), config, root=root)


@pytest.fixture(scope="module")
def empty_store(tmp_path_factory) -> Path:
    """A store with MLflow's schema and no run: creating the schema takes seconds, a copy none."""
    path = tmp_path_factory.mktemp("template") / tracking.STORE
    MlflowClient(tracking_uri=f"sqlite:///{path}").search_experiments()
    return path


def store_at(root: Path, empty_store: Path) -> Path:
    root.mkdir(parents=True, exist_ok=True)
    shutil.copy(empty_store, root / tracking.STORE)
    return root


def git_repo(root: Path) -> str:
    root.mkdir(parents=True, exist_ok=True)
    (root / "dvc.yaml").write_text("stages: {}\n")
    for cmd in (
        ["git", "init", "-q"],
        ["git", "add", "-A"],
        ["git", "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "x"],
    ):
        subprocess.run(cmd, cwd=root, check=True, capture_output=True)
    return subprocess.run(
        ["git", "rev-parse", "HEAD"], cwd=root, check=True, capture_output=True, text=True
    ).stdout.strip()


def metrics() -> dict:
    return {
        name: {str(b): {"kappa": 0.1 * i + b / 1000, "n_predicates": 48} for b in (108, 212)}
        for i, name in enumerate(ESTIMATORS)
    }


def fake_stage() -> Tracked:
    """A stage's main(): writes its outputs, then returns what to track."""
    values = metrics()
    out = Path("reports/exp2")
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(json.dumps(values))
    (out / "figure.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    return Tracked(
        "report",
        "ispy32",
        metrics=values,
        artifacts=[out / "metrics.json", out / "figure.png", out / "never-written.png"],
        nested=Nested.grid(values, ("estimator", "budget"), "{estimator} @ {budget} s"),
    )


def runs(root: Path) -> dict:
    client = MlflowClient(tracking_uri=tracking.tracking_uri(root))
    experiment = client.get_experiment_by_name(tracking.EXPERIMENT)
    return {r.info.run_name: r for r in client.search_runs([experiment.experiment_id], max_results=1000)}


def test_a_stage_run_is_tracked_with_params_tags_artifacts_and_nested_runs(tmp_path, monkeypatch, empty_store):
    commit = git_repo(tmp_path / "repo")
    store_at(tmp_path / "repo", empty_store)
    monkeypatch.chdir(tmp_path / "repo")
    (tmp_path / "repo" / "params.yaml").write_text(
        "estimator:\n  names: [uniform, lex, ba, ba+lex]\n  k: 3\nprotocol:\n  exp2: {budgets: [108, 212]}\n"
    )
    _common.run(fake_stage, ending=False)
    client = MlflowClient(tracking_uri=tracking.tracking_uri(tmp_path / "repo"))
    assert client.get_experiment_by_name(tracking.EXPERIMENT) is None  # the stage itself logs nothing
    path = tmp_path / "repo" / "data/processed/records/report@exp2.json"
    record, written = records.read(path), path.read_bytes()
    assert record["stage"] == "report" and record["dataset"] == "ispy32" and record["params"] is None
    # What varies from run to run is kept beside the store, not in the record (an output).
    seconds = records.read_seconds("report@exp2", records.digest(record))
    assert 0 <= seconds["wall"] and 0 < seconds["cpu"] and seconds["dvc"]["stage"] == "report@exp2"
    assert (tmp_path / "repo" / ".stage_seconds").is_dir()
    assert track() == {"logged": 1, "present": 0, "not tracked": 0}

    found = runs(tmp_path / "repo")
    assert (tmp_path / "repo" / "mlflow.db").is_file()
    parent = found["report@exp2"]
    assert parent.info.status == "FINISHED"
    assert parent.data.params == {
        "estimator.names": '["uniform", "lex", "ba", "ba+lex"]',
        "estimator.k": "3",
        "protocol.exp2.budgets": "[108, 212]",
    }
    assert parent.data.tags["stage"] == "report" and parent.data.tags["dataset"] == "ispy32"
    assert parent.data.tags["mlflow.source.git.commit"] == commit
    assert parent.data.metrics["ba_lex/212/kappa"] == pytest.approx(0.3 + 0.212)  # '+' is not allowed in a name
    assert parent.data.metrics["wall_seconds"] == seconds["wall"]
    assert parent.data.metrics["cpu_seconds"] == seconds["cpu"]
    assert parent.data.tags[tracking.RECORD_DIGEST_TAG] == tracking.record_digest(record, seconds)
    client = MlflowClient(tracking_uri=tracking.tracking_uri(tmp_path / "repo"))
    logged = {a.path for a in client.list_artifacts(parent.info.run_id, "reports/exp2")}
    assert logged == {"reports/exp2/metrics.json", "reports/exp2/figure.png"}
    assert (
        json.loads(
            Path(client.download_artifacts(parent.info.run_id, "reports/exp2/metrics.json", str(tmp_path))).read_text()
        )
        == metrics()
    )

    children = {
        name: run for name, run in found.items() if run.data.tags.get("mlflow.parentRunId") == parent.info.run_id
    }
    assert sorted(children) == sorted(f"{e} @ {b} s" for e in ESTIMATORS for b in (108, 212))
    child = children["ba+lex @ 108 s"]
    assert child.data.params == {"estimator": "ba+lex", "budget": "108"} and child.data.tags["estimator"] == "ba+lex"
    assert child.data.metrics == {"kappa": pytest.approx(0.3 + 0.108), "n_predicates": 48}
    assert child.data.tags["mlflow.source.git.commit"] == commit and child.info.status == "FINISHED"
    # Stage track again (DVC skipped the stage: its record is the same): nothing logged twice.
    assert track() == {"logged": 0, "present": 1, "not tracked": 0}
    assert len(runs(tmp_path / "repo")) == len(found)
    # The stage again: the same record, byte for byte (dvc.lock unchanged), a new execution logged.
    _common.run(fake_stage, ending=False)
    assert path.read_bytes() == written
    assert track() == {"logged": 1, "present": 0, "not tracked": 0}
    experiment = client.get_experiment_by_name(tracking.EXPERIMENT).experiment_id
    assert len(client.search_runs([experiment], filter_string="attributes.run_name = 'report@exp2'")) == 2


# DVC_STAGE as DVC sets it: a stage's address, its file first when it is not in dvc.yaml.
ADDRESSES = ["report@exp2", "pipelines/report/dvc.yaml:report@exp2"]


@pytest.mark.parametrize("address", ADDRESSES)
def test_under_dvc_the_store_is_at_dvc_root_and_runs_carry_the_experiment(tmp_path, monkeypatch, empty_store, address):
    """A queued or --temp experiment runs in a temporary copy; DVC_ROOT names the repository.
    The run is named after the stage, whatever file DVC found it in."""
    store_at(tmp_path / "repo", empty_store)
    executor = tmp_path / "executor"
    executor.mkdir()
    monkeypatch.chdir(executor)
    monkeypatch.setenv("DVC_ROOT", str(tmp_path / "repo"))
    monkeypatch.setenv("DVC_EXP_NAME", "sunny-dune")
    monkeypatch.setenv("DVC_EXP_BASELINE_REV", "0" * 40)
    monkeypatch.setenv("DVC_STAGE", address)
    assert tracking.tracking_uri() == f"sqlite:///{tmp_path / 'repo' / 'mlflow.db'}"
    run_id = tracking.log(fake_stage(), {"seed": 0})
    assert not (executor / "mlflow.db").exists() and (tmp_path / "repo" / "mlruns").is_dir()
    run = runs(tmp_path / "repo")["report@exp2 (sunny-dune)"]
    assert run.info.run_id == run_id
    assert run.data.tags["dvc.exp_name"] == "sunny-dune" and run.data.tags["dvc.stage"] == "report@exp2"
    assert run.data.tags["mlflow.source.git.commit"] == "0" * 40


@pytest.mark.parametrize("address", ADDRESSES)
def test_a_record_is_logged_under_the_dvc_context_its_stage_ran_in(tmp_path, monkeypatch, empty_store, address):
    """The stage ran under `dvc exp run -n sunny-dune`; stage track logs its record later,
    in another experiment that skipped the stage: the run is the stage's, named as it ran."""
    store_at(tmp_path / "repo", empty_store)
    monkeypatch.chdir(tmp_path / "repo")
    (tmp_path / "repo" / "dvc.yaml").write_text("stages: {}\n")
    for name, value in (
        ("DVC_EXP_NAME", "sunny-dune"),
        ("DVC_EXP_BASELINE_REV", "0" * 40),
        ("DVC_STAGE", address),
    ):
        monkeypatch.setenv(name, value)
    _common.run(fake_stage, ending=False)
    monkeypatch.setenv("DVC_EXP_NAME", "later")
    monkeypatch.setenv("DVC_EXP_BASELINE_REV", "1" * 40)
    monkeypatch.setenv("DVC_STAGE", "track")
    assert track() == {"logged": 1, "present": 0, "not tracked": 0}
    run = runs(tmp_path / "repo")["report@exp2 (sunny-dune)"]
    assert run.data.tags["dvc.exp_name"] == "sunny-dune" and run.data.tags["dvc.stage"] == "report@exp2"
    assert run.data.tags["mlflow.source.git.commit"] == "0" * 40
    assert track() == {"logged": 0, "present": 1, "not tracked": 0}
    # A record DVC restored (a fresh clone's checkout): no seconds here; logged once, under
    # the experiment logging it.
    shutil.rmtree(tmp_path / "repo" / ".stage_seconds")
    assert track() == {"logged": 1, "present": 0, "not tracked": 0}
    restored = runs(tmp_path / "repo")["report@exp2 (later)"]
    assert "wall_seconds" not in restored.data.metrics and restored.data.tags["dvc.stage"] == "report@exp2"
    assert track() == {"logged": 0, "present": 1, "not tracked": 0}


def test_a_record_that_cannot_be_read_warns_and_the_others_are_logged(tmp_path, monkeypatch, empty_store):
    store_at(tmp_path, empty_store)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "dvc.yaml").write_text("stages: {}\n")
    _common.run(fake_stage, ending=False)
    broken = records.record_path("ingest@custom")
    broken.write_text("{not json")
    with pytest.warns(TrackingWarning, match="ingest@custom.json: not a readable tracking record"):
        assert track() == {"logged": 1, "present": 0, "not tracked": 1}
    assert "report@exp2" in runs(tmp_path)


@pytest.mark.parametrize("case", ["directory", "locked"])
def test_a_store_that_cannot_be_written_warns_and_keeps_the_outputs(tmp_path, monkeypatch, case):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(tracking.store, "SQLITE_TIMEOUT", 0.2)
    lock = None
    if case == "directory":
        (tmp_path / "mlflow.db").mkdir()
    else:
        lock = sqlite3.connect(tmp_path / "mlflow.db", isolation_level=None)
        lock.execute("BEGIN EXCLUSIVE")  # another writer holds the store
    (tmp_path / "dvc.yaml").write_text("stages: {}\n")
    try:
        _common.run(fake_stage, ending=False)
        with pytest.warns(TrackingWarning, match="cannot read the store") as caught:
            assert track() == {"logged": 0, "present": 0, "not tracked": 1}
    finally:
        if lock is not None:
            lock.close()
    assert len(caught) == 1 and "\n" not in str(caught[0].message)
    assert json.loads((tmp_path / "reports/exp2/metrics.json").read_text()) == metrics()
    assert (tmp_path / "reports/exp2/figure.png").is_file()


def read_only(path: Path) -> list[str]:
    """The command prefix that runs a command with ``path`` read-only. Not root: a
    chmod. Root writes through any mode, so there a read-only bind mount of ``path`` in
    a private mount namespace, for that command only."""
    if os.geteuid() != 0:
        path.chmod(0o555 if path.is_dir() else 0o444)
        return []
    if shutil.which("unshare") is None or subprocess.run(["unshare", "-m", "true"], capture_output=True).returncode:
        pytest.skip("as root a read-only store needs a private mount namespace (unshare -m), not available here")
    return ["unshare", "-m", "sh", "-c", 'mount --bind -o ro "$0" "$0" && exec "$@"', str(path)]


@pytest.mark.parametrize(
    "case,cause",
    [
        ("read-only", "OperationalError: attempt to write a readonly database"),
        ("read-only, experiment made", "OperationalError: attempt to write a readonly database"),
        ("locked", "OperationalError: database is locked"),
        ("not a database", "DatabaseError: file is not a database"),
        ("unwritable directory", "OperationalError: unable to open database file"),
    ],
)
def test_a_store_failure_is_one_line_naming_its_cause(tmp_path, empty_store, case, cause):
    """The real ingest stage on a small robot, then the real track stage with a store it
    cannot use: exit 0, the outputs written (ingest never opens the store), and on track's
    stderr one tracking line with sqlite's own words, no traceback."""
    from tests.test_faults import environment, make_robot, stage_folder

    work = stage_folder(tmp_path / "work", make_robot(tmp_path / "robot"))
    store, env, prefix, lock = work / tracking.STORE, environment(), [], None
    if case.startswith("read-only"):
        shutil.copy(empty_store, store)
        if case.endswith("experiment made"):  # the run's insert fails, not the experiment's
            MlflowClient(tracking_uri=tracking.tracking_uri(work)).create_experiment(tracking.EXPERIMENT)
        prefix = read_only(store)
    elif case == "locked":
        shutil.copy(empty_store, store)
        lock = sqlite3.connect(store, isolation_level=None)
        lock.execute("BEGIN EXCLUSIVE")  # another writer holds the store
    elif case == "not a database":
        store.write_bytes(bytes(range(256)) * 64)
    else:
        (tmp_path / "store").mkdir()
        env["MLFLOW_TRACKING_URI"] = f"sqlite:///{tmp_path / 'store' / tracking.STORE}"
        prefix = read_only(tmp_path / "store")
    try:
        ingested, result = (
            subprocess.run(
                [*prefix, sys.executable, str(ROOT / "stages" / script), *args],
                cwd=work,
                env=env,
                capture_output=True,
                text=True,
                timeout=300,
            )
            for script, args in (("ingest.py", ["custom"]), ("track.py", []))
        )
    finally:
        if lock is not None:
            lock.close()
    assert ingested.returncode == 0 and "MLflow" not in ingested.stderr, ingested.stderr
    assert (work / "data/processed/records/ingest@custom.json").is_file()
    assert result.returncode == 0, result.stderr
    lines = result.stderr.splitlines()
    told = [line for line in lines if "MLflow tracking" in line]
    assert len(told) == 1 and cause in told[0] and "not tracked" in told[0], result.stderr
    assert [line for line in lines if not line.startswith("INFO ")] == told, result.stderr
    assert "Traceback" not in result.stderr and "sqlalchemy" not in result.stderr.lower()
    assert json.loads((work / "reports" / "data" / "custom.json").read_text())["n_objects"] == 10
    assert (work / "data" / "processed" / "custom" / "objects.parquet").is_file()


def test_a_failure_midway_warns_once_and_the_stage_goes_on(tmp_path, monkeypatch, empty_store):
    monkeypatch.chdir(store_at(tmp_path, empty_store))
    with pytest.warns(TrackingWarning) as caught, tracking.stage_run("s", {"a": 1}, root=tmp_path) as run:
        monkeypatch.setattr(
            run._client,
            "log_batch",
            lambda *a, **k: (_ for _ in ()).throw(sqlite3.OperationalError("database is locked")),
        )
        run.log_metrics({"kappa": 0.5})
        run.nested("child", {"estimator": "lex"}, {"kappa": 0.1})
        assert not run.active
    assert len(caught) == 1 and "database is locked" in str(caught[0].message)


def test_the_body_s_own_error_passes_through_and_fails_the_run(tmp_path, empty_store):
    store_at(tmp_path, empty_store)
    with pytest.raises(ZeroDivisionError), tracking.stage_run("s", root=tmp_path) as run:
        1 / 0
    assert runs(tmp_path)["s"].info.status == "FAILED" and run.run_id


def test_tracking_can_be_turned_off(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv(tracking.SWITCH, "0")
    _common.run(fake_stage, ending=False)
    assert records.record_path("report@exp2").is_file()  # a declared output, written all the same
    assert track() == {"logged": 0, "present": 0, "not tracked": 1}
    assert not (tmp_path / "mlflow.db").exists() and (tmp_path / "reports/exp2/metrics.json").is_file()


def test_flattening_and_names():
    assert tracking.param_values({"a": {"b": [1, 2], "c": None, "d": "x"}, "e": {}}) == {
        "a.b": "[1, 2]",
        "a.c": "null",
        "a.d": "x",
        "e": "{}",
    }
    assert tracking.metric_values({"ba+lex": {"108": {"kappa": 0.5, "ok": True, "name": "x"}}}) == {
        "ba_lex/108/kappa": 0.5,
        "ba_lex/108/ok": 1.0,
    }
    grid = Nested.grid(
        {"guided": {"1": {"kappa": 0.9}}, "random": {"1": {"kappa": 0.2}}}, ("method", "N"), "{method}, N = {N}"
    )
    assert grid == [
        Nested("guided, N = 1", {"method": "guided", "N": "1"}, {"kappa": 0.9}),
        Nested("random, N = 1", {"method": "random", "N": "1"}, {"kappa": 0.2}),
    ]


def test_the_telemetry_is_off():
    assert os.environ["MLFLOW_DISABLE_TELEMETRY"] == "true"
    from mlflow.telemetry.utils import is_telemetry_disabled

    assert is_telemetry_disabled()
    command, env = tracking.ui_command("sqlite:////x/mlflow.db", 5123)
    assert command[1:] == [
        "ui",
        "--backend-store-uri",
        "sqlite:////x/mlflow.db",
        "--host",
        "127.0.0.1",
        "--port",
        "5123",
        "--workers",
        "1",
    ]
    assert env["MLFLOW_DISABLE_TELEMETRY"] == "true"


@pytest.mark.slow
def test_dvc_exp_run_in_a_temporary_copy_logs_to_the_repository_store(tmp_path, empty_store):
    """A real `dvc exp run --temp -S ...` of a pipeline whose stage returns a Tracked, and
    the track stage, which logs its record into the repository's store."""
    repo = store_at(tmp_path / "repo", empty_store)
    (repo / "stages").mkdir(parents=True)
    for script in ("_common.py", "track.py"):
        shutil.copy(ROOT / "stages" / script, repo / "stages" / script)
    shutil.copytree(ROOT / "src" / "guided_exploration", repo / "src" / "guided_exploration")  # _common runs its tree's
    (repo / "stages" / "fake.py").write_text(
        "import json\nfrom pathlib import Path\nfrom _common import params, run\n"
        "from guided_exploration.common.records import Nested, Tracked\n\n"
        "def main():\n"
        "    k = params()['estimator']['k']\n"
        "    metrics = {e: {'108': {'kappa': k / 10}} for e in ('uniform', 'ba+lex')}\n"
        "    Path('metrics.json').write_text(json.dumps(metrics))\n"
        "    return Tracked('fake', 'ispy32', metrics, ['metrics.json'], Nested.grid(metrics, ('estimator', "
        "'budget'), '{estimator} @ {budget} s'))\n\n"
        "run(main)\n"
    )
    (repo / "params.yaml").write_text("estimator:\n  k: 3\n")
    (repo / "dvc.yaml").write_text(
        "stages:\n  fake:\n    cmd: python stages/fake.py\n    deps: [stages/fake.py]\n    params: [estimator]\n"
        "    outs: [data/processed/records/fake.json]\n    metrics:\n      - metrics.json:\n          cache: false\n"
        "  track:\n    cmd: python stages/track.py\n    always_changed: true\n"
        "    deps: [data/processed/records/fake.json]\n"
    )
    (repo / ".gitignore").write_text("/mlflow.db\n/mlruns/\n")
    env = {k: v for k, v in os.environ.items() if k not in DVC_ENV}
    env |= {"PATH": f"{Path(sys.executable).parent}{os.pathsep}{env['PATH']}", "DVC_NO_ANALYTICS": "1"}
    for cmd in (
        ["git", "init", "-q"],
        ["dvc", "init", "-q"],
        ["git", "add", "-A"],
        ["git", "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "x"],
        ["dvc", "exp", "run", "--temp", "-S", "estimator.k=5", "-n", "k-five"],
    ):
        result = subprocess.run(cmd, cwd=repo, env=env, capture_output=True, text=True, timeout=300)
        assert result.returncode == 0, f"{cmd}: {result.stdout}\n{result.stderr}"
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=repo, capture_output=True, text=True).stdout.strip()
    found = runs(repo)
    parent = found["fake (k-five)"]
    assert parent.data.params == {"estimator.k": "5"}
    assert {k: v for k, v in parent.data.metrics.items() if not k.endswith("_seconds")} == {
        "uniform/108/kappa": 0.5,
        "ba_lex/108/kappa": 0.5,
    }
    assert parent.data.tags["dvc.exp_name"] == "k-five" and parent.data.tags["mlflow.source.git.commit"] == head
    assert {"uniform @ 108 s", "ba+lex @ 108 s"} <= set(found)


def results_runs(root: Path, protocol: str) -> dict:
    client = MlflowClient(tracking_uri=tracking.tracking_uri(root))
    experiment = client.get_experiment_by_name(tracking.results_experiment(protocol))
    return {r.info.run_name: r for r in client.search_runs([experiment.experiment_id], max_results=1000)}


def test_results_are_tracked_once_per_experiment(tmp_path, monkeypatch, empty_store):
    """log_results (the `track` stage) logs a protocol's results in its own MLflow
    experiment, one run per estimator with the budget as the step; the same results again
    log nothing, a DVC experiment logs its own runs beside them."""
    root = store_at(tmp_path / "repo", empty_store)
    commit = git_repo(root)
    monkeypatch.chdir(root)
    values = metrics()
    tags = {"fidelity": "paper", "classifier": "svc-linear C=1 · eq1", "kind": "budget"}
    assert tracking.log_results("exp2", "ispy32", values, {"seed": 0}, tags, root=root) == "logged"
    assert tracking.log_results("exp2", "ispy32", values, {"seed": 0}, tags, root=root) == "present"
    found = results_runs(root, "exp2")
    assert sorted(found) == sorted([*ESTIMATORS, "results@exp2"])
    assert not any(tracking.PARENT_TAG in r.data.tags for r in found.values())  # side by side, not folded
    client = MlflowClient(tracking_uri=tracking.tracking_uri(root))
    lex = found["lex"]
    assert [(m.step, m.value) for m in client.get_metric_history(lex.info.run_id, "kappa")] == [
        (108, pytest.approx(0.1 + 0.108)),
        (212, pytest.approx(0.1 + 0.212)),
    ]
    assert set(lex.data.metrics) == {"kappa", "n_predicates"}
    for key in ("protocol", "dataset", "fidelity", "classifier", "estimator"):
        assert lex.data.tags[key] == lex.data.params[key]
    assert lex.data.tags["estimator"] == "lex" and lex.data.tags["protocol"] == "exp2"
    assert lex.data.tags[tracking.DVC_EXPERIMENT_TAG] == tracking.WORKSPACE
    assert lex.data.tags[tracking.GIT_COMMIT_TAG] == commit and lex.data.tags[tracking.DIGEST_TAG]
    assert found["results@exp2"].data.metrics == {} and found["results@exp2"].data.params == {"seed": "0"}
    exp2 = tracking.experiment_id(name=tracking.results_experiment("exp2"))
    view = json.loads(client.get_experiment(exp2).tags[tracking.VIEW_TAG])  # the chart view `make ui` prints
    assert view["searchFilter"] == tracking.PAPER_FILTER and view["chartsSearchFilter"] == "kappa"

    # `dvc exp run -n per-second ...`: its own runs, in the same experiment, lined up by estimator.
    monkeypatch.setenv("DVC_EXP_NAME", "per-second")
    monkeypatch.setenv("DVC_STAGE", "track")
    assert tracking.log_results("exp2", "ispy32", values, {"seed": 0}, tags, root=root) == "logged"
    assert tracking.log_results("exp2", "ispy32", values, {"seed": 0}, tags, root=root) == "present"
    found = results_runs(root, "exp2")
    variant = found["lex (per-second)"]
    assert variant.data.tags[tracking.DVC_EXPERIMENT_TAG] == "per-second" and variant.data.tags["dvc.exp_name"]
    assert variant.data.tags["estimator"] == "lex" and "results@exp2 (per-second)" in found
    assert len(found) == 2 * (1 + len(ESTIMATORS))


def test_fractional_budgets_are_logged_at_the_rounded_second(tmp_path, monkeypatch, empty_store):
    root = store_at(tmp_path, empty_store)
    monkeypatch.chdir(root)
    values = {"ba": {"108.0": {"kappa": 0.1}, "212.4": {"kappa": 0.2}}}
    assert tracking.log_results("custom", "robot", values, root=root) == "logged"
    run = results_runs(root, "custom")["ba"]
    client = MlflowClient(tracking_uri=tracking.tracking_uri(root))
    assert [(m.step, m.value) for m in client.get_metric_history(run.info.run_id, "kappa")] == [(108, 0.1), (212, 0.2)]
    assert [(m.step, m.value) for m in client.get_metric_history(run.info.run_id, "budget")] == [(212, 212.4)]
    assert tracking.budget_step("212.6") == 213


def test_a_stage_run_with_a_wall_of_keys_keeps_its_top_level_metrics(tmp_path, monkeypatch, empty_store):
    """The report stage's record holds every estimator x budget cell: its run keeps the
    top-level metrics only (the cells are the results experiments' runs)."""
    root = store_at(tmp_path, empty_store)
    monkeypatch.chdir(root)
    cells = {e: {str(b): {"kappa": 0.1, "auc": 0.5} for b in range(20)} for e in ESTIMATORS}
    _common.run(lambda: Tracked("report", "ispy32", {"n_rows": 3, **cells}), ending=False)
    track(root)
    run = runs(root)["report@exp2"]
    assert set(run.data.metrics) == {"n_rows", "wall_seconds", "cpu_seconds"}
    assert run.data.tags[tracking.OMITTED_TAG].startswith(f"{len(ESTIMATORS) * 20 * 2} ")


def test_the_ui_pages(tmp_path, empty_store):
    assert tracking.experiment_id(tracking.tracking_uri(tmp_path)) is None  # nothing tracked yet
    assert tracking.view_page("7").endswith(
        "/runs?workflowType=machine_learning&compareRunsMode=CHART&viewStateShareKey=paper"
    )
    page = tracking.chart_page("7")
    assert page.startswith("#/experiments/7/runs?workflowType=machine_learning&compareRunsMode=CHART&")
    assert "searchFilter=tags.paper%20%3D%20%27true%27" in page
    assert tracking.chart_page("7", None).endswith("orderByAsc=false")


def test_committed_records_hold_only_what_the_inputs_determine():
    """Every committed stage record (data/processed/records/) is an output a rerun writes
    byte for byte again, so no clock may reach it: no key names seconds or times (a stage's
    seconds go to .stage_seconds/)."""
    from tests.helpers import ROOT

    committed = records.present(ROOT / records.RECORDS)
    assert len(committed) >= 40

    timed = {path.name: records.clock_keys(json.loads(path.read_text())) for path in committed}
    timed = {name: keys for name, keys in timed.items() if keys}
    assert timed == {}, timed


@pytest.mark.parametrize(
    "metrics, nested, key",
    [
        ({"n_rows": 3, "seconds": 247.1}, [], "metrics/seconds"),
        ({"fit": {"wall_time": 1.5}}, [], "metrics/fit/wall_time"),
        ({}, [Nested("lex", {"estimator": "lex"}, {"elapsed": 2.0})], "nested[0][2]/elapsed"),
    ],
)
def test_a_record_holding_a_clock_reading_is_refused_and_nothing_is_written(tmp_path, metrics, nested, key):
    """records.write is where every stage's record is written, so it is where a clock is kept
    out of them: a key naming seconds or times anywhere in the metrics or the nested runs
    is a ValueError naming the file and the key, and no record (nor its seconds) is left."""
    path = tmp_path / "records" / "classifiers@exp2.json"
    with pytest.raises(ValueError, match=r"classifiers@exp2\.json.*holds clock readings \(" + re.escape(key) + r"\)"):
        records.write(Tracked("classifiers@exp2", "ispy32", metrics, nested=nested), path, 1.0, 1.0)
    assert not path.exists()
    assert not (tmp_path / records.SECONDS).exists()
    assert records.clock_keys({"metrics": {"n_rows": 3, "kappa": {"108": 0.2}}}) == []


ENDING_STAGE = """import atexit, sys, threading, time
from pathlib import Path
from _common import run
from guided_exploration.common.records import Tracked

def main():
    atexit.register(lambda: Path("atexit.txt").write_text("ran"))
    if sys.argv[2:] == ["thread"]:
        def late():
            time.sleep(0.5)
            Path("thread.txt").write_text("done")
        threading.Thread(target=late).start()
    print("no newline yet", end="")
    return Tracked("fake", None, {"n": 1})

run(main)
print(" after run")
"""


@pytest.mark.parametrize("thread", [False, True], ids=["alone", "a thread still running"])
def test_a_stage_process_ends_after_its_record_with_its_exit_handlers_and_streams(tmp_path, thread):
    """_common.run ends a stage's process once its record is written: code 0, the atexit
    handlers run, stdout flushed (unbuffered or not), nothing after run(); a thread still
    running is waited for."""
    repo = tmp_path / "repo"
    (repo / "stages").mkdir(parents=True)
    shutil.copy(ROOT / "stages" / "_common.py", repo / "stages" / "_common.py")
    shutil.copytree(ROOT / "src" / "guided_exploration", repo / "src" / "guided_exploration")
    (repo / "stages" / "fake.py").write_text(ENDING_STAGE)
    (repo / "dvc.yaml").write_text("stages: {}\n")
    env = {k: v for k, v in os.environ.items() if k not in (*DVC_ENV, "PYTHONUNBUFFERED")}
    result = subprocess.run(
        [sys.executable, "stages/fake.py", "x", *(["thread"] if thread else [])],
        cwd=repo,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout == "no newline yet"
    assert records.read(repo / "data/processed/records/fake@x.json")["metrics"] == {"n": 1}
    assert (repo / "atexit.txt").read_text() == "ran"
    assert (repo / "thread.txt").is_file() == thread
