"""The fit sets' edges in DVC (stage fits@<name>, docs/speed.md, "Shared classifier fits"),
by real `dvc status` in a copy of the repository whose stages were committed on stand-in
data: a fidelity, budget or protocol classifier change reruns no fit stage; a fit set's
classifier change reruns that fit set, and a new fit table reruns exactly its readers.
params.yaml is composed as `dvc exp run -S <override>` composes it."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from guided_exploration.common.records import stage_address
from guided_exploration.config import stage_deps
from guided_exploration.config.params import compose
from tests.helpers import copy_repository, run

pytestmark = pytest.mark.slow

KINDS_KEYS = [
    (stage, protocol)
    for protocol in ("exp2", "exp2_authors", "exp2_balanced", "exp2_authors_balanced")
    for stage in ("contexts", "evaluate")
] + [("fits", "ispy32_linear"), ("fits", "ispy32_linear_balanced"), ("classifiers", "exp2")]
STAGES = [f"{kind}@{key}" for kind, key in KINDS_KEYS]
ADDRESSES = [stage_address(kind, key) for kind, key in KINDS_KEYS]  # where `dvc` finds them


@pytest.fixture(scope="module")
def repo(tmp_path_factory) -> Path:
    """The committed tree with stand-in files for every data dep and output of STAGES,
    those stages committed to their dvc.lock files (`dvc commit`) as if they had run. The
    locks hold STAGES alone: the other stages' entries decide nothing here, and DVC rewrites
    the whole lock for each stage it commits."""
    from dvc.repo import Repo

    dest = copy_repository(tmp_path_factory.mktemp("fits") / "repo", [])
    kept = set()
    for path in stage_deps.lock_files(dest):
        lock = yaml.safe_load(path.read_text())
        lock["stages"] = {name: entry for name, entry in lock["stages"].items() if name in STAGES}
        kept |= set(lock["stages"])
        path.write_text(yaml.safe_dump(lock, sort_keys=False))
    assert sorted(kept) == sorted(STAGES)
    with Repo(str(dest)) as dvc:
        for stage in [s for address in ADDRESSES for s in dvc.stage.collect(address)]:
            for entry in [*stage.deps, *stage.outs]:
                path = dest / entry.def_path
                if path.exists() or path.name == "params.yaml":
                    continue
                if path.suffix:
                    path.parent.mkdir(parents=True, exist_ok=True)
                    path.write_text("stand-in\n")
                else:
                    path.mkdir(parents=True, exist_ok=True)
                    (path / "stand-in").write_text(f"{path.name}\n")
    run(["dvc", "commit", "-f", "-q", *ADDRESSES], dest)
    return dest


def stale(repo: Path, overrides: list[str]) -> set[str]:
    """The stages of STAGES `dvc status` reports changed after composing ``overrides``."""
    compose(repo, overrides)
    status = json.loads(run(["dvc", "status", "--json", *ADDRESSES], repo).stdout or "{}")
    return {address.rsplit(":", 1)[-1] for address in status}


def test_a_fidelity_or_protocol_classifier_change_reruns_no_fit(repo):
    assert stale(repo, []) == set()
    assert stale(repo, ["protocol.exp2.fidelity=authors"]) == {"contexts@exp2", "evaluate@exp2"}
    # Its own classifier: exp2 reruns and fits its own (it reads no fit set of another classifier).
    assert stale(repo, ["protocol.exp2.classifier.C=2"]) == {"contexts@exp2", "evaluate@exp2"}


def test_a_fit_set_change_reruns_it_and_its_readers_only(repo):
    assert stale(repo, ["fits.ispy32_linear.classifier.C=2"]) == {"fits@ispy32_linear"}
    # The fit set rerun (its table rewritten and committed, as its stage would): its readers, not the balanced ones.
    table = repo / "data" / "processed" / "fits" / "ispy32_linear" / "stand-in"
    table.write_text("refit\n")
    run(["dvc", "commit", "-f", "-q", stage_address("fits", "ispy32_linear")], repo)
    assert stale(repo, ["fits.ispy32_linear.classifier.C=2"]) == {
        "contexts@exp2",
        "evaluate@exp2",
        "contexts@exp2_authors",
        "evaluate@exp2_authors",
        "classifiers@exp2",
    }
