"""Stage ingest: one dataset from data/raw/ (or the user's folder) into validated Parquet
under data/processed/<dataset>/ and its data report under reports/data/."""

import argparse
from pathlib import Path

from _common import params, run

from guided_exploration import datasets
from guided_exploration.common.io import write_json, write_text
from guided_exploration.common.records import Tracked
from guided_exploration.results.data_report import data_report, markdown


def main() -> Tracked:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("dataset")
    name = parser.parse_args().dataset
    ds = datasets.read(name, params()["dataset"][name])
    datasets.write(ds, Path("data/processed") / name)
    report = data_report(ds)
    write_json(report, Path("reports/data") / f"{name}.json")
    write_text(markdown(name, report), Path("reports/data") / f"{name}.md")
    print(markdown(name, report))
    return Tracked("ingest", name, report, [Path("reports/data") / f"{name}.json", Path("reports/data") / f"{name}.md"])


if __name__ == "__main__":
    run(main)
