"""The method on a robot's own data (the custom layout), through DVC in a temporary copy
of the repository and stage by stage."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from guided_exploration.common.records import stage_address
from guided_exploration.config.params import compose
from tests.helpers import ROOT, make_robot, run, working_copy

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def repo(tmp_path_factory) -> Path:
    """A fresh git repository holding the project's files (as a clean clone would); the
    custom layout needs no mirror and fetches nothing."""
    return working_copy(tmp_path_factory.mktemp("clone") / "repo")


def test_own_data_through_the_whole_method(repo, tmp_path):
    """The README's own-data command on a folder of the user's: the method runs on it alone
    (no fetch, no stage of the paper's datasets), budgets by the paper's rule, every
    estimator its data supports, and `plan` answers on it afterwards. With 3 repetitions
    instead of 20 (no assertion reads how many; `-S profile=quick` would also rerun the
    controls, whose params hold the profile)."""
    root = make_robot(tmp_path / "robot")
    own_data = ["-S", "dataset=custom", "-S", f"dataset.custom.path={root}", "-S", "protocol.custom.repetitions=3"]
    result = run(["dvc", "exp", "run", *own_data], repo)
    ran = [line for line in result.stdout.splitlines() if line.startswith("Running stage")]
    shared = ("Running stage 'check':", "Running stage 'claims':", "Running stage 'track':")
    assert ran and all("@custom" in line or line in shared for line in ran), ran
    assert f"Running stage '{stage_address('report', 'custom')}'" in result.stdout
    metrics = json.loads((repo / "reports" / "custom" / "metrics.json").read_text())
    assert {"uniform", "lex", "random", "oracle"} <= set(metrics) and not {"ba", "ba+lex"} & set(metrics)
    # No budgets configured: each behavior once, twice, three times (1.5 + 4 + 2.5 = 8 s).
    assert all(sorted(cells, key=float) == ["8", "16", "24"] for cells in metrics.values()), {
        m: list(c) for m, c in metrics.items()
    }
    assert all(cell["n_predicates"] == 6 for cells in metrics.values() for cell in cells.values())
    summary = (repo / "reports" / "custom" / "summary.md").read_text()
    assert (
        "Not run: `ba` (custom has no behavior annotations); `ba+lex` (custom has no behavior annotations)." in summary
    )
    assert "results@custom" in result.stdout or "custom: logged (" in result.stdout
    plan = run(
        [str(Path(sys.executable).with_name("guided-exploration")), "plan", "soft", "--dataset", "custom", "--json"],
        repo,
    )
    answer = json.loads(plan.stdout)
    assert (
        answer["dataset"] == "custom"
        and answer["budget"] == 8.0
        and set(answer["sequence"]) <= {"look", "squeeze", "tap"}
    )


def test_small_dataset_skips_the_mantel_test(tmp_path, monkeypatch):
    """3 predicates: too few for Figure 1b's Mantel test, which is skipped and said (in
    contexts.json, the stage's log and the protocol's summary), never fatal."""
    from guided_exploration import protocols

    root = make_robot(tmp_path / "robot", {"red": 0, "hard": 1, "loud": 2})
    work = tmp_path / "work"
    work.mkdir()
    compose(ROOT, ["dataset=custom", f"dataset.custom.path={root}", "profile=quick"], output=work / "params.yaml")
    env = {**os.environ, "PYTHONPATH": str(ROOT / "stages"), "GUIDED_EXPLORATION_TRACKING": "0"}
    for stage in ("ingest", "embed", "contexts"):
        result = subprocess.run(
            [sys.executable, str(ROOT / "stages" / f"{stage}.py"), "custom"],
            cwd=work,
            env=env,
            capture_output=True,
            text=True,
        )
        assert result.returncode == 0 and "Traceback" not in result.stderr, result.stderr
    reason = "a Mantel test needs at least 4 known predicates with a word vector, this dataset has 3"
    assert f"custom: Mantel test of embedding vs sensorimotor distances skipped: {reason}" in result.stdout
    assert json.loads((work / "reports" / "custom" / "contexts.json").read_text())["structure"] == {
        "skipped": reason,
        "n_predicates": 3,
    }
    assert (
        work / "reports" / "custom" / "sensorimotor_mds.png"
    ).stat().st_size > 10_000  # the MDS of 3 points is drawn
    monkeypatch.chdir(work)
    protocol = protocols.load("custom", yaml.safe_load((work / "params.yaml").read_text()))
    assert f"Skipped: the Mantel test of Figure 1b against the embedding ({reason})." in protocol.skipped_markdown()
