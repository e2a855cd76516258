"""Each DVC stage depends on the code it runs, and on nothing more: the package modules
its script imports, followed transitively (a package's ``__init__`` runs whenever one of its
modules is imported), and the script's local helpers (stages/_common.py). A package whose
every module is run is listed as its folder, the others module by module.

``python -m guided_exploration.config.stage_deps`` writes those lists into the pipeline's
dvc.yaml files (dvc.yaml and pipelines/<kind>/dvc.yaml: each stage's code deps, in place of
the ones there; the data deps are left as they are); ``--check`` only says whether they are
current (tests/test_stage_deps.py asserts they are)."""

from __future__ import annotations

import argparse
import ast
import sys
from pathlib import Path

from guided_exploration.common import yamlfile

PACKAGE_NAME = "guided_exploration"
CODE_PREFIXES = ("stages/", "src/")


def module_file(package: Path, name: str) -> Path | None:
    """The file of module ``name`` (``guided_exploration.x.y``) under ``package``, or None."""
    if name != PACKAGE_NAME and not name.startswith(PACKAGE_NAME + "."):
        return None
    base = package.joinpath(*name.split(".")[1:])
    if base.with_suffix(".py").is_file():
        return base.with_suffix(".py")
    if (base / "__init__.py").is_file():
        return base / "__init__.py"
    return None


def imports(package: Path, path: Path) -> set[str]:
    """Absolute names of the package modules ``path`` imports anywhere in it (relative
    imports resolved; ``from a import b`` counts ``a`` and, when it is a module, ``a.b``)."""
    tree = ast.parse(path.read_text())
    parts = [PACKAGE_NAME, *path.relative_to(package).parent.parts] if path.is_relative_to(package) else []
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                module = ".".join(parts[: len(parts) - node.level + 1] + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            names.add(module)
            names.update(f"{module}.{a.name}" for a in node.names)
    return {n for n in names if module_file(package, n) is not None}


def code_of(script: Path, package: Path) -> set[Path]:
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
        for name in imports(package, path):
            parents = [module_file(package, ".".join(name.split(".")[:i])) for i in range(1, name.count(".") + 1)]
            todo.extend(p for p in [module_file(package, name), *parents] if p is not None and p not in seen)
    return seen


def collapsed(files: set[Path], root: Path, package: Path) -> list[str]:
    """``files`` as dvc.yaml deps: a folder of the package when every module under it is
    among them (the largest such folder), else the files; sorted, scripts first."""
    out = set()
    for f in files:
        folder = None
        if f.is_relative_to(package):
            for parent in [p for p in f.parents if p.is_relative_to(package)][::-1]:
                if all(m in files for m in parent.rglob("*.py")):
                    folder = parent
                    break
        out.add(str((folder or f).relative_to(root)))
    return sorted(out, key=lambda d: (not d.startswith("stages/"), d))


def pipeline_files(root: Path) -> list[Path]:
    """The pipeline's dvc.yaml files: the project's own (its single stages) and one per
    stage kind that runs as many (pipelines/<kind>/dvc.yaml, common.records.stage_address)."""
    return [root / "dvc.yaml", *sorted((root / "pipelines").glob("*/dvc.yaml"))]


def lock_files(root: Path) -> list[Path]:
    """The dvc.lock beside each of :func:`pipeline_files` that has one (a kind no run has
    reproduced yet has none)."""
    return [lock for path in pipeline_files(root) if (lock := path.with_suffix(".lock")).is_file()]


def expected(root: Path, dvc_file: Path) -> dict[str, list[str]]:
    """Per stage of ``dvc_file`` (one of :func:`pipeline_files`), its code deps; the stages'
    paths are the project's (the files under pipelines/ run in its folder)."""
    package = root / "src" / PACKAGE_NAME
    stages = yamlfile.read(dvc_file)["stages"]
    out = {}
    for name, stage in stages.items():
        cmd = stage.get("do", stage)["cmd"]
        out[name] = collapsed(code_of(root / cmd.split()[1], package), root, package)
    return out


def rewrite(text: str, deps: dict[str, list[str]]) -> str:
    """dvc.yaml ``text`` with each stage's code deps replaced by ``deps`` (first in its
    list); comments and every other line kept."""
    lines, out, stage, i = text.splitlines(keepends=True), [], None, 0
    while i < len(lines):
        line = lines[i]
        stripped = line.strip()
        if (
            line.startswith("  ")
            and not line.startswith("   ")
            and stripped.endswith(":")
            and not stripped.startswith("#")
        ):
            stage = stripped[:-1]
        out.append(line)
        if stripped == "deps:" and stage in deps:
            indent = line[: len(line) - len(line.lstrip())] + "  "
            i += 1
            rest = []
            while i < len(lines) and lines[i].startswith(indent + "- "):
                if not lines[i].strip()[2:].startswith(CODE_PREFIXES):
                    rest.append(lines[i])
                i += 1
            out += [f"{indent}- {d}\n" for d in deps[stage]] + rest
            continue
        i += 1
    return "".join(out)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--check", action="store_true", help="exit 1 when a dvc.yaml file's code deps are not current")
    parser.add_argument("--root", type=Path, default=Path("."))
    args = parser.parse_args(argv)
    root = args.root.resolve()
    stale = {}
    for path in pipeline_files(root):
        text = path.read_text()
        new = rewrite(text, expected(root, path))
        if new != text:
            stale[path] = new
    if not stale:
        print("every stage's code deps are current")
        return 0
    names = ", ".join(str(p.relative_to(root)) for p in stale)
    if args.check:
        print(f"{names}: code deps not current; run `python -m guided_exploration.config.stage_deps`", file=sys.stderr)
        return 1
    for path, new in stale.items():
        path.write_text(new)
    print(f"{names}: code deps rewritten from the imports")
    return 0


if __name__ == "__main__":
    sys.exit(main())
