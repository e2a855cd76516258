"""Extraction time per observation for each modality, on synthetic raw recordings
(guided_exploration.synthetic.recordings, the `synthetic` profile's generator settings). The
synthetic profile's whole pipeline end to end is benchmarks/synthetic.py's (make bench-synthetic).

Each extractor runs on every file of its modality once, in this process; cnn's first
call (importing torch, loading the network) is reported apart from the per-image time.
A modality whose optional extra is not installed is reported as skipped.

    python benchmarks/extraction.py [--out reports/extraction_bench.json]"""

from __future__ import annotations

import argparse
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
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
    write_json(result, args.out)


if __name__ == "__main__":
    main()
