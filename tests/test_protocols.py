"""The protocol engine's interface: kinds register themselves, estimators say what they
need, a protocol runs the estimators its dataset supports and says which it skips, the
quick profile reduces a protocol, and a missing dataset is named with its command."""

from __future__ import annotations

import pytest

from guided_exploration import datasets, protocols
from guided_exploration.common.errors import DataError
from guided_exploration.method import surrogate
from guided_exploration.protocols.base import PROTOCOLS, TRIAL


def test_kinds_and_their_vocabulary():
    assert sorted(protocols.KINDS) == ["budget", "count"]
    assert TRIAL == ["estimator", "budget", "predicate", "repetition"]
    assert protocols.KINDS["budget"].cell_label().format(estimator="lex", budget=108) == "lex @ 108 s"
    assert protocols.KINDS["count"].cell_label().format(estimator="lex", budget=3) == "lex @ N=3"


def test_estimators_describe_themselves():
    assert surrogate.needing("annotations") == ["ba", "ba+lex"]
    assert surrogate.needing("similarity") == ["lex", "ba+lex", "lex_all", "text+lex"]
    assert surrogate.needing("norms") == ["norms"] and surrogate.needing("descriptions") == ["text", "text+lex"]
    assert sorted(surrogate.needing("labels")) == ["oracle", "oracle_upper"]
    lex = surrogate.build("lex", {"k": 5, "ties": "isclose", "share": False, "epsilon": 0.1})
    assert (lex.k, lex.ties) == (5, "isclose")
    assert surrogate.build("ba", {"k": 5, "share": False}).share is False


def test_quick_profile_overrides_a_protocol(params):
    assert protocols.protocol_config("exp2", params)["repetitions"] == 100
    quick = protocols.protocol_config("exp2", {**params, "profile": "quick"})
    assert (
        quick["repetitions"] == 3
        and quick["predicates"] == ["heavy", "red", "empty", "tall"]
        and "profiles" not in quick
    )
    assert protocols.protocol_config("exp1", {**params, "profile": "quick"})["repetitions"] == 3


def test_one_profile_rule_for_protocols_fit_sets_and_controls(params):
    """A protocol, a fit set and the controls read ``-S profile=<name>`` by the same rule
    (common/profiles.py): the section's keys, then its ``profiles.<name>`` over them."""
    from guided_exploration.common.profiles import with_profile
    from guided_exploration.protocols import controls
    from guided_exploration.protocols.budget.fits import fit_set_config

    section = {"a": 1, "b": 2, "profiles": {"quick": {"b": 3}, "paper": {"a": 0}}}
    assert with_profile(section, "quick") == {"a": 1, "b": 3}
    assert with_profile(section, None) == with_profile(section, "paper") == {"a": 0, "b": 2}
    assert with_profile(section, "other") == {"a": 1, "b": 2} and "profiles" in section
    quick = {**params, "profile": "quick"}
    for config, section in (
        (fit_set_config("ispy32_linear", quick), params["fits"]["ispy32_linear"]),
        (protocols.protocol_config("exp2", quick), params["protocol"]["exp2"]),
    ):
        assert config == with_profile(section, "quick") != with_profile(section, "paper")
    settings = controls.Settings.of(params["controls"], "quick")
    assert settings.repetitions == with_profile(params["controls"], "quick")["repetitions"]


def test_a_dataset_without_annotations_skips_ba_and_says_so(tmp_path, monkeypatch, params, icra2014):
    monkeypatch.chdir(tmp_path)
    ingest = "pipelines/ingest/dvc.yaml:ingest@icra2014"
    with pytest.raises(DataError, match=rf"dataset 'icra2014' is not ingested yet: run `dvc repro {ingest}`"):
        protocols.load("exp1", params)
    datasets.write(icra2014, tmp_path / "data" / "processed" / "icra2014")
    exp1 = protocols.load("exp1", params)
    assert exp1.kind == "count" and exp1.out == PROTOCOLS / "exp1"
    assert exp1.estimators == ["uniform", "lex", "oracle", "oracle_upper", "random"]
    assert exp1.skipped == {
        "ba": "icra2014 has no behavior annotations",
        "ba+lex": "icra2014 has no behavior annotations",
    }
    assert "Not run: `ba` (icra2014 has no behavior annotations)" in exp1.skipped_markdown()
    with pytest.raises(DataError, match=r"no protocol 'exp9'"):
        protocols.load("exp9", params)
    with pytest.raises(DataError, match=r"dataset 'custom' is not selected .*-S dataset=custom"):
        protocols.load("exp1", {**params, "protocol": {"exp1": {**params["protocol"]["exp1"], "dataset": "custom"}}})


def test_budgets_default_to_the_paper_rule(tmp_path, monkeypatch, params, ispy32):
    monkeypatch.chdir(tmp_path)
    datasets.write(ispy32, tmp_path / "data" / "processed" / "ispy32")
    config = {**params["protocol"]["exp2"], "budgets": None}
    exp2 = protocols.load("exp2", {**params, "protocol": {"exp2": config}})
    total = float(ispy32.behaviors["seconds"].sum())
    assert exp2.budgets == pytest.approx([total, 2 * total, 3 * total])
    # exp2 names its own estimators (protocol.exp2.estimators); without the embed stage's
    # description similarity the text estimators are skipped, and said.
    named = params["protocol"]["exp2"]["estimators"]
    assert exp2.estimators == [e for e in named if e not in ("text", "text+lex")]
    assert sorted(exp2.skipped) == ["text", "text+lex"] and "descriptions" in exp2.skipped["text"]
    assert {"norms", "prior", "lex_all"} <= set(exp2.estimators)
