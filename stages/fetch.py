"""Stage fetch: the three upstream sources at their pinned commits into data/raw/."""

import os
from pathlib import Path

from _common import params, run

from guided_exploration.sources import MIRROR_ENV, fetch, sources_from_params
from guided_exploration.tracking import Tracked


def main() -> Tracked:
    mirror = os.environ.get(MIRROR_ENV)
    summary = fetch(
        sources_from_params(params()["sources"]),
        manifests=Path("data/manifests"),
        out=Path("data/raw"),
        mirror=Path(mirror) if mirror else None,
    )
    origin = f"mirror {mirror}" if mirror else "pinned commit archives"
    for name, counts in summary.items():
        print(f"{name}: {counts['n_files']} files verified from {origin} ({counts['n_skipped']} other files skipped)")
    return Tracked("fetch", metrics=summary, artifacts=[Path("data/raw/manifest.json")])


if __name__ == "__main__":
    run(main)
