"""The classifier options and the Exp 2 classifier study on the real data (a fresh
fetch): the fast path (KernelCache) predicts as the reference Pipeline for every study
candidate and the chosen option, the fast evaluator decides as the per-trial reference
under the chosen option (its combination included), the study's choice never reads O_U,
a bad classifier config names its key, and reports/exp2/classifiers.json has its schema."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from guided_exploration.common.errors import DataError
from guided_exploration.datasets import UNEXPLORED
from guided_exploration.method.classifiers import ClassifierSpec, KernelCache, fit_predict
from guided_exploration.method.evaluation import reference_decisions
from guided_exploration.method.reliability import label_vector, observation_rows
from guided_exploration.protocols import classifier_study
from guided_exploration.protocols.budget import evaluate as exp2_evaluate
from guided_exploration.protocols.budget import setup as exp2_setup

ROOT = Path(__file__).resolve().parents[1]
REPORT = ROOT / "reports" / "exp2" / "classifiers.json"


def candidate_specs(params) -> dict[str, ClassifierSpec]:
    specs, _ = classifier_study.parse_study(params["classifier_study"]["exp2"])
    specs["protocol.exp2_chosen"] = ClassifierSpec.from_params(chosen_protocol(params)["classifier"])
    return specs


def chosen_protocol(params) -> dict:
    """exp2_balanced: Exp 2 under the study's choice (exp2_authors_balanced: the same, authors' mode)."""
    protocols = params["protocol"]
    assert protocols["exp2_balanced"]["classifier"] == protocols["exp2_authors_balanced"]["classifier"]
    return protocols["exp2_balanced"]


@pytest.fixture(scope="module")
def setup(ispy32) -> exp2_setup.Setup:
    return exp2_setup.Setup.of(ispy32, ["heavy"])


@pytest.mark.parametrize("context", ["drop__audio", "look__color", "look__fc7"])
def test_fast_path_predicts_as_the_reference_pipeline(ispy32, setup, params, context):
    """Every candidate option: leave-one-object-out and leave-two-out folds on O_E, with
    all observations and with 2, for a known predicate; predictions identical."""
    cube = ispy32.observations[context].cube(setup.explored)
    n_objects, n_trials, d = cube.shape
    X = cube.reshape(-1, d)
    labels = label_vector(ispy32, setup.known[0], setup.explored)
    for name, spec in candidate_specs(params).items():
        cache = KernelCache(spec, X)
        slow = spec.model != "svc"
        for n in (n_trials,) if slow else (n_trials, 2):
            rows = observation_rows((n_objects, n_trials), n)
            held = [(0,), (7,), (0, 1)] if slow else [(o,) for o in range(n_objects)] + [(0, 1), (2, 9)]
            for out in held:
                keep = np.setdiff1d(np.arange(n_objects), out)
                train, test = rows[keep].ravel(), rows[list(out)].ravel()
                y = np.repeat(labels[keep], n)
                fast = cache.fit_predict(train, y, test)
                reference = fit_predict(spec, X[train], y, X[test])
                np.testing.assert_array_equal(fast, reference, err_msg=f"{name} on {context}, n={n}, held out {out}")


def test_predict_each_is_each_predicates_own_fit(ispy32, setup, params):
    """KernelCache.predict_each: for every row of labels (repeated rows, a single-class row,
    a single row), the predictions of that predicate's own fit, for each candidate."""
    cube = ispy32.observations["look__color"].cube(setup.explored)
    n_objects, n_trials, d = cube.shape
    X = cube.reshape(-1, d)
    known = np.stack([label_vector(ispy32, q, setup.explored) for q in setup.known[:6]])
    labels = np.vstack([known, known[[0, 3]], np.ones((1, n_objects), dtype=known.dtype)])
    rows = observation_rows((n_objects, n_trials), 2)
    keep = np.arange(1, n_objects)
    train, test = rows[keep].ravel(), rows[0]
    for name, spec in candidate_specs(params).items():
        cache = KernelCache(spec, X)
        each = cache.predict_each(train, test, labels[:, keep], 2)
        for p, row in enumerate(labels[:, keep]):
            np.testing.assert_array_equal(each[p], cache.fit_predict(train, np.repeat(row, 2), test), err_msg=name)
        one = cache.predict_each(train, test, labels[:1, keep], 2)
        np.testing.assert_array_equal(one, each[:1])
    assert (each[-1] == 1).all() and len({r.tobytes() for r in labels}) < len(labels)


def test_fast_evaluator_decides_as_the_reference_under_the_chosen_option(ispy32, setup, params):
    protocol = chosen_protocol(params)
    spec = ClassifierSpec.from_params(protocol["classifier"])
    rng = np.random.default_rng(0)
    behaviors = setup.behaviors
    # Two policies per object, drawn at random over the behaviors (use counts 0..5).
    rows = []
    for r in range(2):
        for o in setup.unexplored:
            counts = rng.integers(0, 3, len(behaviors))
            policy = ",".join(b for b, c in zip(behaviors, counts) for _ in range(c))
            rows.append(
                {
                    "estimator": "random",
                    "budget": 0.0,
                    "predicate": "heavy",
                    "repetition": r,
                    "object": o,
                    "policy": policy,
                    **{f"n_{b}": c for b, c in zip(behaviors, counts)},
                }
            )
    policies = pd.DataFrame(rows)
    fast = (
        exp2_evaluate.evaluate(setup, policies, spec, jobs=1, majority=False)
        .set_index(["repetition", "object"])["decision"]
        .sort_index()
    )
    labels = label_vector(ispy32, "heavy", setup.unexplored)
    expected = []
    for r, part in policies.groupby("repetition"):
        chosen = [tuple(p.split(",")) if p else () for p in part["policy"]]
        decided = reference_decisions(setup.cubes(), labels, dict(setup.context_behavior), chosen, spec)
        expected.append(pd.Series(decided, index=pd.MultiIndex.from_arrays([[r] * len(decided), setup.unexplored])))
    np.testing.assert_array_equal(fast.to_numpy(), pd.concat(expected).sort_index().to_numpy())


def scrambled_unexplored(ds):
    """The dataset with O_U's features replaced by noise and O_U's labels flipped."""
    rng = np.random.default_rng(1)
    unexplored = ds.objects.loc[ds.objects["split"] == UNEXPLORED, "object"].to_numpy()
    observations = {}
    for c, obs in ds.observations.items():
        features = obs.features.copy()
        rows = np.isin(obs.objects, unexplored)
        features[rows] = rng.normal(size=(rows.sum(), features.shape[1])) * features.std() + features.mean()
        observations[c] = dataclasses.replace(obs, features=features)
    labels = ds.labels.copy()
    flip = labels["object"].isin(unexplored)
    labels.loc[flip, "label"] = -labels.loc[flip, "label"]
    return dataclasses.replace(ds, observations=observations, labels=labels)


def test_the_choice_never_reads_the_unexplored_objects(ispy32, params):
    config = dict(params["classifier_study"]["exp2"])
    config["candidates"] = {k: config["candidates"][k] for k in ("reference", "linear_std_balanced")}
    config["context_only"] = []
    original = exp2_setup.Setup.of(ispy32, ["heavy"])
    config["known"] = original.known[:3]
    results, _ = classifier_study.run_study(ispy32, original, config, jobs=2)
    scrambled_ds = scrambled_unexplored(ispy32)
    scrambled = exp2_setup.Setup.of(scrambled_ds, ["heavy"])
    assert scrambled.known[:3] == original.known[:3]
    again, _ = classifier_study.run_study(scrambled_ds, scrambled, config, jobs=2)
    assert {n: r["selection_score"] for n, r in results.items()} == {n: r["selection_score"] for n, r in again.items()}
    assert {n: r["known_context_kappa_median"] for n, r in results.items()} == {
        n: r["known_context_kappa_median"] for n, r in again.items()
    }
    assert [n for n, r in results.items() if r["chosen"]] == [n for n, r in again.items() if r["chosen"]]
    # The ceiling does read O_U: scrambling it changes the ceilings.
    assert {n: r["ceiling"] for n, r in results.items()} != {n: r["ceiling"] for n, r in again.items()}


@pytest.mark.parametrize(
    ("config", "key"),
    [
        ({"model": "forest"}, "classifier.model"),
        ({"kernel": "poly"}, "classifier.kernel"),
        ({"scale": "minmax"}, "classifier.scale"),
        ({"class_weight": "auto"}, "classifier.class_weight"),
        ({"C": 0}, "classifier.C"),
        ({"C": "one"}, "classifier.C"),
        ({"gamma": -1}, "classifier.gamma"),
        ({"combine": "vote"}, "classifier.combine"),
        ({"combine": "power"}, "classifier.combine_param"),
        ({"combine": "top", "combine_param": 1.5}, "classifier.combine_param"),
        ({"combine": "eq1", "combine_param": 2}, "classifier.combine_param"),
        ({"model": "logreg", "kernel": "rbf"}, "classifier.kernel"),
        ({"kernal": "linear"}, "classifier.kernal"),
    ],
)
def test_a_bad_classifier_config_names_its_key(config, key):
    with pytest.raises(DataError, match=key.replace(".", r"\.")):
        ClassifierSpec.from_params(config)


def test_every_conf_classifier_option_parses():
    for path in sorted((ROOT / "conf" / "classifier").glob("*.yaml")):
        ClassifierSpec.from_params(yaml.safe_load(path.read_text()), where=path.stem)


def test_classifiers_json_schema(params):
    results = json.loads(REPORT.read_text())
    specs, combines = classifier_study.parse_study(params["classifier_study"]["exp2"])
    context_only = set(params["classifier_study"]["exp2"].get("context_only") or ())
    assert set(r["classifier"] for r in results.values()) == set(specs)
    chosen = [n for n, r in results.items() if r["chosen"]]
    assert len(chosen) == 1
    scored = {n: r for n, r in results.items() if r["selection_score"] is not None}
    assert len(scored) == (len(specs) - len(context_only)) * len(combines)
    assert results[chosen[0]]["selection_score"] == max(r["selection_score"] for r in scored.values())
    for name, r in results.items():
        assert isinstance(r["chosen"], bool)
        assert (
            -1 <= r["known_context_kappa_q1"] <= r["known_context_kappa_median"] <= r["known_context_kappa_q3"] <= 1
        ), name
        if r["classifier"] in context_only:
            assert r["ceiling"] is None and r["selection_score"] is None
        else:
            assert -1 <= r["ceiling"] <= 1 and -1 <= r["selection_score"] <= 1
            assert r["ceiling_reference"] >= r["ceiling"] - 1e-9
        assert r["n_known_predicates"] == 61
    # The protocol entry runs Exp 2 under the chosen candidate.
    chosen_params = results[chosen[0]]["params"]
    spec = ClassifierSpec.from_params(chosen_protocol(params)["classifier"])
    assert dataclasses.asdict(spec) == chosen_params
