"""Stage controls: the controls with a known answer (``controls`` in params.yaml,
conf/controls/default.yaml): a planted positive and a null through the budget protocol's
functions at tight budgets, the plan's claims against uniform tested on them, and the
power curve. Writes reports/controls.json, reports/controls.md and
reports/figures/controls_power.png."""

import sys
import time
from pathlib import Path

from _common import params, run

from guided_exploration.common.io import write_json, write_text
from guided_exploration.common.parallel import n_jobs
from guided_exploration.common.records import Tracked
from guided_exploration.protocols import controls, controls_report

REPORT, TEXT, FIGURE = (
    Path("reports/controls.json"),
    Path("reports/controls.md"),
    Path("reports/figures/controls_power.png"),
)


def main() -> Tracked:
    config = params()
    start = time.perf_counter()
    settings = controls.Settings.of(config["controls"], config.get("profile"))
    report = controls.study(settings, config["analysis"], config["estimator"], n_jobs())
    write_json(report, REPORT)
    controls_report.power_figure(report, FIGURE)
    write_text(controls_report.markdown(report), TEXT)
    print(
        f"controls: positive {'passed' if report['positive']['passed'] else 'FAILED'}, null "
        f"{'passed' if report['null']['passed'] else 'FAILED'}; {report['settings']['datasets']} datasets in "
        f"{time.perf_counter() - start:.0f} s",
        file=sys.stderr,
    )
    metrics = {
        kind: {c["claim"]: c["estimate"] for c in report[kind]["claims"]} | {"passed": int(report[kind]["passed"])}
        for kind in controls.KINDS
    }
    return Tracked("controls", metrics=metrics, artifacts=[REPORT, TEXT, FIGURE])


if __name__ == "__main__":
    run(main)
