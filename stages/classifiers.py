"""Stage classifiers: the Exp 2 classifier study (classifier_study.py). Candidate
classifiers x combinations of context decisions, chosen on O_E's known predicates only by
nested leave-one-object-out; the full-exploration ceiling on O_U's test predicates is
reported beside (never read by the choice). Writes reports/exp2/classifiers.json, .md and
reports/figures/exp2_classifiers.png."""

import time
from pathlib import Path

from _common import params, run

from guided_exploration import classifier_study, datasets, exp2
from guided_exploration.errors import DataError
from guided_exploration.io import write_json, write_text
from guided_exploration.tracking import Tracked

EXPERIMENT = "exp2"


def main() -> Tracked:
    config = params()
    if "classifier_study" not in config:
        raise DataError("params.yaml", "no classifier_study section")
    protocol = config["protocol"][EXPERIMENT]
    ds = datasets.load(Path("data/processed") / protocol["dataset"])
    setup = exp2.Setup.of(ds, protocol.get("predicates"))
    start = time.perf_counter()
    results, _ = classifier_study.run_study(ds, setup, config["classifier_study"], exp2.n_jobs(protocol.get("jobs")))
    seconds = time.perf_counter() - start
    reports = Path("reports") / EXPERIMENT
    write_json(results, reports / "classifiers.json")
    write_text(classifier_study.markdown(results), reports / "classifiers.md")
    figure = Path("reports/figures") / f"{EXPERIMENT}_classifiers.png"
    classifier_study.figure(results, figure)
    chosen = next(name for name, r in results.items() if r["chosen"])
    print(f"{EXPERIMENT} classifier study: chosen {chosen} (selection score {results[chosen]['selection_score']:.3f} on O_E, "
          f"ceiling {results[chosen]['ceiling']:.3f} on O_U) in {seconds:.0f} s")
    return Tracked("classifiers", ds.name, {"chosen": chosen, "seconds": round(seconds, 1)}, [reports / "classifiers.json", figure])


if __name__ == "__main__":
    run(main)
