"""make bench-scale's code path at toy size (benchmarks/scale.py) and its generator
(guided_exploration.synthetic.features)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from scipy.stats import linregress

from guided_exploration.datasets import EXPLORED
from guided_exploration.method.classifiers import ClassifierSpec, KernelCache
from guided_exploration.method.reliability import label_vector, loo_kappa
from guided_exploration.synthetic import features as synthetic_features

ROOT = Path(__file__).resolve().parents[1]
TINY = {
    "seed": 0,
    "axes": {
        "objects": {"sizes": [12, 16], "n_predicates": 8},
        "predicates": {"sizes": [8, 12], "n_objects": 12},
    },
    "evaluate_every": 2,
    "generator": {"trials": 1, "dimension": 4, "n_factors": 4},
    "protocol": {
        "repetitions": 1,
        "n_walks": 10,
        "budgets": [12, 40],
        "paper_budgets": None,
        "estimators": None,
        "adaptive": [],
        "ablations": None,
    },
    "dask": {"workers": 2, "threads_per_worker": 1},
    # Below any process's footprint: every point exceeds it and the run must fail saying so.
    "memory_ceiling_mib": 1,
    "targets": {"objects": 2.0, "predicates": 1.0},
    "sample_seconds": 0.05,
}


def test_generator_is_deterministic_and_learnable():
    ds, similarity = synthetic_features.generate(32, 16, seed=3, trials=2)
    again, similarity_again = synthetic_features.generate(32, 16, seed=3, trials=2)
    other, _ = synthetic_features.generate(32, 16, seed=4, trials=2)
    pd.testing.assert_frame_equal(ds.labels, again.labels)
    pd.testing.assert_frame_equal(similarity, similarity_again)
    for context, obs in ds.observations.items():
        np.testing.assert_array_equal(obs.features, again.observations[context].features)
    assert not ds.labels["label"].equals(other.labels["label"])
    # The tables ingest makes: 17 enabled contexts of ispy32's 8 behaviors, every predicate
    # known and tested, annotations A(p,b) from the kept annotators.
    contexts = ds.contexts
    assert len(contexts) == 18 and contexts["enabled"].sum() == 17
    assert list(ds.behaviors["behavior"]) == list(synthetic_features.BEHAVIORS)
    assert ds.predicates["known"].all() and ds.predicates["test"].all()
    annotations = ds.behavior_annotations
    assert annotations["n_annotators"].iloc[0] >= 2 and len(annotations) == 16 * 8
    # Labels depend on the features: some context's classifier learns each predicate.
    spec = ClassifierSpec.from_params({"kernel": "linear", "C": 1.0, "gamma": "scale"})
    explored = ds.objects.loc[ds.objects["split"] == EXPLORED, "object"].to_numpy()
    for q in ds.predicates["predicate"][:4]:
        best = max(
            loo_kappa(
                KernelCache(spec, (cube := obs.cube(explored)).reshape(-1, cube.shape[2])),
                label_vector(ds, q, explored),
                cube.shape[1],
            )
            for obs in ds.observations.values()
        )
        assert best > 0.5, q
    # Lexical neighbours share their property: the nearest word of p0000 is of its type.
    nearest = similarity.loc["p0000"].drop("p0000").idxmax()
    assert ds.predicate_types[nearest] == ds.predicate_types["p0000"]


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    pytest.importorskip("distributed")
    folder = tmp_path_factory.mktemp("bench_scale")
    config = folder / "scale.yaml"
    config.write_text(yaml.safe_dump(TINY))
    out, figure = folder / "bench_scale.json", folder / "bench_scale.png"
    run = subprocess.run(
        [sys.executable, "benchmarks/scale.py", "--config", str(config), "--out", str(out), "--figure", str(figure)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env={**os.environ, "GUIDED_EXPLORATION_JOBS": "1"},
    )
    return run, json.loads(out.read_text()), figure


def test_scale_report_structure_and_exponents(tiny_run):
    run, report, figure = tiny_run
    assert figure.stat().st_size > 10_000
    assert set(report["axes"]) == {"objects", "predicates"}
    assert {"cpu_count", "memory_total_mib", "platform", "numpy", "load_average_1min"} <= set(report["machine"])
    sizes = {"objects": "n_objects", "predicates": "n_predicates"}
    for axis, entry in report["axes"].items():
        points = entry["points"]
        assert [p[sizes[axis]] for p in points] == TINY["axes"][axis]["sizes"]
        for p in points:
            assert p["seconds"] > 0 and p["cpu_seconds"] > 0 and p["peak_memory_mib"] > 0
            assert p["n_decisions"] > 0 and p["backend"] == "loky"
        for measure in ("seconds", "cpu_seconds", "peak_memory_mib"):
            expected = linregress(np.log([p[sizes[axis]] for p in points]), np.log([p[measure] for p in points]))
            assert entry["exponents"][measure]["exponent"] == pytest.approx(expected.slope, abs=1e-3)
            assert entry["exponents"][measure]["stderr"] == pytest.approx(expected.stderr, abs=1e-3)
        target = report["targets"][axis]
        assert target["max_exponent"] == TINY["targets"][axis]
        assert target["met"] == (entry["exponents"]["seconds"]["exponent"] <= target["max_exponent"])
    # 12 x 8 lies on both axes and ran once; every second test predicate evaluated.
    assert len(report["points"]) == 3
    assert report["axes"]["objects"]["points"][0] == report["axes"]["predicates"]["points"][0]
    for p in report["points"]:
        assert p["n_evaluated_predicates"] == (p["n_test_predicates"] + 1) // 2


def test_scale_dask_run_is_identical(tiny_run):
    _, report, _ = tiny_run
    dask = report["dask"]
    assert dask["point"] == "16 objects x 8 predicates"
    assert dask["identical_tables"] == {"decisions": True, "scores": True} and dask["identical"] is True
    assert dask["dask_seconds"] > 0 and dask["local_seconds"] > 0
    assert dask["dask_tasks"] > 0, "no task ran on the Dask workers"


def test_scale_fails_over_the_memory_ceiling(tiny_run):
    run, report, _ = tiny_run
    assert run.returncode == 1
    assert "error: 16 objects x 8 predicates (dask) peaked at" in run.stderr
    assert "over the ceiling of 1 MiB (memory_ceiling_mib in scale.yaml)" in run.stderr
    assert report["memory"]["within_ceiling"] is False
    assert not any(p["within_ceiling"] for entry in report["axes"].values() for p in entry["points"])
