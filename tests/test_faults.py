"""Faults leave nothing behind and experiments run their own code: a stage killed
(SIGKILL) mid-write resumes to byte-identical outputs with no temporary left, outputs
honour the umask, and a queued or temporary DVC experiment imports the library of its
own snapshot, not the tree the virtualenv's editable install points at."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from guided_exploration.common.records import stage_address
from guided_exploration.config.params import compose
from guided_exploration.sources import fetch, sources_from_params
from tests.helpers import make_robot, working_copy

ROOT = Path(__file__).resolve().parents[1]
DVC_ENV = ("DVC_ROOT", "DVC_EXP_NAME", "DVC_EXP_BASELINE_REV", "DVC_STAGE", "MLFLOW_TRACKING_URI", "PYTHONPATH")
# A library edit whose effect shows in ingest's data report (a DVC metric).
REPORT = Path("src/guided_exploration/results/data_report.py")
INGEST = stage_address("ingest", "ispy32")
INGEST_LOCK = Path(stage_address("ingest")).with_suffix(".lock")
UNEDITED, EDITED = '"n_objects": int(len(ds.objects)),', '"n_objects": int(len(ds.objects)) + 1000,'


def environment(**extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in DVC_ENV}
    return env | {
        "PATH": f"{Path(sys.executable).parent}{os.pathsep}{env['PATH']}",
        "DVC_NO_ANALYTICS": "1",
        "MPLBACKEND": "Agg",
        **extra,
    }


def run(cmd: list[str], cwd: Path, env: dict[str, str], **kwargs) -> subprocess.CompletedProcess:
    result = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=600, **kwargs)
    assert result.returncode == 0, f"{' '.join(cmd)} failed ({result.returncode}):\n{result.stdout}\n{result.stderr}"
    return result


def stage_folder(work: Path, robot: Path) -> Path:
    """A folder to run `python stages/ingest.py custom` in: params.yaml for the robot."""
    work.mkdir(parents=True, exist_ok=True)
    compose(ROOT, ["dataset=custom", f"dataset.custom.path={robot}"], output=work / "params.yaml")
    (work / "dvc.yaml").write_text("stages: {}\n")  # the tracking store's root
    return work


def ingest(work: Path, env: dict[str, str], **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(ROOT / "stages" / "ingest.py"), "custom"],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        **kwargs,
    )


@pytest.mark.parametrize("umask,file_mode,dir_mode", [(0o022, 0o644, 0o755), (0o077, 0o600, 0o700)])
def test_outputs_honour_the_umask(tmp_path, umask, file_mode, dir_mode):
    work = stage_folder(tmp_path / "work", make_robot(tmp_path / "robot"))
    result = ingest(work, environment(GUIDED_EXPLORATION_TRACKING="0"), umask=umask)
    assert result.returncode == 0, result.stderr
    written = [
        work / "data" / "processed" / "custom",
        *(work / "data" / "processed" / "custom").rglob("*"),
        work / "reports" / "data" / "custom.json",
        work / "reports" / "data" / "custom.md",
    ]
    assert len(written) > 10
    modes = {str(p.relative_to(work)): p.stat().st_mode & 0o777 for p in written}
    assert modes == {name: dir_mode if (work / name).is_dir() else file_mode for name in modes}


def outputs(repo: Path, dataset: str) -> dict[str, bytes]:
    files = [*(repo / "data" / "processed" / dataset).rglob("*"), *(repo / "reports" / "data").glob(f"{dataset}.*")]
    return {str(f.relative_to(repo)): f.read_bytes() for f in files if f.is_file()}


def temporaries(repo: Path) -> list[str]:
    return sorted(str(p.relative_to(repo)) for p in repo.rglob("*.tmp") if ".git" not in p.relative_to(repo).parts)


@pytest.mark.slow
def test_a_stage_killed_mid_write_resumes_to_the_same_outputs_and_leaves_nothing(tmp_path, mirror, params):
    """`dvc repro --single-item ingest@ispy32` (Parquet tables and the data report, a
    metric) killed while its tables are half written; the rerun removes the killed run's
    temporary folder and writes what an uninterrupted run writes, byte for byte. Its deps
    come first without DVC: the sources fetched by the fetch stage's function and the check
    stage's script (tests/test_pipeline.py runs them through DVC)."""
    if mirror is None:
        pytest.skip("needs the local mirror")
    repo = working_copy(tmp_path / "repo")
    env = environment(GUIDED_EXPLORATION_TRACKING="0")
    fetch(sources_from_params(params["sources"]), repo / "data" / "manifests", repo / "data" / "raw", mirror=mirror)
    run([sys.executable, "stages/check.py"], repo, env)
    processed = repo / "data" / "processed"
    killed = subprocess.Popen(
        ["dvc", "repro", "--single-item", INGEST],
        cwd=repo,
        env=env,
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.monotonic() + 300
    # Mid-write: the temporary folder holds a first table, the observations are to come.
    while not any(processed.glob(".ispy32.*.tmp/objects.parquet")):
        assert killed.poll() is None, "ingest ended before it was killed"
        assert time.monotonic() < deadline, "ingest never started writing"
        time.sleep(0.005)
    os.killpg(killed.pid, signal.SIGKILL)
    killed.wait()
    left = temporaries(repo)  # the folder, and maybe the table being written in it
    assert left and left[0].startswith("data/processed/.ispy32.") and all(p.startswith(left[0]) for p in left)
    assert (repo / left[0] / "objects.parquet").is_file() and not (processed / "ispy32").exists()

    rerun = run(["dvc", "repro", "--single-item", INGEST], repo, env)
    assert f"Running stage '{INGEST}'" in rerun.stdout
    assert f"removed 1 temporary output left by a killed run: {left[0]}" in rerun.stdout + rerun.stderr
    assert temporaries(repo) == []
    resumed = outputs(repo, "ispy32")
    assert json.loads(resumed["reports/data/ispy32.json"])["n_test_predicates"] == 48 and len(resumed) > 20
    # An uninterrupted run's outputs are the committed ones (make repro's): the same
    # hashes of every file in dvc.lock, the same bytes of the data report.
    lock = yaml.safe_load((repo / INGEST_LOCK).read_text())["stages"]["ingest@ispy32"]["outs"]
    committed = yaml.safe_load((ROOT / INGEST_LOCK).read_text())["stages"]["ingest@ispy32"]["outs"]
    assert lock == committed
    for name in ("reports/data/ispy32.json", "reports/data/ispy32.md"):
        assert resumed[name] == (ROOT / name).read_bytes(), name


def experiment_metrics(repo: Path, env: dict[str, str], name: str, metrics: str) -> dict:
    """The metrics file ``metrics`` of the experiment ``name`` as `dvc exp show` reports it."""
    shown = json.loads(run(["dvc", "exp", "show", "--json"], repo, env).stdout)
    found = [
        rev["data"]["metrics"][metrics]["data"]
        for baseline in shown
        for exp in baseline.get("experiments") or []
        if exp.get("name") == name
        for rev in exp["revs"]
    ]
    assert len(found) == 1, json.dumps(shown)[:2000]
    return found[0]


@pytest.mark.slow
def test_queued_and_temporary_experiments_run_their_own_code(tmp_path):
    """The editable install points the virtualenv at one checkout's src/ (here
    PYTHONPATH does that, to the copy's own or another tree): a queued experiment runs
    the code it was queued with although the workspace is edited before the queue runs,
    and a --temp experiment runs its copy's code, not the tree the install points at."""
    robot = make_robot(tmp_path / "robot")
    repo = working_copy(tmp_path / "repo")
    custom = ["-S", "dataset=custom", "-S", f"dataset.custom.path={robot}"]
    data_report = "reports/data/custom.json"
    installed = tmp_path / "installed"
    shutil.copytree(repo / "src", installed / "src")
    (installed / REPORT).write_text((installed / REPORT).read_text().replace(UNEDITED, EDITED))
    assert (installed / REPORT).read_text() != (repo / REPORT).read_text()

    elsewhere = environment(GUIDED_EXPLORATION_TRACKING="0", PYTHONPATH=str(installed / "src"))
    run(["dvc", "exp", "run", "--temp", stage_address("ingest", "custom"), *custom, "-n", "temporary"], repo, elsewhere)
    assert experiment_metrics(repo, elsewhere, "temporary", data_report)["n_objects"] == 10

    workspace = environment(GUIDED_EXPLORATION_TRACKING="0", PYTHONPATH=str(repo / "src"))
    run(["dvc", "exp", "run", "--queue", stage_address("ingest", "custom"), *custom, "-n", "queued"], repo, workspace)
    (repo / REPORT).write_text((repo / REPORT).read_text().replace(UNEDITED, EDITED))
    run(["dvc", "exp", "run", "--run-all"], repo, workspace)
    assert experiment_metrics(repo, workspace, "queued", data_report)["n_objects"] == 10
    # What the environment alone imports is the edited workspace (as the editable install would).
    imported = run(
        [sys.executable, "-c", "from guided_exploration.results import data_report as report; print(report.__file__)"],
        tmp_path,
        workspace,
    )
    assert Path(imported.stdout.strip()) == repo / REPORT and EDITED in (repo / REPORT).read_text()
