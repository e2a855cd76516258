"""Stage synthesize: the synthetic raw recordings (guided_exploration.synthetic) under
data/synthetic/, read by ingest@synthetic. Generated from `dataset.synthetic.generator`
when that dataset is selected, else from conf/dataset/synthetic.yaml as it stands."""

from pathlib import Path

import yaml
from _common import params, run

from guided_exploration import synthetic
from guided_exploration.tracking import Tracked


def main() -> Tracked:
    config = params()["dataset"].get("synthetic") or yaml.safe_load(Path("conf/dataset/synthetic.yaml").read_text())
    objects = synthetic.generate(Path("data/synthetic"), **config["generator"])
    print(
        f"data/synthetic: {len(objects)} objects x {len(synthetic.BEHAVIORS)} behaviors"
        f" x {config['generator']['trials']} trials"
    )
    return Tracked("synthesize", "synthetic", {"n_objects": len(objects)})


if __name__ == "__main__":
    run(main)
