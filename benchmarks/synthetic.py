"""make bench-synthetic: the synthetic profile end to end, `dvc exp run -S dataset=synthetic`
in a fresh clone with tracking on, as a new user's first experiment runs it.

Each run clones the checkout under test (``--repo``, default: this repository's committed
HEAD) into a temporary folder, runs the experiment there with no data mirror
(GUIDED_EXPLORATION_DATA unset: the synthetic dataset is made by its own stage) and
tracking on (a new MLflow store in the clone), checks that the store holds runs, and
deletes the clone. It runs on this virtualenv (every stage imports the library of the tree
it runs in, stages/_common.py).

``--beside <a checkout> --beside-rev <an earlier commit of it> --beside-bin <its virtualenv's
bin>`` times that commit too, in turn with the one under test (the pairs alternate which goes first): the
machine's speed drifts by half within minutes here, so the ratio of each pair is what holds
from one day to the next, not either side's seconds alone.

Writes the ``synthetic`` section of reports/bench.json (``synthetic_baseline`` beside it
with ``--beside``; without it an earlier run's is dropped; the rest of the file is kept)
and prints every run, the medians and each pair's ratio."""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sqlite3
import statistics
import sys
import tempfile
from pathlib import Path

from measure import bin_first, fresh_clone, machine, timed

ROOT = Path(__file__).resolve().parents[1]
COMMAND = ["dvc", "exp", "run", "-S", "dataset=synthetic"]
MEASURED = (
    "`dvc exp run -S dataset=synthetic` in a fresh clone (no data mirror, tracking on: a new MLflow store), "
    "wall and CPU seconds of its process tree"
)
INTERLEAVED = MEASURED + ", each run in turn with the other checkout's (the pairs alternate which goes first)"


class Side:
    """One checkout under test: the repository its clones come from (at ``rev``, else its
    HEAD), the PATH its runs use (``bin_dir`` first) and the runs measured so far."""

    def __init__(self, label: str, repo: Path, rev: str | None, bin_dir: Path | None):
        self.label, self.repo, self.rev = label, repo, rev
        dropped = ("GUIDED_EXPLORATION_DATA", "GUIDED_EXPLORATION_TRACKING", "MLFLOW_TRACKING_URI")
        kept = {k: v for k, v in os.environ.items() if k not in dropped}
        self.env = kept | {"PATH": bin_first(bin_dir), "DVC_NO_ANALYTICS": "1"}
        self.commit: str | None = None
        self.runs: list[dict] = []

    def run(self, work: Path) -> dict:
        """One fresh clone, one experiment; the clone is removed, its log kept in ``work``."""
        clone, log_path = work / self.label, work / f"{self.label}-{len(self.runs) + 1}.log"
        self.commit = fresh_clone(self.repo, clone, self.rev)
        load = round(os.getloadavg()[0], 2)
        with open(log_path, "w") as log:
            wall, cpu, status = timed(COMMAND, clone, log, self.env)
        if status != 0:
            raise SystemExit(f"error: `{' '.join(COMMAND)}` exited {status} in {clone}; see {log_path}")
        lines = log_path.read_text().splitlines()
        row = {
            "wall_seconds": round(wall, 2),
            "cpu_seconds": round(cpu, 2),
            "stages_run": [line.split("'")[1] for line in lines if line.startswith("Running stage")],
            "store_runs": store_runs(clone / "mlflow.db"),
            "load_average_1min": load,
        }
        if not row["store_runs"]:
            raise SystemExit(f"error: the experiment in {clone} left no runs in its MLflow store; see {log_path}")
        shutil.rmtree(clone)
        self.runs.append(row)
        print(
            f"{self.label:9s} {self.commit[:7]} run {len(self.runs)}: {wall:6.1f} s wall {cpu:6.1f} s CPU, "
            f"{len(row['stages_run'])} stages, {row['store_runs']} runs in the store (load {load})",
            flush=True,
        )
        return row

    def result(self, measured: str) -> dict:
        walls = [row["wall_seconds"] for row in self.runs]
        return {
            "machine": machine(),
            "commit": self.commit,
            "measured": measured,
            "median_wall_seconds": round(statistics.median(walls), 2),
            "min_wall_seconds": min(walls),
            "max_wall_seconds": max(walls),
            "median_cpu_seconds": round(statistics.median(row["cpu_seconds"] for row in self.runs), 2),
            "runs": self.runs,
        }


def store_runs(path: Path) -> int:
    """How many runs the MLflow store at ``path`` holds (0 when there is none)."""
    if not path.is_file():
        return 0
    connection = sqlite3.connect(path)
    try:
        return connection.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    finally:
        connection.close()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repo", default=str(ROOT), help="the git repository to measure at its HEAD")
    parser.add_argument("--runs", type=int, default=3, help="runs of each checkout (default 3)")
    parser.add_argument("--out", default=str(ROOT / "reports" / "bench.json"))
    parser.add_argument("--beside", metavar="REPO", help="an earlier checkout, timed in turn with --repo")
    parser.add_argument("--beside-rev", metavar="REV", help="the commit of --beside to clone (default: its HEAD)")
    parser.add_argument("--beside-bin", metavar="DIR", help="the bin folder of --beside's virtualenv (first on PATH)")
    args = parser.parse_args()
    if args.runs < 1:
        parser.error("--runs must be at least 1")
    sides = [Side("measured", Path(args.repo).resolve(), None, None)]
    if args.beside:
        bin_dir = Path(args.beside_bin).resolve() if args.beside_bin else None
        sides.append(Side("beside", Path(args.beside).resolve(), args.beside_rev, bin_dir))
    work = Path(tempfile.mkdtemp(prefix="bench-synthetic-"))
    try:
        for i in range(args.runs):
            for side in sides if i % 2 == 0 else sides[::-1]:
                side.run(work)
    except SystemExit:
        print(f"kept for a look: {work}", file=sys.stderr)
        raise
    shutil.rmtree(work)
    measured = INTERLEAVED if len(sides) > 1 else MEASURED
    results = {"synthetic": sides[0].result(measured)}
    if len(sides) > 1:
        results["synthetic_baseline"] = sides[1].result(measured)
        ratios = [
            round(a["wall_seconds"] / b["wall_seconds"], 3) for a, b in zip(sides[0].runs, sides[1].runs, strict=True)
        ]
        results["synthetic"]["against_baseline"] = {
            "commit": sides[1].commit,
            "ratios": ratios,
            "median_ratio": round(statistics.median(ratios), 3),
        }
    out = Path(args.out)
    report = json.loads(out.read_text()) if out.is_file() else {}
    report.pop("synthetic_baseline", None)  # an earlier run's, not timed in turn with this one
    report.update(results)
    out.write_text(json.dumps(report, indent=2) + "\n")
    for section, result in results.items():
        print(
            f"{section} ({result['commit'][:7]}): median {result['median_wall_seconds']} s wall "
            f"({result['min_wall_seconds']}-{result['max_wall_seconds']} s over {len(result['runs'])} runs), "
            f"median {result['median_cpu_seconds']} s CPU"
        )
    if "against_baseline" in results["synthetic"]:
        against = results["synthetic"]["against_baseline"]
        print(f"ratio to {against['commit'][:7]} by pair: {against['ratios']} (median {against['median_ratio']})")
    print(f"written: {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
