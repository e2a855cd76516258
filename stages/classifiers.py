"""Stage classifiers: the Exp 2 classifier study (classifier_study.py). Candidate
classifiers x combinations of context decisions, chosen on O_E's known predicates only by
nested leave-one-object-out; the full-exploration ceiling on O_U's test predicates is
reported beside (never read by the choice). Writes reports/<protocol>/classifiers.json,
.md and reports/figures/<protocol>_classifiers.png; ``classifier_study.<protocol>`` names
a protocol of kind budget (conf/dataset/ispy32.yaml configures exp2's)."""

import argparse
from pathlib import Path

from _common import params, run

from guided_exploration import protocols
from guided_exploration.common.errors import DataError
from guided_exploration.common.io import write_json, write_text
from guided_exploration.common.parallel import n_jobs
from guided_exploration.common.records import Tracked
from guided_exploration.protocols import classifier_study
from guided_exploration.protocols.budget import fits as fit_sets
from guided_exploration.protocols.budget.setup import Setup


def main() -> Tracked:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("protocol")
    name = parser.parse_args().protocol
    config = params()
    study = (config.get("classifier_study") or {}).get(name)
    if study is None:
        raise DataError("params.yaml", f"no classifier_study.{name} section")
    protocol = protocols.protocol_config(name, config)
    ds = protocols.base.ingested(protocol["dataset"], config)
    setup = Setup.of(ds, protocol.get("predicates"), where=f"protocol.{name}")
    # The fit sets of this dataset (stage fits@<name>): a candidate of the same classifier reads its fits there.
    folders = [fit_sets.FITS / n for n, c in (config.get("fits") or {}).items() if c.get("dataset") == ds.name]
    results, _ = classifier_study.run_study(ds, setup, study, n_jobs(protocol.get("jobs")), folders=folders)
    reports = Path("reports") / name
    write_json(results, reports / "classifiers.json")
    write_text(classifier_study.markdown(results), reports / "classifiers.md")
    figure = Path("reports/figures") / f"{name}_classifiers.png"
    classifier_study.figure(results, figure)
    chosen = next(c for c, r in results.items() if r["chosen"])
    print(
        f"{name} classifier study: chosen {chosen} (selection score {results[chosen]['selection_score']:.3f} on O_E, "
        f"ceiling {results[chosen]['ceiling']:.3f} on O_U)"
    )
    return Tracked(
        f"classifiers@{name}",
        ds.name,
        # Only what the inputs determine (the record is committed; records.write refuses a
        # clock): the stage's seconds are kept beside it in .stage_seconds/, like every stage's.
        {"chosen": chosen},
        [reports / "classifiers.json", figure],
    )


if __name__ == "__main__":
    run(main)
