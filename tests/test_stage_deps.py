"""Caching that cannot go stale, and edits that rerun only what they can change: every DVC
stage depends on all the code it runs and on no other (config.stage_deps generates the
lists from the imports; dvc.yaml must be current), imports point one way along the
pipeline, each dvc.lock holds no stage that its dvc.yaml lacks, and the pipeline's files
are laid out as common.records.stage_address names their stages."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from guided_exploration.common.records import SINGLE_STAGES, stage_address
from guided_exploration.config import stage_deps
from tests.helpers import copy_repository, run

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "guided_exploration"


def code_of(script: Path) -> set[Path]:
    return stage_deps.code_of(script, PACKAGE)


def _files() -> dict[Path, dict]:
    return {path: yaml.safe_load(path.read_text()) for path in stage_deps.pipeline_files(ROOT)}


def _stages() -> list[tuple[str, dict]]:
    return [
        (name, stage.get("do", stage)) for pipeline in _files().values() for name, stage in pipeline["stages"].items()
    ]


def test_one_file_per_stage_kind_and_the_single_stages_in_dvc_yaml():
    """dvc.yaml holds the single stages; pipelines/<kind>/dvc.yaml the one foreach stage
    <kind>, run in the project's folder with its params.yaml, so that stage_address (the
    errors' `dvc repro ...` advice) names every stage where DVC finds it."""
    files = _files()
    assert tuple(files[ROOT / "dvc.yaml"]["stages"]) == SINGLE_STAGES
    assert len(files) > 10
    for path, pipeline in files.items():
        if path == ROOT / "dvc.yaml":
            assert not any("foreach" in s for s in pipeline["stages"].values())
            continue
        kind = path.parent.name
        assert list(pipeline["stages"]) == [kind], path
        stage = pipeline["stages"][kind]
        assert "foreach" in stage and stage["do"]["wdir"] == "../..", path
        assert pipeline["vars"] == ["../../params.yaml"], path
        assert stage_address(kind, "x") == f"{path.relative_to(ROOT)}:{kind}@x"
        assert stage_address(kind) == str(path.relative_to(ROOT))


@pytest.mark.parametrize("name,stage", _stages(), ids=[n for n, _ in _stages()])
def test_every_stage_depends_on_all_the_code_it_runs(name, stage):
    script = ROOT / stage["cmd"].split()[1]
    deps = [ROOT / d for d in stage.get("deps", []) if "${" not in d]
    missing = sorted(
        str(f.relative_to(ROOT))
        for f in code_of(script)
        if not any(f == d or (d.is_dir() and f.is_relative_to(d)) for d in deps)
    )
    assert not missing, f"stage {name} runs {missing} but dvc.yaml does not list them as deps"


def test_each_lock_holds_only_stages_of_its_dvc_yaml():
    params = yaml.safe_load((ROOT / "params.yaml").read_text())
    for path, pipeline in _files().items():
        expected = set()
        for name, stage in pipeline["stages"].items():
            if "foreach" in stage:
                section = stage["foreach"].strip("${} ")
                expected.update(f"{name}@{key}" for key in params[section])
            else:
                expected.add(name)
        lock = path.with_suffix(".lock")
        locked = set(yaml.safe_load(lock.read_text())["stages"]) if lock in stage_deps.lock_files(ROOT) else set()
        assert locked <= expected, f"{lock} holds stages its dvc.yaml lacks: {sorted(locked - expected)}"


@pytest.mark.parametrize("path", stage_deps.pipeline_files(ROOT), ids=lambda p: str(p.relative_to(ROOT)))
def test_dvc_yaml_lists_exactly_the_code_each_stage_imports(path):
    assert stage_deps.rewrite(path.read_text(), stage_deps.expected(ROOT, path)) == path.read_text(), (
        f"{path}: code deps are not the stages' imports: run `python -m guided_exploration.config.stage_deps`"
    )


def _runs(stage: str) -> set[str]:
    stage = dict(_stages())[stage]
    return {str(f.relative_to(PACKAGE)) for f in code_of(ROOT / stage["cmd"].split()[1]) if f.is_relative_to(PACKAGE)}


def test_an_edit_to_the_figures_reruns_only_the_reporting_stages():
    reruns = {name for name, _ in _stages() if "results/figures.py" in _runs(name)}
    assert reruns and reruns <= {"report", "claims", "track"}, reruns


def test_an_edit_to_the_policy_sampler_reruns_neither_contexts_nor_surrogate():
    reruns = {name for name, _ in _stages() if "method/policies.py" in _runs(name)}
    assert "policies" in reruns and not reruns & {"contexts", "surrogate", "ingest", "embed", "check"}, reruns


# The pipeline's steps in order: a package imports only from its own step and earlier ones.
LAYERS = ["common", "sources.py", "embedding", "datasets", "synthetic", "method", "results", "beyond", "protocols"]
LAYERS += ["tracking", "config", "advice.py", "cli.py"]


def test_imports_point_one_way_along_the_pipeline():
    backwards = []
    for path in PACKAGE.rglob("*.py"):
        top = path.relative_to(PACKAGE).parts[0]
        if top == "__init__.py":
            continue
        for name in stage_deps.imports(PACKAGE, path):
            parts = name.split(".")
            target = parts[1] if len(parts) > 1 else None
            target = f"{target}.py" if target in ("cli", "advice", "sources") else target
            if target in LAYERS and LAYERS.index(target) > LAYERS.index(top):
                backwards.append(f"{path.relative_to(PACKAGE)} imports {name}")
    assert not backwards, backwards


def test_no_module_over_400_lines_and_few_entries_at_the_top():
    long = {
        str(p.relative_to(PACKAGE)): n for p in PACKAGE.rglob("*.py") if (n := len(p.read_text().splitlines())) > 400
    }
    assert not long, long
    entries = [p.name for p in PACKAGE.iterdir() if p.name != "__pycache__"]
    assert len(entries) <= 15, entries


# Moved from test_pipeline.py: the same deps through real `dvc status` runs in a copy of the
# repository, beside the static checks above.
@pytest.mark.slow
def test_editing_library_code_marks_the_stages_that_run_it(tmp_path):
    """Caching that cannot go stale and edits that rerun only what they can change: the
    committed dvc.lock matches the committed code (commit the lock `make repro` wrote), and
    an edit to a library module makes `dvc status` report exactly the stages that run it."""
    dest = copy_repository(tmp_path / "repo", [])

    def changed_deps() -> set[str]:
        status = json.loads(run(["dvc", "status", "--json"], dest).stdout or "{}")
        return {
            stage.rsplit(":", 1)[-1]  # pipelines/<kind>/dvc.yaml:<kind>@<key>
            for stage, entries in status.items()
            if any(
                "changed deps" in e and any(path.startswith("src/guided_exploration") for path in e["changed deps"])
                for e in entries
                if isinstance(e, dict)
            )
        }

    assert changed_deps() == set()
    # An edit to the policy sampler: the policies stages (and the controls, which sample
    # policies too), and neither contexts nor surrogate.
    sampler = dest / "src" / "guided_exploration" / "method" / "policies.py"
    original = sampler.read_text()
    sampler.write_text(original + "\n# an edit\n")
    stale = changed_deps()
    assert "policies@exp2" in stale and "policies@exp1" in stale, sorted(stale)
    assert all(s.startswith("policies@") or s == "controls" for s in stale), sorted(stale)
    sampler.write_text(original)
    # An edit to the figures: the report stages only.
    figures = dest / "src" / "guided_exploration" / "results" / "figures.py"
    figures.write_text(figures.read_text() + "\n# an edit\n")
    stale = changed_deps()
    assert "report@exp2" in stale and all(s.startswith("report@") or s in ("claims", "track") for s in stale), sorted(
        stale
    )
