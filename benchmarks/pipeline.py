"""make bench (second part): where the whole pipeline's time goes, per stage and per stage
kind, from one reproduction of every stage in a fresh clone.

The checkout under test (``--repo``, default: this repository's committed HEAD) is cloned
into a temporary folder, installed nothing (it runs on this virtualenv: every stage
imports the library of the tree it runs in, stages/_common.py), and reproduced one stage
at a time in the DVC graph's order with ``dvc repro --single-item --force <stage>``, so
that each stage's wall-clock seconds and the CPU seconds of its process tree (the stage,
its workers, DVC itself; os.wait4 of the child) are its own. A no-op ``dvc repro
--single-item`` of an up-to-date stage is timed as well (``dvc_overhead_seconds``): the
share of a stage's wall time that one ``dvc repro`` of everything pays once rather than
per stage.

Adds the ``pipeline`` section to reports/bench.json (the rest of the file, written by
benchmarks/exp2.py, is kept) and prints the table by stage kind. ``--beside <clone of an
earlier commit> --beside-bin <its virtualenv's bin>`` measures that commit too, in turn with
HEAD stage by stage (whichever has run the smaller share of its stages goes next), and
writes it as ``baseline``: the machine's speed drifts by half within minutes here, and run
one after the other the two would not meet the same drift. (``--section baseline --repo
<clone>`` measures an earlier commit alone.)"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

from measure import bin_first, fresh_clone, machine, timed

ROOT = Path(__file__).resolve().parents[1]


def stage_order(repo: Path) -> tuple[list[tuple[str, str]], str]:
    """Every stage's name (``name`` or ``name@key``) and address (how ``dvc repro`` names
    it: ``pipelines/<kind>/dvc.yaml:<name>`` outside dvc.yaml), each after the stages it
    depends on, and the address of the last of them that DVC can skip (not
    ``always_changed``, as track is): the stage whose no-op ``dvc repro --single-item``
    times DVC's own start."""
    import networkx as nx
    from dvc.repo import Repo

    with contextlib.chdir(repo), Repo(".") as dvc:  # addresses are relative to the working directory
        graph = dvc.index.graph  # an edge runs from a stage to the stages it depends on
        order = list(reversed(list(nx.topological_sort(graph))))
        skippable = [stage.addressing for stage in order if not stage.always_changed]
        return [(stage.name, stage.addressing) for stage in order], skippable[-1]


def kind_of(name: str) -> str:
    return name.split("@", 1)[0]


class Side:
    """One checkout under test: its fresh clone (``work/<label>``), its stages in order,
    the PATH its commands run with (``bin_dir`` first: the virtualenv of that checkout, or
    this one's), and the rows measured so far."""

    def __init__(self, label: str, repo: Path, work: Path, overrides: list[str], bin_dir: Path | None):
        self.label, self.overrides, self.clone = label, overrides, work / label
        self.log_path = work / f"{label}.log"
        self.env = {**os.environ, "PATH": bin_first(bin_dir)}
        self.commit = fresh_clone(repo, self.clone)
        if overrides:  # composed as `dvc exp run -S` composes them (conf/ -> params.yaml)
            compose = [sys.executable, "-m", "guided_exploration.config.params", *overrides]
            subprocess.run(compose, cwd=self.clone, check=True, capture_output=True, env=self.env)
        self.stages, self.skippable = stage_order(self.clone)
        self.rows: list[dict] = []
        self.load = {"start": round(os.getloadavg()[0], 2)}

    @property
    def done(self) -> float:
        return len(self.rows) / len(self.stages)

    def step(self, log) -> None:
        """Force the next stage; its wall and CPU seconds."""
        name, address = self.stages[len(self.rows)]
        wall, cpu, status = timed(["dvc", "repro", "--single-item", "--force", address], self.clone, log, self.env)
        self.rows.append({"stage": name, "kind": kind_of(name), "wall_seconds": wall, "cpu_seconds": cpu})
        print(f"{self.label:9s} {name:40s} {wall:8.1f} s wall {cpu:8.1f} s CPU", flush=True)
        if status != 0:
            raise SystemExit(f"error: `dvc repro --single-item {address}` exited {status}; see {self.log_path}")

    def result(self, total: float, log, measured: str) -> dict:
        noop_command = ["dvc", "repro", "--single-item", self.skippable]
        noop = [timed(noop_command, self.clone, log, self.env)[0] for _ in range(3)]
        self.load["end"] = round(os.getloadavg()[0], 2)
        status = ["git", "status", "--porcelain"]
        changed = subprocess.run(status, cwd=self.clone, capture_output=True, text=True).stdout
        kinds: dict[str, dict] = defaultdict(lambda: {"stages": 0, "wall_seconds": 0.0, "cpu_seconds": 0.0})
        for row in self.rows:
            entry = kinds[row["kind"]]
            entry["stages"] += 1
            entry["wall_seconds"] += row["wall_seconds"]
            entry["cpu_seconds"] += row["cpu_seconds"]
        ordered = dict(sorted(kinds.items(), key=lambda item: -item[1]["wall_seconds"]))
        return {
            "commit": self.commit,
            "measured": measured,
            "overrides": self.overrides,
            "total_wall_seconds": round(total, 1),
            "total_cpu_seconds": round(sum(r["cpu_seconds"] for r in self.rows), 1),
            "dvc_overhead_seconds": round(min(noop), 2),
            "dvc_overhead_stage": self.skippable,
            "git_status_clean": not changed.strip(),
            "git_status": changed.splitlines(),
            "load_average_1min": self.load,
            "by_kind": {
                kind: {key: round(value, 1) if isinstance(value, float) else value for key, value in entry.items()}
                for kind, entry in ordered.items()
            },
            "by_stage": [
                {**row, "wall_seconds": round(row["wall_seconds"], 1), "cpu_seconds": round(row["cpu_seconds"], 1)}
                for row in self.rows
            ],
        }


MEASURED = "dvc repro --single-item --force of every stage in the DVC graph's order, in a fresh clone"
INTERLEAVED = (
    MEASURED + ", one stage at a time in turn with the other checkout's (the one whose share of its stages run is"
    " the smaller goes next), so that the machine's drift falls on both alike"
)


def run(sides: list[Side]) -> list[dict]:
    """Every side's stages, forced one at a time; with two sides, in turn."""
    logs = [open(side.log_path, "w") for side in sides]
    totals = [0.0] * len(sides)
    try:
        while any(side.done < 1 for side in sides):
            i = min((i for i, side in enumerate(sides) if side.done < 1), key=lambda i: sides[i].done)
            start = time.perf_counter()
            sides[i].step(logs[i])
            totals[i] += time.perf_counter() - start
        measured = INTERLEAVED if len(sides) > 1 else MEASURED
        return [side.result(total, log, measured) for side, total, log in zip(sides, totals, logs, strict=True)]
    finally:
        for log in logs:
            log.close()


def table(pipeline: dict) -> str:
    lines = ["| stage kind | stages | wall s | CPU s |", "|---|---|---|---|"]
    for kind, entry in pipeline["by_kind"].items():
        lines.append(f"| {kind} | {entry['stages']} | {entry['wall_seconds']:.1f} | {entry['cpu_seconds']:.1f} |")
    lines.append(
        f"| **all** | {sum(e['stages'] for e in pipeline['by_kind'].values())} | "
        f"{pipeline['total_wall_seconds']:.1f} | {pipeline['total_cpu_seconds']:.1f} |"
    )
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repo", default=str(ROOT), help="the git repository (or clone) to measure at its HEAD")
    parser.add_argument("--out", default=str(ROOT / "reports" / "bench.json"))
    parser.add_argument(
        "-S", "--set", action="append", default=[], metavar="OVERRIDE", help="a config override, as dvc exp run -S"
    )
    parser.add_argument("--keep", action="store_true", help="keep the reproduced clones (their path is printed)")
    parser.add_argument(
        "--section",
        default="pipeline",
        help="the section of --out to write (baseline: an earlier commit, measured beside HEAD on the same machine)",
    )
    parser.add_argument(
        "--beside",
        metavar="REPO",
        help="an earlier checkout, its stages forced in turn with --repo's (written as --beside-section)",
    )
    parser.add_argument("--beside-bin", metavar="DIR", help="the bin folder of --beside's virtualenv (first on PATH)")
    parser.add_argument("--beside-section", default="baseline")
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="bench-pipeline-"))
    try:
        sides = [Side("measured", Path(args.repo).resolve(), work, args.set, None)]
        sections = [args.section]
        if args.beside:
            bin_dir = Path(args.beside_bin).resolve() if args.beside_bin else None
            sides.append(Side("beside", Path(args.beside).resolve(), work, args.set, bin_dir))
            sections.append(args.beside_section)
        results = {section: {"machine": machine(), **r} for section, r in zip(sections, run(sides), strict=True)}
    finally:
        if args.keep:
            print(f"kept: {work}")
        else:
            shutil.rmtree(work, ignore_errors=True)
    out = Path(args.out)
    report = json.loads(out.read_text()) if out.is_file() else {}
    report.update(results)
    out.write_text(json.dumps(report, indent=2) + "\n")
    for section, pipeline in results.items():
        print(f"\n{section} ({pipeline['commit'][:7]})")
        print(table(pipeline))
        if not pipeline["git_status_clean"]:
            print("warning: git status is not clean after the reproduction:\n" + "\n".join(pipeline["git_status"]))
    print(f"\nwritten: {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
