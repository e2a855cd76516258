"""The figures the paper and the dataset documentation give, recomputed from the data."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from guided_exploration import datasets
from guided_exploration.results.data_report import data_report


@pytest.fixture(scope="module")
def ispy32_report(ispy32):
    return data_report(ispy32)


def test_ispy32_figures(ispy32_report):
    r = ispy32_report
    assert r["n_objects"] == 32
    assert r["n_contexts"] == 17
    assert r["n_contexts_in_data"] == 18 and r["excluded_contexts"] == ["grasp__finger"]
    assert r["observations_per_context"] == 5
    assert r["n_predicates"] == 81
    assert round(r["label_annotator_kappa"], 3) == 0.576
    assert r["behavior_annotators_kept"] == [0, 1, 2, 4, 5, 6, 9, 12]
    assert round(r["behavior_annotator_kappa"], 3) == 0.475
    assert r["n_test_predicates"] == 48
    assert r["n_known_predicates"] == 61


def test_ispy32_tables(ispy32):
    contexts = ispy32.contexts.set_index("context")
    assert contexts.loc["look__fc7", "dimension"] == 4096
    assert contexts.loc["drop__audio", "dimension"] == 100
    assert contexts.loc["lift__haptics", "dimension"] == 60
    assert contexts.loc["look__fpfh", "dimension"] == 308
    objects = ispy32.objects.set_index("object")
    assert objects.loc[0, "name"] == "diced_tomatoes_can_full"
    assert (objects["split"] == "explored").sum() == 16
    behaviors = ispy32.behaviors.set_index("behavior")["seconds"]
    assert behaviors["look"] == 0.8 and behaviors["push"] == 20.3 and behaviors["press"] == 21.6
    graph = ispy32.transitions.set_index("behavior")
    assert graph.loc["grasp", "to_state"] == "grasped" and graph.loc["hold", "from_state"] == "lifted"
    a = ispy32.behavior_annotations.set_index(["predicate", "behavior"])["score"]
    assert a.between(0, 1).all()
    assert a["heavy", "lift"] > a["heavy", "look"]
    assert set(ispy32.labels["label"].unique()) == {-1, 1}


def test_ispy32_first_observation_matches_the_file(ispy32, raw_dir):
    path = raw_dir / "perception_classifiers/data/obj1/drop/audio/features.csv"
    first = np.array(path.read_text().splitlines()[0].split(",")[1:], dtype=float)
    obs = ispy32.observations["drop__audio"]
    row = np.flatnonzero((obs.objects == 0) & (obs.trials == 1))[0]
    np.testing.assert_array_equal(obs.features[row], first)


def test_icra2014_figures(icra2014):
    r = data_report(icra2014)
    assert (r["n_objects"], r["n_contexts"], r["observations_per_context"], r["n_predicates"]) == (36, 22, 10, 10)
    positives = r["positives_per_predicate"]
    for word in ["light", "medium", "heavy", "brown", "green", "blue"]:
        assert positives[word] == 12
    for word in ["glass", "rice", "beans", "screws"]:
        assert positives[word] == 9
    assert icra2014.predicate_types["rice"] == "contents"
    assert len(icra2014.behaviors) == 11 and icra2014.behaviors["seconds"].nunique() == 1


def test_parquet_round_trip(ispy32, tmp_path):
    datasets.write(ispy32, tmp_path / "ispy32")
    schema = pq.read_schema(tmp_path / "ispy32" / "observations" / "look__color.parquet")
    kind = schema.field("features").type
    assert pa.types.is_fixed_size_list(kind) and kind.list_size == 64 and pa.types.is_float64(kind.value_type)
    back = datasets.load(tmp_path / "ispy32")
    assert sorted(back.observations) == sorted(ispy32.observations)
    for name, obs in ispy32.observations.items():
        np.testing.assert_array_equal(back.observations[name].features, obs.features)
        np.testing.assert_array_equal(back.observations[name].trials, obs.trials)
    pd.testing.assert_frame_equal(back.predicates, ispy32.predicates)
    # The loaded annotators' choice is the stored one, bit for bit the one chosen again from the loaded marks.
    for name in ("behavior_annotators", "behavior_annotations"):
        stored = getattr(back, name)
        assert back.__dict__[name] is stored  # read, not chosen again
        del back.__dict__[name]
        pd.testing.assert_frame_equal(stored, getattr(back, name), check_exact=True)
        pd.testing.assert_frame_equal(stored, getattr(ispy32, name), check_exact=True)
    assert data_report(back) == data_report(ispy32)
    cube = back.observations["look__color"].cube(np.arange(32))
    assert cube.shape == (32, 5, 64)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]
