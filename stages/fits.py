"""Stage fits: one fit set's classifier fits (protocols/budget/fits.py), the per-(dataset,
classifier) leave-one-object-out work the budget protocols naming it (``fits:
fits/<name>``) and the classifier study read instead of fitting their own. Writes
data/processed/fits/<name>/ (outer.parquet, nested.parquet, fits.json)."""

import argparse
import time

from _common import params, run

from guided_exploration.common.io import atomic_dir
from guided_exploration.common.parallel import n_jobs
from guided_exploration.common.records import Tracked
from guided_exploration.method import fits
from guided_exploration.protocols.base import ingested
from guided_exploration.protocols.budget import fits as fit_sets


def main() -> Tracked:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("name")
    name = parser.parse_args().name
    config = params()
    ds = ingested(fit_sets.fit_set_config(name, config).get("dataset"), config)
    start = time.perf_counter()
    meta, sides = fit_sets.compute(name, config, ds, n_jobs(None))
    with atomic_dir(fit_sets.FITS / name) as out:
        fits.write(out, meta, sides)
    counts = ", ".join(f"{side}: {len(s.predicates)} predicates, n in {list(s.ns)}" for side, s in sides.items())
    print(f"fits@{name}: {counts} in {time.perf_counter() - start:.0f} s")
    return Tracked(
        f"fits@{name}",
        ds.name,
        {"predicates": {side: len(s.predicates) for side, s in sides.items()}},
    )


if __name__ == "__main__":
    run(main)
