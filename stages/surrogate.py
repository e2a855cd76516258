"""Stage surrogate: per estimator and novel predicate, the surrogate context weights
w_{q,c} (Eq. 3, 5, 6), behavior weights w_{q,b} and behavior values v(b) (Eq. 4)."""

import argparse

from _common import params, run

from guided_exploration import protocols
from guided_exploration.common.io import atomic_dir, write_parquet
from guided_exploration.common.records import Tracked
from guided_exploration.protocols.budget import surrogate as budget
from guided_exploration.protocols.count import surrogate as count

STEP = {"budget": budget, "count": count}


def main() -> Tracked:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("protocol")
    protocol = protocols.load(parser.parse_args().protocol, params())
    tables = STEP[protocol.kind].run(protocol, protocols.read_tables(protocol.out / "contexts"))
    with atomic_dir(protocol.out / "surrogate") as out:
        for name, table in tables.items():
            write_parquet(table, out / f"{name}.parquet")
    values = tables["behavior_values"]
    per_estimator = values.drop_duplicates(["estimator", "predicate"])
    fallbacks = int(per_estimator["fallback"].sum()) if "fallback" in per_estimator else 0
    skipped = "".join(f"; not run: {name} ({why})" for name, why in protocol.skipped.items())
    print(
        f"{protocol.name}: {values['predicate'].nunique()} predicates x {values['estimator'].nunique()} estimators; "
        f"lexical fallbacks to uniform weights: {fallbacks}{skipped}"
    )
    return Tracked(f"surrogate@{protocol.name}", protocol.dataset_name, {"lexical_fallbacks": fallbacks})


if __name__ == "__main__":
    run(main)
