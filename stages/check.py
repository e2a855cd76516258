"""Stage check: the selected configuration before any data is read
(guided_exploration.config.check): a protocol on a dataset that is not selected, a
dataset folder that does not exist, a bad estimator setting stop here with a message
naming the key and the command that mends it. Writes data/processed/checked.json, the
same for every valid configuration, so passing it reruns nothing downstream."""

from pathlib import Path

from _common import params, run

from guided_exploration.common.io import write_json
from guided_exploration.config.check import check


def main() -> None:
    checked = check(params())
    write_json({"checked": True}, Path("data/processed/checked.json"))
    print(
        f"configuration checked: datasets {', '.join(checked['datasets'])}; protocols {', '.join(checked['protocols'])}"
    )


if __name__ == "__main__":
    run(main)
