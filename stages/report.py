"""Stage report: reports/<protocol>/metrics.json (a DVC metric), summary.json, the CSV
series for DVC plots, the figures and a markdown summary, from the per-predicate scores."""

import argparse
from pathlib import Path

import pandas as pd
from _common import params, run

from guided_exploration import protocols
from guided_exploration.common.io import atomic_file, write_json, write_text
from guided_exploration.common.records import Tracked
from guided_exploration.protocols.budget import report as budget
from guided_exploration.protocols.count import report as count
from guided_exploration.results import claims

STEP = {"budget": budget, "count": count}


def main() -> Tracked:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("protocol")
    protocol = protocols.load(parser.parse_args().protocol, params())
    per_predicate = pd.read_parquet(protocol.out / "results" / "per_predicate.parquet")
    metrics, extra, summary = STEP[protocol.kind].run(protocol, per_predicate)
    write_json(metrics, protocol.reports / "metrics.json")
    write_json({k: v for k, v in extra.items() if isinstance(v, dict | list)}, protocol.reports / "summary.json")
    # The per-predicate table the claims stage tests the analysis plan on (reports/verdicts/).
    write_json(
        {**extra["setting"], "kind": protocol.config["kind"], **claims.units(per_predicate, protocol.primary)},
        Path("reports/verdicts") / f"{protocol.name}.json",
    )
    with atomic_file(protocol.reports / "series.csv") as handle:
        extra["series"].to_csv(handle, index=False)
    write_text(summary, protocol.reports / "summary.md")
    print(summary)
    figures = sorted(protocol.figures.glob("*.png"))
    return Tracked(
        f"report@{protocol.name}",
        protocol.dataset_name,
        metrics,
        [protocol.reports / "metrics.json", protocol.reports / "summary.md", *figures],
    )


if __name__ == "__main__":
    run(main)
