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
benchmarks/exp2.py, is kept; ``--section baseline --repo <clone of an earlier commit>``
writes an earlier commit's run, measured beside HEAD's on the same machine, under its own
name) and prints the table by stage kind."""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

from measure import machine

ROOT = Path(__file__).resolve().parents[1]


def stage_order(repo: Path) -> tuple[list[str], str]:
    """Every stage's address (``name`` or ``name@key``), each after the stages it depends
    on, and the last of them that DVC can skip (not ``always_changed``, as track is): the
    stage whose no-op ``dvc repro --single-item`` times DVC's own start."""
    import networkx as nx
    from dvc.repo import Repo

    with Repo(str(repo)) as dvc:
        graph = dvc.index.graph  # an edge runs from a stage to the stages it depends on
        order = list(reversed(list(nx.topological_sort(graph))))
        skippable = [stage.name for stage in order if not stage.always_changed]
        return [stage.name for stage in order], skippable[-1]


def timed(command: list[str], cwd: Path, log) -> tuple[float, float, int]:
    """Wall seconds, CPU seconds (user + system of the process and the children it reaped)
    and the exit status of ``command``."""
    start = time.perf_counter()
    process = subprocess.Popen(command, cwd=cwd, stdout=log, stderr=subprocess.STDOUT)
    _, status, usage = os.wait4(process.pid, 0)
    process.returncode = os.waitstatus_to_exitcode(status)
    return time.perf_counter() - start, usage.ru_utime + usage.ru_stime, process.returncode


def kind_of(address: str) -> str:
    return address.split("@", 1)[0]


def run(repo: Path, work: Path, log_path: Path, overrides: list[str]) -> dict:
    clone = work / "clone"
    subprocess.run(["git", "clone", "-q", str(repo), str(clone)], check=True)
    if overrides:  # composed as `dvc exp run -S` composes them (conf/ -> params.yaml)
        compose = [sys.executable, "-m", "guided_exploration.config.params", *overrides]
        subprocess.run(compose, cwd=clone, check=True, capture_output=True)
    commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=clone, capture_output=True, text=True).stdout.strip()
    stages, skippable = stage_order(clone)
    rows = []
    total_start = time.perf_counter()
    load = {"start": round(os.getloadavg()[0], 2)}
    with open(log_path, "w") as log:
        for address in stages:
            wall, cpu, status = timed(["dvc", "repro", "--single-item", "--force", address], clone, log)
            rows.append({"stage": address, "kind": kind_of(address), "wall_seconds": wall, "cpu_seconds": cpu})
            print(f"{address:40s} {wall:8.1f} s wall {cpu:8.1f} s CPU", flush=True)
            if status != 0:
                raise SystemExit(f"error: `dvc repro --single-item {address}` exited {status}; see {log_path}")
        total = time.perf_counter() - total_start
        noop = [timed(["dvc", "repro", "--single-item", skippable], clone, log)[0] for _ in range(3)]
    load["end"] = round(os.getloadavg()[0], 2)
    changed = subprocess.run(["git", "status", "--porcelain"], cwd=clone, capture_output=True, text=True).stdout
    kinds: dict[str, dict] = defaultdict(lambda: {"stages": 0, "wall_seconds": 0.0, "cpu_seconds": 0.0})
    for row in rows:
        entry = kinds[row["kind"]]
        entry["stages"] += 1
        entry["wall_seconds"] += row["wall_seconds"]
        entry["cpu_seconds"] += row["cpu_seconds"]
    ordered = dict(sorted(kinds.items(), key=lambda item: -item[1]["wall_seconds"]))
    return {
        "commit": commit,
        "measured": "dvc repro --single-item --force of every stage in the DVC graph's order, in a fresh clone",
        "overrides": overrides,
        "total_wall_seconds": round(total, 1),
        "total_cpu_seconds": round(sum(r["cpu_seconds"] for r in rows), 1),
        "dvc_overhead_seconds": round(min(noop), 2),
        "dvc_overhead_stage": skippable,
        "git_status_clean": not changed.strip(),
        "git_status": changed.splitlines(),
        "load_average_1min": load,
        "by_kind": {
            kind: {key: round(value, 1) if isinstance(value, float) else value for key, value in entry.items()}
            for kind, entry in ordered.items()
        },
        "by_stage": [
            {**row, "wall_seconds": round(row["wall_seconds"], 1), "cpu_seconds": round(row["cpu_seconds"], 1)}
            for row in rows
        ],
    }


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
    parser.add_argument("--keep", action="store_true", help="keep the reproduced clone (its path is printed)")
    parser.add_argument(
        "--section",
        default="pipeline",
        help="the section of --out to write (baseline: an earlier commit, measured beside HEAD on the same machine)",
    )
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="bench-pipeline-"))
    try:
        pipeline = {"machine": machine(), **run(Path(args.repo).resolve(), work, work / "dvc.log", args.set)}
    finally:
        if args.keep:
            print(f"kept: {work}")
        else:
            shutil.rmtree(work, ignore_errors=True)
    out = Path(args.out)
    report = json.loads(out.read_text()) if out.is_file() else {}
    report[args.section] = pipeline
    out.write_text(json.dumps(report, indent=2) + "\n")
    print()
    print(table(pipeline))
    print(f"\nwritten: {out}")
    if not pipeline["git_status_clean"]:
        print("warning: git status is not clean after the reproduction:\n" + "\n".join(pipeline["git_status"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
