"""Stage fetch@<source>: one upstream source at its pinned commit into data/raw/<source>/
(from the mirror named by GUIDED_EXPLORATION_DATA, else the commit's archive), every file
checked against data/manifests/<source>.sha256."""

import argparse
import os
from pathlib import Path

from _common import params, run

from guided_exploration.common.errors import DataError
from guided_exploration.common.records import Tracked
from guided_exploration.sources import MIRROR_ENV, fetch, sources_from_params


def main() -> Tracked:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("source")
    name = parser.parse_args().source
    sources = {s.name: s for s in sources_from_params(params()["sources"])}
    if name not in sources:
        raise DataError(
            "params.yaml", f"no sources.{name}; the selected datasets fetch: {', '.join(sources) or 'nothing'}"
        )
    mirror = os.environ.get(MIRROR_ENV)
    summary = fetch(
        [sources[name]], manifests=Path("data/manifests"), out=Path("data/raw"), mirror=Path(mirror) if mirror else None
    )
    origin = f"mirror {mirror}" if mirror else "pinned commit archives"
    counts = summary[name]
    print(f"{name}: {counts['n_files']} files verified from {origin} ({counts['n_skipped']} other files skipped)")
    return Tracked(f"fetch@{name}", metrics=counts, artifacts=[Path("data/raw") / name / "manifest.json"])


if __name__ == "__main__":
    run(main)
