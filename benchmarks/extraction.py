"""Extraction time per observation for each modality, on synthetic raw recordings
(guided_exploration.synthetic.recordings, the `synthetic` profile's generator settings), and with
``--end-to-end`` the synthetic profile's whole pipeline (`dvc exp run -S
dataset=synthetic`) in a fresh git copy of the repository.

Each extractor runs on every file of its modality once, in this process; cnn's first
call (importing torch, loading the network) is reported apart from the per-image time.
A modality whose optional extra is not installed is reported as skipped.

    python benchmarks/extraction.py [--end-to-end] [--out reports/extraction_bench.json]"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from guided_exploration.common.errors import DataError
from guided_exploration.common.io import write_json
from guided_exploration.datasets.extractors import EXTRACTORS
from guided_exploration.datasets.raw import extractor_params
from guided_exploration.synthetic import recordings as synthetic

ROOT = Path(__file__).resolve().parents[1]
PROFILE = ROOT / "conf" / "dataset" / "synthetic.yaml"


def time_extractors(root: Path, config: dict) -> dict[str, dict]:
    params = extractor_params({**config, "modalities": list(EXTRACTORS)}, "synthetic")
    rows = {}
    for modality, extractor in EXTRACTORS.items():
        files = sorted(p for name in extractor.files for p in root.glob(f"*/*/trial_*/{name}"))
        try:
            start = time.perf_counter()
            extractor.function(files[0], **params[modality])
            first = time.perf_counter() - start
        except DataError as exc:
            rows[modality] = {"skipped": str(exc)}
            continue
        spent = []
        for path in files:
            start = time.perf_counter()
            vector = extractor.function(path, **params[modality])
            spent.append(time.perf_counter() - start)
        rows[modality] = {
            "files": len(files),
            "dimension": len(vector),
            "ms_per_observation": round(1000 * float(np.mean(spent)), 3),
            "ms_first_call": round(1000 * first, 1),
        }
    return rows


def end_to_end() -> dict:
    """Seconds of `dvc exp run -S dataset=synthetic` in a
    fresh git repository holding the project's files, as a clean clone would."""
    listed = subprocess.run(
        ["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT, capture_output=True, text=True, check=True
    )
    with tempfile.TemporaryDirectory() as tmp:
        repo = Path(tmp) / "repo"
        for rel in listed.stdout.split():
            if (ROOT / rel).is_file():
                (repo / rel).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(ROOT / rel, repo / rel)
        env = {
            **os.environ,
            "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
            "DVC_NO_ANALYTICS": "1",
        }
        for cmd in (
            ["git", "init", "-q"],
            ["git", "add", "-A"],
            ["git", "-c", "user.name=b", "-c", "user.email=b@b", "commit", "-qm", "copy"],
        ):
            subprocess.run(cmd, cwd=repo, env=env, check=True, capture_output=True)
        start = time.perf_counter()
        run = subprocess.run(
            ["dvc", "exp", "run", "-S", "dataset=synthetic"],
            cwd=repo,
            env=env,
            capture_output=True,
            text=True,
        )
        seconds = time.perf_counter() - start
        if run.returncode != 0:
            raise SystemExit(f"dvc exp run failed:\n{run.stdout}\n{run.stderr}")
        stages = [line.split("'")[1] for line in run.stdout.splitlines() if line.startswith("Running stage")]
    return {
        "seconds": round(seconds, 1),
        "stages": stages,
        "jobs": os.environ.get("GUIDED_EXPLORATION_JOBS", os.cpu_count()),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--end-to-end", action="store_true", help="also time the synthetic profile's whole pipeline")
    parser.add_argument("--out", type=Path, default=ROOT / "reports" / "extraction_bench.json")
    args = parser.parse_args()
    config = yaml.safe_load(PROFILE.read_text())["dataset"]["synthetic"]
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        synthetic.generate(Path(tmp) / "recordings", **config["generator"])
        generated = time.perf_counter() - start
        rows = time_extractors(Path(tmp) / "recordings", config)
    result = {"generator": config["generator"], "generate_seconds": round(generated, 2), "modalities": rows}
    print(f"synthetic recordings generated in {generated:.2f} s")
    print(f"{'modality':10} {'files':>6} {'dimension':>9} {'ms/observation':>15} {'first call ms':>14}")
    for modality, row in rows.items():
        if "skipped" in row:
            print(f"{modality:10} skipped: {row['skipped']}")
        else:
            print(
                f"{modality:10} {row['files']:6d} {row['dimension']:9d} {row['ms_per_observation']:15.2f} "
                f"{row['ms_first_call']:14.1f}"
            )
    if args.end_to_end:
        result["end_to_end"] = end_to_end()
        print(
            f"synthetic profile end to end: {result['end_to_end']['seconds']} s "
            f"({len(result['end_to_end']['stages'])} stages)"
        )
    write_json(result, args.out)


if __name__ == "__main__":
    main()
