"""Stage claims: the declared analysis plan (params.yaml `analysis`) put to the test on
every reported protocol's per-predicate table (reports/verdicts/<protocol>.json, written
by its report stage), into reports/claims.json and reports/claims.md (quoted by the README)."""

import json
from pathlib import Path

from _common import params, run

from guided_exploration.common.errors import DataError
from guided_exploration.common.io import write_json, write_text
from guided_exploration.common.records import Tracked, stage_address
from guided_exploration.results import claims, plan, stats


def main() -> Tracked:
    config = params()
    analysis = plan.load(config.get("analysis"))
    results = {
        "plan": {"alpha": analysis.alpha, "power": analysis.power, "confidence": analysis.confidence},
        "claims": [],
        "descriptions": [],
        "not_applicable": [],
    }
    skipped = []
    for name in config["protocol"]:
        path = Path("reports/verdicts") / f"{name}.json"
        if not path.exists():
            skipped.append(name)
            continue
        for key, rows in claims.protocol(analysis, name, json.loads(path.read_text())).items():
            results[key] += rows
    if len(skipped) == len(config["protocol"]):
        stage = stage_address("report")
        raise DataError("reports/verdicts/", f"no protocol has been reported; run `dvc repro {stage}` first")
    note = "" if not skipped else f"\nNot reported yet (no reports/verdicts/<protocol>.json): {', '.join(skipped)}.\n"
    table = claims.markdown(results) + note
    write_text(table, Path("reports/claims.md"))
    write_json(
        {k: [stats.rounded(r) for r in v] if isinstance(v, list) else v for k, v in results.items()},
        Path("reports/claims.json"),
    )
    print(table)
    verdicts = [row["verdict"].split(" ")[0] for row in results["claims"]]
    counts = {v: verdicts.count(v) for v in (plan.SUPPORTED, plan.CONTRADICTED, "equivalent", "inconclusive")}
    return Tracked("claims", metrics=counts, artifacts=[Path("reports/claims.md")])


if __name__ == "__main__":
    run(main)
