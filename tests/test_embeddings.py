"""Word embeddings and predicate similarity: Eq. 2, the top-k neighbours P_q, the
out-of-vocabulary policy, the backends and the embed stage."""

from __future__ import annotations

import gzip
import json
import math
import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from gensim.models import KeyedVectors

from guided_exploration import datasets
from guided_exploration.common.errors import DataError
from guided_exploration.config import stage_deps
from guided_exploration.config.params import compose
from guided_exploration.embedding import projection, similarity
from guided_exploration.embedding import vectors as embeddings

ROOT = Path(__file__).resolve().parents[1]
ICRA2014_TYPES = {
    "light": "weight", "medium": "weight", "heavy": "weight",
    "brown": "color", "green": "color", "blue": "color",
    "glass": "contents", "rice": "contents", "beans": "contents", "screws": "contents",
}  # fmt: skip


def kv_of(vectors: dict[str, list[float]]) -> KeyedVectors:
    kv = KeyedVectors(len(next(iter(vectors.values()))))
    kv.add_vectors(list(vectors), np.array(list(vectors.values()), dtype=np.float32))
    return kv


def frame(names: str, pairs: dict[str, float]) -> pd.DataFrame:
    """A symmetric poscos frame over one-letter names: 1 on the diagonal, NaN for a pair not given."""
    s = pd.DataFrame(np.eye(len(names)), index=list(names), columns=list(names)).replace(0.0, np.nan)
    for (a, b), value in pairs.items():
        s.loc[a, b] = s.loc[b, a] = value
    return s


@pytest.fixture(scope="module")
def glove() -> KeyedVectors:
    return embeddings.load_backend({"backend": "glove50"})


# Eq. 2 -----------------------------------------------------------------------------------
def test_poscos_is_eq2_on_hand_made_vectors():
    kv = kv_of({"a": [1, 0], "b": [0, 3], "c": [-2, 0], "d": [1, 1]})
    s = similarity.poscos_matrix(kv, ["a", "b", "c", "d", "x"])
    assert list(s.index) == list(s.columns) == ["a", "b", "c", "d", "x"]
    assert s.loc["a", "b"] == pytest.approx(0.5)
    assert s.loc["a", "c"] == pytest.approx(0.0)
    assert s.loc["a", "d"] == pytest.approx((1 + 1 / math.sqrt(2)) / 2)
    assert s.loc["b", "d"] == pytest.approx((1 + 1 / math.sqrt(2)) / 2)
    assert np.allclose(np.diag(s.loc[list("abcd"), list("abcd")]), 1.0)
    assert np.allclose(s.loc[list("abcd"), list("abcd")], s.loc[list("abcd"), list("abcd")].T)
    assert s.loc["x"].isna().all() and s["x"].isna().all()  # no vector: NaN, never 0


def test_poscos_treats_a_zero_vector_as_no_vector():
    s = similarity.poscos_matrix(kv_of({"a": [1, 0], "z": [0, 0]}), ["a", "z"])
    assert s.loc["a", "a"] == 1.0 and s.loc["z"].isna().all()


def test_similarity_parquet_round_trip(tmp_path):
    s = similarity.poscos_matrix(kv_of({"half-full": [1, 0], "red": [0.3, 1]}), ["half-full", "red", "none"])
    similarity.similarity_table(s).to_parquet(tmp_path / "s.parquet", index=False)
    back = similarity.read_similarity(tmp_path / "s.parquet")
    pd.testing.assert_frame_equal(back, s, check_names=False)
    pd.DataFrame({"a": [1.0]}).to_parquet(tmp_path / "bad.parquet")
    with pytest.raises(DataError, match="bad.parquet"):
        similarity.read_similarity(tmp_path / "bad.parquet")


# top-k -----------------------------------------------------------------------------------
def test_top_k_includes_ties_and_excludes_the_query():
    s = frame("qabcde", {"qa": 0.9, "qb": 0.7, "qc": 0.7, "qd": 0.7, "qe": 0.2})
    top = similarity.top_k_neighbours(s, "q", list("qabcde"), 2)
    assert list(top.index) == ["a", "b", "c", "d"]  # three tied at the 2nd value: all kept
    assert list(top) == [0.9, 0.7, 0.7, 0.7]
    assert list(similarity.top_k_neighbours(s, "q", list("abcde"), 1).index) == ["a"]
    assert list(similarity.top_k_neighbours(s, "q", list("abcde"), 5).index) == list("abcde")
    assert list(similarity.top_k_neighbours(s, "q", list("abe"), 9).index) == ["a", "b", "e"]
    with pytest.raises(ValueError):
        similarity.top_k_neighbours(s, "q", list("abc"), 0)


def test_top_k_without_vectors():
    kv = kv_of({"q": [1, 0], "a": [1, 0.1], "b": [0, 1]})
    s = similarity.poscos_matrix(kv, ["q", "a", "b", "oov"])
    assert list(similarity.top_k_neighbours(s, "q", ["a", "b", "oov"], 3).index) == ["a", "b"]
    empty = similarity.top_k_neighbours(s, "oov", ["q", "a", "b"], 3)
    assert isinstance(empty, pd.Series) and empty.empty


def test_nearest_same_type():
    kv = kv_of({"red": [1, 0], "blue": [0.9, 0.3], "light": [0.5, 1], "heavy": [0, 1],
                "gray": [-1, -1], "big": [-1, -1]})  # fmt: skip
    names = ["red", "blue", "light", "heavy", "gray", "big", "oov"]
    types = {"red": "color", "blue": "color", "light": "weight", "heavy": "weight", "gray": "color", "big": "size",
             "oov": "weight"}  # fmt: skip
    # red, blue, light, heavy: hits; gray and big tie with each other (and with nothing else):
    # gray scores 0 (big), big 0 (gray); oov has no vector: 0.
    assert similarity.nearest_same_type(similarity.poscos_matrix(kv, names), types) == pytest.approx(4 / 7)
    kv = kv_of({"red": [1, 0], "blue": [1, 0], "heavy": [1, 0]})
    s = similarity.poscos_matrix(kv, ["red", "blue", "heavy"])
    # red's nearest: blue and heavy tied, half the credit; blue likewise; heavy none.
    assert similarity.nearest_same_type(s, {"red": "color", "blue": "color", "heavy": "weight"}) == pytest.approx(1 / 3)


# out-of-vocabulary policy ------------------------------------------------------------------
def test_out_of_vocabulary_policy():
    kv = kv_of({
        "red": [1, 0, 0], "half": [2, 0, 0], "full": [0, 0, 5], "pencil": [0, 1, 0], "shaped": [0, 0, 1],
        "medium": [1, 1, 0], "sized": [0, 1, 1], "orange": [1, 1, 1], "hollow": [0, 0, 0], "glass-jar": [1, 2, 3],
    })  # fmt: skip
    predicates = ["red", "Red", "half-full", "pencil-shaped", "medium sized", "glass-jar",
                  "spraycan", "orange-topped", "hollow", "red"]  # fmt: skip
    vectors, coverage = embeddings.predicate_vectors(kv, predicates)
    status = coverage.set_index("predicate")["status"].to_dict()
    assert status == {
        "red": "found", "Red": "found", "glass-jar": "found",
        "half-full": "fallback", "pencil-shaped": "fallback", "medium sized": "fallback",
        "spraycan": "missing", "orange-topped": "missing", "hollow": "missing",
    }  # fmt: skip
    parts = coverage.set_index("predicate")["parts"]
    assert list(parts["half-full"]) == ["half", "full"] and list(parts["Red"]) == ["red"]
    assert list(parts["spraycan"]) == []
    reason = coverage.set_index("predicate")["reason"]
    assert "topped" in reason["orange-topped"] and "zero" in reason["hollow"]
    # the mean of the parts' unit vectors: "half" (norm 2) does not outweigh "full" (norm 5)
    assert np.allclose(vectors["half-full"], [0.5, 0, 0.5])
    assert set(vectors.index_to_key) == {p for p, s in status.items() if s != "missing"}
    s = similarity.poscos_matrix(vectors, list(status))
    assert s.loc["spraycan"].isna().all() and s.loc["hollow"].isna().all()
    assert similarity.top_k_neighbours(s, "spraycan", ["red", "half-full"], 1).empty
    report = embeddings.coverage_report(coverage)
    assert (report["n_predicates"], report["n_found"], report["n_fallback"], report["n_missing"]) == (9, 3, 3, 3)
    assert report["fallback"]["pencil-shaped"] == ["pencil", "shaped"] and "spraycan" in report["missing"]


def test_no_predicate_has_a_vector():
    vectors, coverage = embeddings.predicate_vectors(kv_of({"a": [1.0]}), ["zz", "yy"])
    assert len(vectors) == 0 and set(coverage["status"]) == {"missing"}
    assert similarity.poscos_matrix(vectors, ["zz", "yy"]).isna().all().all()


# backends ----------------------------------------------------------------------------------
def test_glove50_backend(glove):
    assert glove.vector_size == 50 and len(glove) == 400_000
    assert glove.similarity("red", "blue") > glove.similarity("red", "heavy")
    vectors, coverage = embeddings.predicate_vectors(glove, list(ICRA2014_TYPES))
    assert set(coverage["status"]) == {"found"}
    s = similarity.poscos_matrix(vectors, list(ICRA2014_TYPES))
    assert s.loc["blue", "green"] > s.loc["blue", "heavy"]


def test_glove50_on_the_81_ispy32_predicates(glove, ispy32):
    _, coverage = embeddings.predicate_vectors(glove, list(ispy32.predicates["predicate"]))
    status = coverage.set_index("predicate")["status"]
    assert len(status) == 81 and (status == "found").sum() == 78
    assert status["half-full"] == "found" and status["medium-sized"] == "found"
    assert sorted(status[status == "fallback"].index) == ["orange-topped", "pencil-shaped"]
    assert list(status[status == "missing"].index) == ["spraycan"]


@pytest.fixture(scope="module")
def vector_files(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("vectors")
    kv = kv_of({"red": [1, 0, 0.5], "blue": [0.9, 0.1, 0.4], "heavy": [0, 1, 0]})
    kv.save_word2vec_format(str(root / "w2v.bin"), binary=True)
    kv.save_word2vec_format(str(root / "w2v.txt"), binary=False)
    kv.save_word2vec_format(str(root / "w2v.bin.gz"), binary=True)
    (root / "glove.txt").write_text("".join((root / "w2v.txt").read_text().splitlines(keepends=True)[1:]))
    (root / "junk.bin").write_bytes(bytes(range(256)) * 4)
    (root / "empty.txt").write_text("")
    (root / "short.txt").write_text("3 3\nred 1 0 0.5\n")
    (root / "ragged_w2v.txt").write_text("2 3\nred 1 0 0.5\nblue 0.3\n")
    (root / "ragged.txt").write_text("red 1 0 0.5\nblue 0.3\n")
    (root / "spaces.txt").write_text("red 1 0 0.5\n. . . 0 1 0\n")
    (root / "extra.txt").write_text("red 1 0 0.5\nblue 0.3 0.1 0 1\n")
    (root / "letters.txt").write_text("red 1 0 0.5\nblue 0.3 x 1\n")
    with gzip.open(root / "glove.txt.gz", "wt") as handle:
        handle.write((root / "glove.txt").read_text())
    return {p.name: p for p in root.iterdir()}


@pytest.mark.parametrize(
    "name, file_format",
    [("w2v.bin", "auto"), ("w2v.bin", "word2vec_binary"), ("w2v.bin.gz", "auto"), ("w2v.txt", "auto"),
     ("w2v.txt", "word2vec_text"), ("glove.txt", "auto"), ("glove.txt", "glove_text"), ("glove.txt.gz", "auto")],
)  # fmt: skip
def test_word2vec_file_backend_reads_each_format(vector_files, name, file_format):
    config = {"backend": "word2vec_file", "path": str(vector_files[name]), "format": file_format, "limit": None}
    kv = embeddings.load_backend(config)
    assert kv.index_to_key == ["red", "blue", "heavy"] and kv.vector_size == 3
    assert kv.similarity("red", "blue") > kv.similarity("red", "heavy")


def test_a_glove_word_may_hold_spaces(vector_files):
    kv = embeddings.load_vectors_file(vector_files["spaces.txt"])
    assert kv.index_to_key == ["red", ". . ."] and list(kv[". . ."]) == [0, 1, 0]


@pytest.mark.parametrize("name", ["w2v.bin", "w2v.txt", "glove.txt"])
def test_word2vec_file_limit(vector_files, name):
    assert embeddings.load_vectors_file(vector_files[name], limit=2).index_to_key == ["red", "blue"]


@pytest.mark.parametrize(
    "name, file_format, problem",
    [("w2v.txt", "word2vec_binary", "not a word2vec_binary"), ("w2v.bin", "word2vec_text", "not a word2vec_text"),
     ("glove.txt", "word2vec_text", "looks like glove_text"), ("w2v.txt", "glove_text", "looks like word2vec_text"),
     ("extra.txt", "auto", "4 values, expected 3"),
     ("junk.bin", "auto", "cannot read"), ("empty.txt", "auto", "holds no word"),
     ("short.txt", "auto", "announces 3 words, the file holds 1"),
     ("ragged_w2v.txt", "auto", "1 values, expected 3"),
     ("ragged.txt", "auto", "1 values, expected 3"), ("letters.txt", "glove_text", "could not convert")],
)  # fmt: skip
def test_unreadable_or_wrong_format_vectors_file(vector_files, name, file_format, problem):
    with pytest.raises(DataError, match=problem) as info:
        embeddings.load_vectors_file(vector_files[name], file_format)
    assert info.value.file == str(vector_files[name])


def test_word2vec_file_configuration_errors(tmp_path):
    with pytest.raises(DataError, match="embedding.path is not set"):
        embeddings.load_backend({"backend": "word2vec_file", "path": None})
    with pytest.raises(DataError, match="does not exist") as info:
        embeddings.load_backend({"backend": "word2vec_file", "path": str(tmp_path / "GoogleNews.bin")})
    assert info.value.file.endswith("GoogleNews.bin")
    with pytest.raises(DataError, match="embedding.format"):
        embeddings.load_vectors_file(tmp_path, "fasttext")
    with pytest.raises(DataError, match="embedding.backend"):
        embeddings.load_backend({"backend": "elmo"})


def test_vocabulary_and_array_errors(tmp_path):
    pd.DataFrame({"index": ["a", "b"]}).to_parquet(tmp_path / "vocab.parquet")
    np.save(tmp_path / "three.npy", np.zeros((3, 4)))
    with pytest.raises(DataError, match="expected 2 vectors") as info:
        embeddings.load_vocabulary_and_array(tmp_path / "vocab.parquet", tmp_path / "three.npy")
    assert info.value.file.endswith("three.npy")
    (tmp_path / "text.npy").write_text("not numpy")
    with pytest.raises(DataError, match="npy") as info:
        embeddings.load_vocabulary_and_array(tmp_path / "vocab.parquet", tmp_path / "text.npy")
    assert info.value.file.endswith("text.npy")
    with pytest.raises(DataError, match="Parquet") as info:
        embeddings.load_vocabulary_and_array(tmp_path / "text.npy", tmp_path / "three.npy")


def test_minilm_backend():
    pytest.importorskip("torch", reason="the minilm extra is not installed (pip install -r requirements-minilm.lock)")
    words = ["red", "blue", "heavy", "half-full"]
    kv = embeddings.load_backend({"backend": "minilm", "device": "cpu"}, words=words)
    assert os.environ["HF_HUB_OFFLINE"] == "1"
    assert kv.index_to_key == words and kv.vector_size == 384
    assert kv.similarity("red", "blue") > kv.similarity("red", "heavy")
    _, coverage = embeddings.predicate_vectors(kv, words)
    assert set(coverage["status"]) == {"found"}  # each predicate is encoded as written


# Figure 1a and the stage -----------------------------------------------------------------
def test_mds_is_seeded_and_skips_predicates_without_vectors(tmp_path):
    kv = kv_of({"a": [1, 0, 0], "b": [0.8, 0.2, 0], "c": [0, 1, 0], "d": [0, 0, 1]})
    distances = 1.0 - similarity.poscos_matrix(kv, ["a", "b", "c", "d", "oov"])
    first, again = projection.mds(distances, seed=0), projection.mds(distances, seed=0)
    pd.testing.assert_frame_equal(first, again)
    assert list(first.index) == ["a", "b", "c", "d"] and list(first.columns) == ["x", "y"]
    near, far = (np.linalg.norm(first.loc[p] - first.loc[q]) for p, q in (("a", "b"), ("a", "d")))
    assert near < far
    assert projection.mds(distances.loc[["a", "b"], ["a", "b"]], seed=0).shape == (2, 2)
    # Points all at distance 0 (a small dataset's weights all clipped to 0) coincide, quietly.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        same = projection.mds(pd.DataFrame(np.zeros((3, 3)), index=list("abc"), columns=list("abc")), seed=0)
    assert same.to_numpy().tolist() == [[0.0, 0.0]] * 3
    projection.plot(first, tmp_path / "f.png", "title", {"a": "x", "b": "x"})
    assert (tmp_path / "f.png").read_bytes()[:4] == b"\x89PNG"


def run_stage(cwd: Path, name: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "MPLBACKEND": "Agg"}
    return subprocess.run([sys.executable, str(ROOT / "stages" / "embed.py"), name], cwd=cwd, env=env,
                          capture_output=True, text=True)  # fmt: skip


def test_embed_stage(tmp_path, icra2014):
    datasets.write(icra2014, tmp_path / "data" / "processed" / "icra2014")
    params = yaml.safe_load((ROOT / "params.yaml").read_text())
    (tmp_path / "params.yaml").write_text(yaml.safe_dump(params))
    result = run_stage(tmp_path, "icra2014")
    assert result.returncode == 0, result.stderr
    out = tmp_path / "data" / "processed" / "embedding" / "icra2014"
    s = similarity.read_similarity(out / "similarity.parquet")
    assert sorted(s.index) == sorted(ICRA2014_TYPES) and not s.isna().any().any()
    assert sorted(KeyedVectors.load(str(out / "vectors.kv")).index_to_key) == sorted(ICRA2014_TYPES)
    metrics = json.loads((tmp_path / "reports" / "embedding" / "icra2014.json").read_text())
    assert metrics["backend"] == "glove50" and metrics["n_found"] == 10 and metrics["n_missing"] == 0
    assert metrics["nearest_same_type"] == pytest.approx(0.9)  # all but glass (nearest: light)
    assert json.loads((out / "embedding_coverage.json").read_text())["n_predicates"] == 10
    assert (tmp_path / "reports" / "figures" / "icra2014_embedding_mds.png").is_file()

    (tmp_path / "vectors.txt").write_text("red 0.1 0.2\nblue 0.3\n")
    params["embedding"] = {"backend": "word2vec_file", "path": str(tmp_path / "vectors.txt"), "format": "auto"}
    (tmp_path / "params.yaml").write_text(yaml.safe_dump(params))
    failed = run_stage(tmp_path, "icra2014")
    assert failed.returncode == 2 and "Traceback" not in failed.stderr
    assert f"error: {tmp_path / 'vectors.txt'}, row 2: cannot read as a glove_text" in failed.stderr
    assert (out / "similarity.parquet").is_file()  # the previous output is left whole


# configuration -----------------------------------------------------------------------------
@pytest.mark.parametrize("backend", ["glove50", "word2vec_file", "minilm"])
def test_embedding_group_composes(tmp_path, backend):
    config = yaml.safe_load(compose(ROOT, [f"embedding={backend}"], output=tmp_path / "p.yaml").read_text())
    assert config["embedding"]["backend"] == backend
    assert set(config) == set(yaml.safe_load((ROOT / "params.yaml").read_text()))


def test_only_the_embed_stage_depends_on_the_embedding():
    stages = {
        name: stage
        for f in stage_deps.pipeline_files(ROOT)
        for name, stage in yaml.safe_load(f.read_text())["stages"].items()
    }
    depending = [name for name, stage in stages.items() if "embedding" in stage.get("do", stage).get("params", [])]
    assert depending == ["embed"]
