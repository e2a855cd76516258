"""The controls with a known answer (guided_exploration.protocols.controls), reduced: a planted
positive the plan must call supported, a null it must not, through the budget protocol's
real functions (real SVMs, real walks) on small synthetic datasets."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

from guided_exploration.common.errors import DataError
from guided_exploration.protocols import controls, controls_report
from guided_exploration.results import plan

ROOT = Path(__file__).resolve().parents[1]
PARAMS = yaml.safe_load((ROOT / "params.yaml").read_text())
# The configured controls at the quick profile's size (fewer walks, one repetition), without
# the random estimator, which no claim reads.
SMALL = replace(controls.Settings.of(PARAMS["controls"], "quick"), estimators=("uniform", "lex", "ba", "ba+lex"))
ESTIMATOR = PARAMS["estimator"]
PLAN = controls.controls_plan(PARAMS["analysis"], SMALL)


def test_plan_claims_are_the_plans_against_uniform():
    declared = {c.a: c for c in plan.load(PARAMS["analysis"]).claims if c.kind == "budget" and c.b == "uniform"}
    assert {c.a for c in PLAN.claims} == set(declared) == {"ba", "ba+lex", "lex"}
    for claim in PLAN.claims:
        assert claim.margin == declared[claim.a].margin
        assert claim.direction == "greater" and claim.levels == SMALL.budgets and claim.family == "controls"


def test_generated_controls_plant_what_they_say():
    ds, similarity, words = controls.generate("positive", 4.0, 3, SMALL)
    again, similarity_again, _ = controls.generate("positive", 4.0, 3, SMALL)
    for context, obs in ds.observations.items():
        np.testing.assert_array_equal(obs.features, again.observations[context].features)
    assert similarity.equals(similarity_again)
    assert set(words) <= set(ds.predicates.loc[ds.predicates["test"], "predicate"])
    labels = ds.labels.pivot(index="object", columns="predicate", values="label")
    width = SMALL.background["dimension"]
    for i, w in enumerate(words):
        planted = ds.notes["controls"]["words"][w]["signal"]
        assert planted == [SMALL.planted_behaviors[i % len(SMALL.planted_behaviors)]]
        # The word's own dimension separates its labels in its behavior's contexts only.
        for context, obs in ds.observations.items():
            x = obs.features[:, width + i]
            y = labels.loc[obs.objects, w].to_numpy()
            gap = abs(x[y > 0].mean() - x[y < 0].mean())
            assert (gap > 2.0) if obs.behavior in planted else (gap < 1.2), (w, context, gap)
        # Its nearest known predicates are its own neighbours, and the annotators mark its behavior.
        nearest = similarity.loc[w].drop(w).nlargest(SMALL.neighbours).index
        assert set(nearest) == {f"{w}_n{j + 1}" for j in range(SMALL.neighbours)}
        scores = ds.behavior_annotations.set_index(["predicate", "behavior"])["score"]
        assert scores[(w, planted[0])] == scores.loc[w].max()
    null, null_similarity, _ = controls.generate("null", 4.0, 3, SMALL)
    for w in words:
        assert null.notes["controls"]["words"][w]["signal"] == sorted(controls.synthetic_features.BEHAVIORS)
        family = [f"{w}_n{j + 1}" for j in range(SMALL.neighbours)]
        assert similarity.loc[w, family].min() > 0.9 and null_similarity.loc[w, family].max() < 0.6


@pytest.fixture(scope="module")
def reduced():
    """Two positive and two null datasets of 8 words each, at the configured strength."""
    tables = {
        kind: [controls.run(kind, SMALL.strength, seed, SMALL, ESTIMATOR) for seed in controls.seeds(SMALL, kind)]
        for kind in controls.KINDS
    }
    return {kind: controls.assess(parts, PLAN) for kind, parts in tables.items()}


def test_positive_control_is_detected(reduced):
    positive = reduced["positive"]
    assert positive["n_words"] == 2 * SMALL.words
    verdicts = {c["contrast"]: c["verdict"] for c in positive["claims"]}
    assert verdicts == {"ba - uniform": "supported", "ba+lex - uniform": "supported", "lex - uniform": "supported"}, (
        verdicts
    )
    assert controls.passed(positive, "positive")
    for c in positive["claims"]:
        assert c["estimate"] > 0.1 and c["ci_low"] > 0 and c["p_holm"] <= 0.05
    # Uniform never reads the planted behaviors at these budgets: it learns nothing.
    assert max(positive["means"]["uniform"].values()) < 0.1


def test_null_control_is_not_detected(reduced):
    null = reduced["null"]
    assert null["n_words"] == 2 * SMALL.words
    for c in null["claims"]:
        assert c["verdict"] not in (plan.SUPPORTED, plan.CONTRADICTED), c
        assert c["ci_low"] <= 0 <= c["ci_high"] and abs(c["estimate"]) < c["margin"], c
    # At this size lex reads what uniform reads on most words: shown equivalent.
    lex = next(c for c in null["claims"] if c["contrast"] == "lex - uniform")
    assert lex["verdict"] == plan.equivalent(lex["margin"])


def test_report_files(reduced, tmp_path):
    curve = [
        {"strength": x, "seed": s, "claims": reduced["positive" if x else "null"]["claims"]}
        for x in (0.0, 4.0)
        for s in (0, 1)
    ]
    report = {
        kind: {
            **reduced[kind],
            "strength": SMALL.strength,
            "datasets": [0, 1],
            "expected": controls.EXPECTED[kind],
            "passed": controls.passed(reduced[kind], kind),
        }
        for kind in controls.KINDS
    }
    report["curve"] = {"points": curve, "summary": controls.curve_summary(curve, 0.95)}
    report["settings"] = {
        "budgets": [22.0, 44.0],
        "words_per_dataset": 8,
        "objects": 32,
        "trials": 1,
        "repetitions": 1,
        "alpha": 0.05,
        "margins": {"ba": 0.05, "ba+lex": 0.05, "lex": 0.05},
        "datasets": 4,
    }
    summary = {(r["strength"], r["contrast"]): r for r in report["curve"]["summary"]}
    assert summary[(4.0, "ba - uniform")]["share_supported"] == 1.0
    assert summary[(0.0, "ba - uniform")]["share_supported"] == 0.0
    for r in summary.values():
        assert 0.0 <= r["share_ci_low"] <= r["share_supported"] <= r["share_ci_high"] <= 1.0
    figure = tmp_path / "controls_power.png"
    controls_report.power_figure(report, figure)
    assert figure.stat().st_size > 20_000
    text = controls_report.markdown(report)
    assert "## Planted positive: every claim must come out `supported` (as expected)" in text
    assert "| ba - uniform |" in text


def test_quick_profile_reduces_the_controls():
    paper, quick = controls.Settings.of(PARAMS["controls"]), controls.Settings.of(PARAMS["controls"], "quick")
    assert quick.replicates == {"positive": 2, "null": 2} and quick.repetitions == 1 and quick.n_walks == 40
    assert paper.replicates == {"positive": 3, "null": 12} and paper.strength == quick.strength == SMALL.strength
    assert len(controls.curve_seeds(paper)) == 5 and paper.curve["strengths"] == [0.0, 1.0, 2.0, 3.0, 4.0]


def test_bad_settings_are_named():
    config = {**PARAMS["controls"], "planted_behaviors": ["press", "juggle"]}
    with pytest.raises(DataError, match="planted_behaviors"):
        controls.Settings.of(config)
    config = {k: v for k, v in PARAMS["controls"].items() if k != "budgets"}
    with pytest.raises(DataError, match="controls.budgets is missing"):
        controls.Settings.of(config)
