"""Stage contexts: reliability weights w_{p,c} of the known predicates (leave-one-object-
out over O_E) and the test predicates' own kappas on O_U (for the oracle); Figure 1b, the
sensorimotor MDS, and its shared structure with the word embedding (Mantel test)."""

from pathlib import Path

import pandas as pd
from _common import params, run
from scipy.spatial.distance import pdist, squareform

from guided_exploration import datasets, exp2, projection
from guided_exploration.classifiers import ClassifierSpec
from guided_exploration.io import write_json, write_parquet
from guided_exploration.similarity import read_similarity
from guided_exploration.structure import mantel


def main() -> None:
    config = params()
    name = config["protocol"]["exp2"]["dataset"]
    setup = exp2.Setup.of(datasets.load(Path("data/processed") / name))
    weights = exp2.context_weights(setup, ClassifierSpec.from_params(config["classifier"]), exp2.n_jobs())
    write_parquet(weights, Path("data/processed/exp2/reliability.parquet"))
    known = exp2.wide(weights, datasets.EXPLORED)
    sensorimotor = pd.DataFrame(squareform(pdist(known.to_numpy())), index=known.index, columns=known.index)
    coords = projection.mds(sensorimotor, seed=config["seed"])
    title = f"{name}: known predicates by their context kappas (Euclidean), MDS"
    projection.plot(coords, Path("reports/figures") / f"{name}_sensorimotor_mds.png", title, setup.ds.predicate_types)
    embedding = 1.0 - read_similarity(Path("data/processed/embedding") / name / "similarity.parquet")
    shared = mantel(embedding, sensorimotor, permutations=999, seed=config["seed"])
    positive = weights[weights["objects"] == datasets.EXPLORED].groupby("context")["weight"].mean()
    write_json(
        {"dataset": name, "n_known": len(setup.known), "n_test": len(setup.test), "structure": shared,
         "mean_known_weight": {c: round(float(w), 6) for c, w in positive.items()}},
        Path("reports/exp2/contexts.json"),
    )
    print(f"{name}: {len(setup.known)} known x {len(setup.context_behavior)} contexts; "
          f"embedding vs sensorimotor Spearman {shared['spearman']:.3f} (Mantel p = {shared['mantel_p']:.3f})")


if __name__ == "__main__":
    run(main)
