"""Repeated seeded O_E / O_U splits and the tight-budget sweep (issue 21, power): the
split generator (seeded, disjoint, covering, the fixed split's sizes, the same for the
same seed whatever the count), each split's known and test predicates by the >= 2 / >= 2
rule on its own O_E and O_U, a reduced repeated-split run (2 splits, 1 repetition, 2
predicates, real data) through the protocol's stage functions, and the sweep's budgets
below 108 s reaching metrics.json. No data/processed: a fresh fetch, written to a
temporary folder."""

from __future__ import annotations

import copy

import numpy as np
import pandas as pd
import pytest

from guided_exploration import datasets, protocols
from guided_exploration.common.errors import DataError
from guided_exploration.common.io import write_parquet
from guided_exploration.datasets import EXPLORED
from guided_exploration.embedding import similarity
from guided_exploration.embedding import vectors as embeddings
from guided_exploration.protocols import splits
from guided_exploration.protocols.budget import contexts as budget_contexts
from guided_exploration.protocols.budget import evaluate as budget_evaluate
from guided_exploration.protocols.budget import policies as budget_policies
from guided_exploration.protocols.budget import report as budget_report
from guided_exploration.protocols.budget import setup as budget_setup
from guided_exploration.protocols.budget import surrogate as budget_surrogate
from guided_exploration.results import claims


def test_splits_are_seeded_disjoint_and_cover_the_objects():
    objects = np.arange(32)
    drawn = splits.draw(objects, 16, 10, seed=0)
    assert [s.index for s in drawn] == list(range(10))
    for s in drawn:
        assert len(s.explored) == len(s.unexplored) == 16
        assert not set(s.explored) & set(s.unexplored)
        assert sorted([*s.explored, *s.unexplored]) == list(objects)
    # Ten different splits, each the same again for the same seed and whatever the count.
    assert len({tuple(s.explored) for s in drawn}) == 10
    again = splits.draw(objects[::-1], 16, 3, seed=0)
    assert all(np.array_equal(a.explored, b.explored) and a.seed == b.seed for a, b in zip(again, drawn))
    other = splits.draw(objects, 16, 10, seed=1)
    assert all(not np.array_equal(a.explored, b.explored) for a, b in zip(other, drawn))
    assert len({s.seed for s in drawn}) == 10
    with pytest.raises(ValueError, match="n_explored"):
        splits.draw(objects, 32, 1, seed=0)


@pytest.mark.parametrize("bad", [{"count": 0}, {"count": 2, "seed": -1}, {"count": 2.5}, {"count": 2, "draws": 3}, [2]])
def test_a_bad_splits_setting_names_the_key(bad):
    with pytest.raises(DataError, match=r"protocol\.exp2_splits\.splits"):
        splits.check(bad, "protocol.exp2_splits")


def test_each_split_has_its_own_known_and_test_predicates(ispy32):
    labels = ispy32.labels.pivot(index="predicate", columns="object", values="label")
    tests = []
    for split in splits.draw(ispy32.objects["object"], 16, 3, seed=0):
        setup = budget_setup.Setup.of(ispy32, split=split)
        assert np.array_equal(setup.explored, split.explored) and np.array_equal(setup.unexplored, split.unexplored)
        for objects, chosen in ((split.explored, setup.known), (split.unexplored, setup.test)):
            part = labels[objects]
            rule = ((part > 0).sum(axis=1) >= 2) & ((part < 0).sum(axis=1) >= 2)
            assert sorted(chosen) == sorted(rule[rule].index)
        tests.append(set(setup.test))
    fixed = budget_setup.Setup.of(ispy32)
    assert len(fixed.known) == 61 and len(fixed.test) == 48
    assert len({frozenset(t) for t in tests}) > 1  # the splits differ in their test predicates
    # A listed predicate that is not a test predicate of a split is left out of that split only.
    rare = next(p for p in labels.index if any(p not in t for t in tests) and any(p in t for t in tests))
    by_split = [
        budget_setup.Setup.of(ispy32, [rare], split=s).test
        for s in splits.draw(ispy32.objects["object"], 16, 3, seed=0)
    ]
    assert by_split == [[rare] if rare in t else [] for t in tests]
    with pytest.raises(DataError, match=r"'nosuchword' is not a test predicate"):
        budget_setup.Setup.of(ispy32, ["nosuchword"], split=splits.draw(ispy32.objects["object"], 16, 1, seed=0)[0])


@pytest.fixture()
def workspace(tmp_path, monkeypatch, ispy32):
    """A folder with the ingested ispy32 and its glove50 similarity, as the stages find them."""
    monkeypatch.chdir(tmp_path)
    datasets.write(ispy32, tmp_path / "data" / "processed" / "ispy32")
    predicates = list(ispy32.predicates["predicate"])
    vectors, _ = embeddings.predicate_vectors(
        embeddings.load_backend({"backend": "glove50"}, words=predicates), predicates
    )
    write_parquet(
        similarity.similarity_table(similarity.poscos_matrix(vectors, predicates)),
        tmp_path / "data" / "processed" / "embedding" / "ispy32" / "similarity.parquet",
    )
    return tmp_path


def run_stages(protocol) -> tuple[dict, dict[str, pd.DataFrame]]:
    """contexts, surrogate, policies, evaluate and report, as the stage scripts call them."""
    contexts = budget_contexts.run(protocol, 2)
    surrogate = budget_surrogate.run(protocol, contexts)
    policies = budget_policies.run(protocol, surrogate, 2)
    results = budget_evaluate.run(protocol, contexts, policies, 2)
    scores, per_predicate = results["scores"], results["per_predicate"]
    metrics, extra, _ = budget_report.run(protocol, per_predicate)
    tables = {
        "contexts": contexts["reliability"],
        "heldout": contexts["heldout"],
        "values": surrogate["behavior_values"],
        "policies": policies,
        "decisions": results["decisions"],
        "scores": scores,
        "per_predicate": per_predicate,
    }
    return metrics, tables | {"extra": extra}


def test_repeated_splits_run_every_stage_per_split(workspace, params):
    """The quick profile of exp2_splits (2 splits, 1 repetition, heavy and red), through
    the protocol's stage functions: every table carries the split, each split has its own
    test predicates, a predicate is averaged over the splits where it is one, and
    metrics.json counts the splits and the (predicate, split) pairs."""
    config = {**params, "profile": "quick"}
    protocol = protocols.load("exp2_splits", config)
    assert [s.index for s, _, _ in protocol.splits] == [0, 1]
    metrics, tables = run_stages(protocol)
    for name in ("contexts", "heldout", "values", "policies", "decisions", "scores"):
        assert sorted(tables[name]["split"].unique()) == [0, 1], name
    tests = {s.index: set(setup.test) for s, setup, _ in protocol.splits}
    scored = tables["scores"].groupby("split")["predicate"].unique()
    assert {i: set(p) for i, p in scored.items()} == tests
    # Each split's known predicates are the ones its own O_E allows, and differ between splits.
    known = tables["contexts"][tables["contexts"]["objects"] == EXPLORED].groupby("split")["predicate"].unique()
    assert {i: sorted(p) for i, p in known.items()} == {s.index: sorted(setup.known) for s, setup, _ in protocol.splits}
    assert set(known[0]) != set(known[1])
    # The held-out weights are over each split's own O_U.
    heldout = tables["heldout"].groupby("split")["object"].unique()
    assert {i: sorted(o) for i, o in heldout.items()} == {s.index: sorted(s.unexplored) for s, _, _ in protocol.splits}
    per_predicate = tables["per_predicate"]
    assert "split" not in per_predicate and not per_predicate.duplicated(["estimator", "budget", "predicate"]).any()
    expected = {q: sum(q in t for t in tests.values()) for q in ("heavy", "red")}
    got = per_predicate[per_predicate["estimator"] == "uniform"].groupby("predicate")["splits"].max().to_dict()
    assert got == {q: n for q, n in expected.items() if n}
    # The averaged kappa is the mean of the per-split kappas (one repetition each).
    s = tables["scores"]
    cell = s[(s["estimator"] == "ba") & (s["budget"] == 108.0)].groupby("predicate")["kappa"].mean()
    row = per_predicate[(per_predicate["estimator"] == "ba") & (per_predicate["budget"] == 108.0)].set_index(
        "predicate"
    )["kappa"]
    assert row.to_dict() == pytest.approx(cell.to_dict())
    pairs = sum(expected.values())
    assert metrics["uniform"]["108"]["splits"] == 2 and metrics["uniform"]["108"]["predicate_splits"] == pairs
    assert metrics["uniform"]["20"]["predicate_splits"] == pairs  # tight budgets too
    assert tables["extra"]["splits"] == {
        "drawn": 2,
        "seed": 0,
        "count": 2,
        "test_predicates": {str(i): len(t) for i, t in tests.items()},
    }
    # Up to 20 s, only look fits: one policy for every estimator.
    tight = tables["policies"][tables["policies"]["budget"] == 20.0]
    assert set(tight["policy"].astype(str)) == {"look,look,look,look,look"}
    # Each split draws with its own seed: the random estimator's weights differ between splits.
    values = tables["values"]
    random = values[(values["estimator"] == "random") & (values["predicate"].isin(tests[0] & tests[1]))]
    if not random.empty:
        by = random.pivot_table(index=["predicate", "behavior"], columns="split", values="value")
        assert not np.allclose(by[0], by[1])


def test_the_sweep_reaches_metrics_below_108_seconds(workspace, params):
    """exp2 reduced (2 predicates, 1 repetition, the ablations and adaptive rules kept): the
    tight budgets are in metrics.json; the ablation variants and the adaptive rules run
    at the paper's budgets only; Figure 8's series and the claims keep the paper's budgets."""
    config = copy.deepcopy(params)
    exp2 = config["protocol"]["exp2"]
    exp2.update(
        predicates=["heavy", "red"],
        repetitions=1,
        n_walks=20,
        estimators=["uniform", "lex", "ba", "ba+lex", "random"],
        budgets=[5, 10, 40, 108, 212],
        paper_budgets=[108, 212],
        ablations={
            "reference": "lex",
            "estimators": ["lex"],
            "variants": {"no_preconditions": {"preconditions": False}},
        },
    )
    config["protocol"] = {"exp2": exp2}
    protocol = protocols.load("exp2", config)
    contexts = budget_contexts.run(protocol, 2)
    policies = budget_policies.run(protocol, budget_surrogate.run(protocol, contexts), 2)
    base = policies[policies["variant"] == budget_setup.BASE]
    assert sorted(base["budget"].unique()) == [5.0, 10.0, 40.0, 108.0, 212.0]
    assert sorted(policies.loc[policies["variant"] == "no_preconditions", "budget"].unique()) == [108.0, 212.0]
    # At 5 and 10 s only look fits (0.8 s, five uses): the same 4 s for every estimator.
    assert set(base.loc[base["budget"] < 20, "seconds"].round(6)) == {4.0}
    at40 = base[base["budget"] == 40.0]
    assert at40["seconds"].max() <= 40 and (at40["seconds"] > 20).any()
    results = budget_evaluate.run(protocol, contexts, policies, 2)
    assert sorted(results["adaptive"]["budget"].unique()) == [108.0, 212.0]
    metrics, extra, _ = budget_report.run(protocol, results["per_predicate"])
    assert {"5", "10", "40", "108", "212"} <= set(metrics["ba"])
    # Below 20 s every estimator explores alike, so its kappa is uniform's.
    for name in ("lex", "ba", "ba+lex", "random"):
        assert metrics[name]["5"]["kappa"] == metrics["uniform"]["5"]["kappa"] == metrics[name]["10"]["kappa"]
    assert extra["paper_budgets"] == [108.0, 212.0]
    assert sorted(p.name for p in protocol.figures.glob("*.png")) == [
        "differences_vs_uniform.png",
        "kappa_by_budget.png",
        "kappa_by_budget_others.png",
    ]


def test_a_split_protocol_is_told_apart_in_the_claims_table():
    """exp2 and exp2_splits share (fidelity, classifier): the design keeps their rows apart."""
    assert (
        claims._setting({"fidelity": "paper", "classifier": "reference", "design": "10 splits"})
        == "paper, reference, 10 splits"
    )
    assert claims._setting({"fidelity": "paper", "classifier": "reference"}) == "paper, reference"


def test_paper_budgets_must_be_among_the_budgets(params):
    exp2 = {**params["protocol"]["exp2"], "paper_budgets": [108, 999]}
    with pytest.raises(
        DataError, match=r"protocol\.exp2\.paper_budgets must be a list of budgets of protocol\.exp2\.budgets"
    ):
        protocols.load("exp2", {**params, "protocol": {"exp2": exp2}})
    splits_ = {**params["protocol"]["exp2_splits"], "splits": {"count": 0}}
    with pytest.raises(DataError, match=r"protocol\.exp2_splits\.splits\.count must be an integer >= 1"):
        protocols.load("exp2_splits", {**params, "protocol": {"exp2_splits": splits_}})
