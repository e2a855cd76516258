"""Stage synthesize@<dataset>: the synthetic raw recordings (guided_exploration.synthetic.recordings)
under ``synthesize.<dataset>.path``, from ``dataset.<dataset>.generator``; read by
ingest@<dataset>. Runs only when that dataset is selected (`-S dataset=synthetic`)."""

import argparse
from pathlib import Path

from _common import params, run

from guided_exploration.common.errors import DataError
from guided_exploration.common.records import Tracked
from guided_exploration.synthetic import recordings as synthetic


def main() -> Tracked:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("dataset")
    name = parser.parse_args().dataset
    config = params()
    target = (config.get("synthesize") or {}).get(name)
    generator = (config["dataset"].get(name) or {}).get("generator")
    if target is None or generator is None:
        raise DataError(
            "params.yaml", f"synthesize.{name} needs dataset.{name}.generator (select it with `-S dataset={name}`)"
        )
    objects = synthetic.generate(Path(target["path"]), **generator)
    print(
        f"{target['path']}: {len(objects)} objects x {len(synthetic.BEHAVIORS)} behaviors x {generator['trials']} "
        "trials"
    )
    return Tracked(f"synthesize@{name}", name, {"n_objects": len(objects)})


if __name__ == "__main__":
    run(main)
