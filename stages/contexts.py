"""Stage contexts: the reliability weights w_{p,c} an protocol rests on (Exp 2: the
known predicates on O_E, the test predicates on O_U for oracle_upper and, for the
oracle, per held-out object on the rest of O_U (heldout.parquet); Exp 1: every
predicate on each run's explored objects, with the test-object predictions), and
Figure 1b with its shared structure with the word embedding."""

import argparse

from _common import params, run

from guided_exploration import protocols
from guided_exploration.common.io import atomic_dir, write_json, write_parquet
from guided_exploration.common.records import Tracked
from guided_exploration.embedding.structure import figure1
from guided_exploration.protocols.budget import contexts as budget
from guided_exploration.protocols.count import contexts as count

STEP = {"budget": budget, "count": count}


def main() -> Tracked:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("protocol")
    protocol = protocols.load(parser.parse_args().protocol, params())
    step = STEP[protocol.kind]
    tables = step.run(protocol, protocol.jobs)
    with atomic_dir(protocol.out / "contexts") as out:
        for name, table in tables.items():
            write_parquet(table, out / f"{name}.parquet")
    title = f"{protocol.dataset_name}: predicates by their context kappas (Euclidean), MDS"
    shared = figure1(
        step.known_weights(tables),
        protocol.similarity(),
        protocol.sensorimotor_figure,
        title,
        protocol.ds.predicate_types,
        protocol.seed,
    )
    write_json({"dataset": protocol.dataset_name, "structure": shared}, protocol.reports / "contexts.json")
    if "skipped" in shared:
        print(f"{protocol.name}: Mantel test of embedding vs sensorimotor distances skipped: {shared['skipped']}")
    else:
        print(
            f"{protocol.name}: embedding vs sensorimotor distances, Spearman {shared['spearman']:.3f} "
            f"(Mantel p = {shared['mantel_p']:.3f}, {shared['n_predicates']} predicates)"
        )
    figure = protocol.sensorimotor_figure
    return Tracked(
        f"contexts@{protocol.name}",
        protocol.dataset_name,
        {"structure": shared},
        [protocol.reports / "contexts.json", figure],
    )


if __name__ == "__main__":
    run(main)
