"""Caching that cannot go stale: every DVC stage depends on all the code it runs.

The modules a stage runs are found from the imports of its script, followed through
the package (``guided_exploration``) transitively; each must be a dependency of the
stage in dvc.yaml, as a file or through a folder that holds it. dvc.lock holds no
stage that dvc.yaml lacks."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "guided_exploration"


def _module_file(name: str) -> Path | None:
    if name != "guided_exploration" and not name.startswith("guided_exploration."):
        return None
    parts = name.split(".")[1:]
    base = PACKAGE.joinpath(*parts)
    if base.with_suffix(".py").is_file():
        return base.with_suffix(".py")
    if (base / "__init__.py").is_file():
        return base / "__init__.py"
    return None


def _imports(path: Path) -> set[str]:
    """Absolute names of the package modules ``path`` imports (relative ones resolved)."""
    tree = ast.parse(path.read_text())
    if path.is_relative_to(PACKAGE):
        package = ["guided_exploration", *path.relative_to(PACKAGE).parent.parts]
    else:
        package = []
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            names.add(module)
            names.update(f"{module}.{a.name}" for a in node.names)
    return {n for n in names if _module_file(n) is not None}


def code_of(script: Path) -> set[Path]:
    """Every file of the package a stage script runs, and the script's local helpers."""
    seen: set[Path] = set()
    todo = [script]
    local = {p.stem: p for p in script.parent.glob("*.py")}
    for node in ast.walk(ast.parse(script.read_text())):
        if isinstance(node, ast.ImportFrom) and not node.level and node.module in local:
            todo.append(local[node.module])
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        for name in _imports(path):
            file = _module_file(name)
            # A package's __init__ runs when any of its modules is imported.
            parents = [_module_file(".".join(name.split(".")[:i])) for i in range(1, name.count(".") + 1)]
            todo.extend(p for p in [file, *parents] if p is not None and p not in seen)
    return seen


def _stages() -> list[tuple[str, dict]]:
    stages = yaml.safe_load((ROOT / "dvc.yaml").read_text())["stages"]
    return [(name, stage.get("do", stage)) for name, stage in stages.items()]


@pytest.mark.parametrize("name,stage", _stages(), ids=[n for n, _ in _stages()])
def test_every_stage_depends_on_all_the_code_it_runs(name, stage):
    script = ROOT / stage["cmd"].split()[1]
    deps = [ROOT / d for d in stage.get("deps", []) if "${" not in d]
    missing = sorted(
        str(f.relative_to(ROOT)) for f in code_of(script)
        if not any(f == d or (d.is_dir() and f.is_relative_to(d)) for d in deps)
    )
    assert not missing, f"stage {name} runs {missing} but dvc.yaml does not list them as deps"


def test_the_lock_holds_only_stages_of_dvc_yaml():
    params = yaml.safe_load((ROOT / "params.yaml").read_text())
    expected = set()
    for name, stage in yaml.safe_load((ROOT / "dvc.yaml").read_text())["stages"].items():
        if "foreach" in stage:
            section = stage["foreach"].strip("${} ")
            expected.update(f"{name}@{key}" for key in params[section])
        else:
            expected.add(name)
    locked = set(yaml.safe_load((ROOT / "dvc.lock").read_text())["stages"])
    assert locked <= expected, f"dvc.lock holds stages dvc.yaml lacks: {sorted(locked - expected)}"
