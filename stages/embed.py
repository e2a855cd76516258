"""Stage embed: word vectors for one dataset's predicates (params `embedding`), their
poscos similarity (Eq. 2) and coverage under data/processed/embedding/<dataset>/, the
metrics under reports/embedding/ and Figure 1a under reports/figures/. A dataset that
describes its behaviors (`dataset.<name>.descriptions`) also gets the cosine of every
word and every description (behavior_similarity.parquet)."""

import argparse
import logging
from pathlib import Path

from _common import params, run

from guided_exploration import datasets
from guided_exploration.common.io import atomic_dir, write_json, write_parquet
from guided_exploration.common.records import Tracked
from guided_exploration.embedding import projection, similarity
from guided_exploration.embedding import vectors as embeddings


def main() -> Tracked:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("dataset")
    name = parser.parse_args().dataset
    logging.getLogger("gensim").setLevel(logging.WARNING)  # its save log names the temporary folder
    config = params()
    backend = config["embedding"]["backend"]
    ds = datasets.load(Path("data/processed") / name)
    predicates = list(ds.predicates["predicate"])
    kv = embeddings.load_backend(config["embedding"], words=predicates)
    vectors, coverage = embeddings.predicate_vectors(kv, predicates)
    poscos = similarity.poscos_matrix(vectors, predicates)
    report = embeddings.coverage_report(coverage)
    metrics = {"backend": backend, **{k: v for k, v in report.items() if k.startswith("n_")}}
    if ds.predicate_types:
        metrics["nearest_same_type"] = round(similarity.nearest_same_type(poscos, ds.predicate_types), 6)
    # Datasets that describe their behaviors (dataset.<name>.descriptions): the cosine of
    # each word and each description, for the estimators text and text+lex.
    descriptions = (config["dataset"].get(name) or {}).get("descriptions")
    if descriptions is not None:
        described = embeddings.check_descriptions(
            descriptions, list(ds.behaviors["behavior"]), f"dataset.{name}.descriptions"
        )
        cosines = similarity.description_cosines(
            vectors, predicates, embeddings.description_vectors(config["embedding"], described, kv)
        )
        metrics["n_described_behaviors"] = int(cosines.notna().any().sum())
    with atomic_dir(Path("data/processed/embedding") / name) as out:
        embeddings.save(vectors, out / "vectors.kv")
        write_parquet(similarity.similarity_table(poscos), out / "similarity.parquet")
        write_parquet(coverage, out / "coverage.parquet")
        write_json({"backend": backend, **report}, out / "embedding_coverage.json")
        if descriptions is not None:
            write_parquet(similarity.similarity_table(cosines), out / similarity.BEHAVIOR_SIMILARITY)
    write_json(metrics, Path("reports/embedding") / f"{name}.json")
    title = f"{name}: predicates by word embedding ({backend}), MDS of 1 - poscos"
    if report["n_missing"]:
        title += f"\nno vector: {', '.join(report['missing'])}"
    coords = projection.mds(1.0 - poscos, seed=config["seed"])
    projection.plot(coords, Path("reports/figures") / f"{name}_embedding_mds.png", title, ds.predicate_types)
    counts = f"{report['n_found']} found, {report['n_fallback']} by parts, {report['n_missing']} missing"
    print(f"{name}: {backend}, {counts}")
    for predicate, reason in report["missing"].items():
        print(f"  no vector for '{predicate}': {reason}")
    figure = Path("reports/figures") / f"{name}_embedding_mds.png"
    return Tracked("embed", name, metrics, [Path("reports/embedding") / f"{name}.json", figure])


if __name__ == "__main__":
    run(main)
