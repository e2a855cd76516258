"""Stage claims: the paper's claims, each protocol's verdicts side by side by (fidelity,
classifier), from reports/verdicts/<protocol>.json (written by each report stage) into
reports/claims.md (which the README quotes) and reports/claims.json."""

import json
from pathlib import Path

from _common import params, run

from guided_exploration import claims
from guided_exploration.errors import DataError
from guided_exploration.io import write_json, write_text
from guided_exploration.tracking import Tracked


def main() -> Tracked:
    results, skipped = {}, []
    for name in params()["protocol"]:
        path = Path("reports/verdicts") / f"{name}.json"
        if not path.exists():
            skipped.append(name)
            continue
        results[name] = json.loads(path.read_text())
    if not results:
        raise DataError("reports/verdicts/", "no protocol has been reported; run `dvc repro report` first")
    table = claims.markdown(results)
    note = "" if not skipped else f"\nNot reported yet (no reports/verdicts/<protocol>.json): {', '.join(skipped)}.\n"
    write_text(table + note, Path("reports/claims.md"))
    write_json(results, Path("reports/claims.json"))
    print(table + note)
    verdicts = [row["verdict"] for r in results.values() for row in r["claims"]]
    counts = {v: verdicts.count(v) for v in (claims.HOLDS, claims.FAILS, claims.NOT_SIGNIFICANT, claims.NOT_RUN)}
    return Tracked("claims", metrics={k.replace(" ", "_"): n for k, n in counts.items()}, artifacts=[Path("reports/claims.md")])


if __name__ == "__main__":
    run(main)
