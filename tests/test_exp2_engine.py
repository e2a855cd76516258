"""The Exp 2 engine on the real data (a fresh fetch, never data/processed): the fast
evaluator decides as the per-trial reference does, with the same margins (Eq. 1 votes), the worker count and the joblib
backend (loky, Dask) do not change a score, and a budget below the cheapest behavior
gives empty policies and negative decisions, the oracle's weights are the evaluator's
nested ones with full exploration, and the authors' fidelity mode decides alike in both
evaluators. A tiny profile: 2 test predicates, 2 repetitions; lex and ba+lex use the
glove50 similarity."""

from __future__ import annotations

import joblib
import numpy as np
import pandas as pd
import pytest
from joblib import Parallel, delayed

from guided_exploration.common.io import write_parquet
from guided_exploration.common.parallel import n_jobs
from guided_exploration.common.seeding import task_rng
from guided_exploration.datasets import UNEXPLORED
from guided_exploration.embedding import similarity
from guided_exploration.embedding import vectors as embeddings
from guided_exploration.method import policies as policies_method
from guided_exploration.method.classifiers import ClassifierSpec
from guided_exploration.method.evaluation import fold_tables, heldout_counts, reference_decisions, reference_votes
from guided_exploration.method.policies import choose_policies_counted
from guided_exploration.method.reliability import behavior_kappas, label_vector, reliability_weights, with_weights
from guided_exploration.method.surrogate import values as exp2_values
from guided_exploration.protocols.budget import contexts as exp2_contexts
from guided_exploration.protocols.budget import evaluate as exp2_evaluate
from guided_exploration.protocols.budget import policies as exp2_policies
from guided_exploration.protocols.budget import setup as exp2_setup
from guided_exploration.protocols.fidelity import Fidelity
from tests.helpers import categorical

PREDICATES = ["heavy", "red"]
ESTIMATORS = ["uniform", "lex", "ba", "ba+lex", "oracle", "oracle_upper", "random"]
REPETITIONS = 2
BUDGETS = [108.0, 316.0]
TRIAL = ["estimator", "budget", "predicate", "repetition"]


@pytest.fixture(scope="module")
def config(params) -> dict:
    protocol = params["protocol"]["exp2"]
    classifier = protocol.get("classifier") or params["classifier"]
    return {
        "spec": ClassifierSpec.from_params(classifier),
        "seed": int(params["seed"]),
        "n_walks": int(protocol["n_walks"]),
        "k": params["estimator"]["k"],
        "epsilon": params["estimator"]["epsilon"],
        "value": params["estimator"]["value"],
    }


@pytest.fixture(scope="module")
def setup(ispy32) -> exp2_setup.Setup:
    return exp2_setup.Setup.of(ispy32, PREDICATES)


@pytest.fixture(scope="module")
def weights(setup, config) -> pd.DataFrame:
    """Every known predicate on O_E (lex needs them all), the two test predicates on O_U."""
    return exp2_contexts.context_weights(setup, config["spec"], jobs=2)


@pytest.fixture(scope="module")
def heldout(setup, config) -> pd.DataFrame:
    return exp2_contexts.heldout_weights(setup, config["spec"], jobs=2)


@pytest.fixture(scope="module")
def poscos(ispy32) -> pd.DataFrame:
    predicates = list(ispy32.predicates["predicate"])
    vectors, _ = embeddings.predicate_vectors(
        embeddings.load_backend({"backend": "glove50"}, words=predicates), predicates
    )
    return similarity.poscos_matrix(vectors, predicates)


@pytest.fixture(scope="module")
def values(setup, weights, heldout, poscos, config) -> pd.DataFrame:
    _, behavior_values = exp2_values.surrogate_values(
        setup,
        weights,
        poscos,
        ESTIMATORS,
        config["k"],
        config["epsilon"],
        config["value"],
        REPETITIONS,
        config["seed"],
        heldout,
    )
    return behavior_values


def run_profile(setup, values, config, jobs: int) -> pd.DataFrame:
    """Policies, decisions and per-repetition scores of the tiny profile."""
    policies = exp2_policies.sample_policies(
        setup, values, BUDGETS, REPETITIONS, config["n_walks"], config["seed"], jobs
    )
    return exp2_evaluate.scores(exp2_evaluate.evaluate(setup, policies, config["spec"], jobs, majority=False))


@pytest.fixture(scope="module")
def default_scores(setup, values, config) -> pd.DataFrame:
    return run_profile(setup, values, config, jobs=2)


def reference(setup: exp2_setup.Setup, policies: pd.DataFrame, spec: ClassifierSpec, jobs: int) -> pd.DataFrame:
    """evaluation.reference_votes trial by trial (every classifier from raw features), and
    the decisions they are the signs of."""
    cubes, context_behavior = setup.cubes(), dict(setup.context_behavior)
    trials = []
    for key, part in policies.groupby(TRIAL, observed=True):
        part = part.set_index("object").loc[setup.unexplored]
        trials.append((key, [tuple(p.split(",")) if p else () for p in part["policy"]]))
    votes = Parallel(n_jobs=jobs)(
        delayed(reference_votes)(
            cubes, label_vector(setup.ds, key[2], setup.unexplored), context_behavior, chosen, spec
        )
        for key, chosen in trials
    )
    return pd.concat(
        [
            pd.DataFrame(
                dict(zip(TRIAL, key)) | {"object": setup.unexplored, "decision": np.where(v > 0, 1, -1), "margin": v}
            )
            for (key, _), v in zip(trials, votes)
        ],
        ignore_index=True,
    )


def decisions_by_trial(decided: pd.DataFrame, column: str = "decision") -> pd.Series:
    frame = decided.astype({"estimator": str, "budget": float, "predicate": str, "repetition": int, "object": int})
    return frame.set_index([*TRIAL, "object"])[column].sort_index()


def test_fast_evaluator_decides_as_the_reference(ispy32, values, config):
    one = exp2_setup.Setup.of(ispy32, ["heavy"])
    chosen = values[(values["estimator"] == "random") & (values["predicate"] == "heavy")]
    policies = exp2_policies.sample_policies(
        one, chosen, [108.0], REPETITIONS, config["n_walks"], config["seed"], jobs=2
    )
    assert (policies["seconds"] > 0).all()
    fast_rows = exp2_evaluate.evaluate(one, policies, config["spec"], jobs=1, majority=False)
    slow_rows = reference(one, policies, config["spec"], jobs=2)
    fast, slow = decisions_by_trial(fast_rows), decisions_by_trial(slow_rows)
    assert len(fast) == REPETITIONS * len(one.unexplored)
    pd.testing.assert_series_equal(fast, slow, check_dtype=False)
    # The margins agree too (the fast one is stored as float32), and not only in sign.
    margins = decisions_by_trial(fast_rows, "margin"), decisions_by_trial(slow_rows, "margin")
    np.testing.assert_allclose(margins[0].to_numpy(), margins[1].to_numpy(), rtol=1e-6, atol=1e-7)
    assert margins[1].nunique() > 2


def test_worker_count_does_not_change_scores(setup, values, config, default_scores, monkeypatch):
    monkeypatch.setenv("GUIDED_EXPLORATION_JOBS", "1")
    assert n_jobs() == 1
    serial = run_profile(setup, values, config, n_jobs())
    pd.testing.assert_frame_equal(serial, default_scores)
    assert len(default_scores) == len(ESTIMATORS) * len(BUDGETS) * len(PREDICATES) * REPETITIONS
    assert default_scores["kappa"].between(-1, 1).all()


def test_budget_below_the_cheapest_behavior_gives_empty_policies(ispy32, values, config):
    one = exp2_setup.Setup.of(ispy32, ["heavy"])
    budget = min(one.graph.seconds) / 2
    chosen = values[values["predicate"] == "heavy"]
    policies = exp2_policies.sample_policies(
        one, chosen, [budget], REPETITIONS, config["n_walks"], config["seed"], jobs=1
    )
    assert len(policies) == len(ESTIMATORS) * REPETITIONS * len(one.unexplored)
    assert (policies["policy"].astype(str) == "").all() and (policies["seconds"] == 0).all()
    assert (exp2_evaluate.policy_counts(policies, one.behaviors) == 0).all()
    decided = exp2_evaluate.evaluate(one, policies, config["spec"], jobs=1, majority=False)
    assert (decided["decision"] == -1).all()
    positives = int((decided["label"] > 0).sum())
    assert positives > 0  # heavy has positive objects in O_U: those decisions are all wrong
    scores = exp2_evaluate.scores(decided)
    assert (scores["tp"] == 0).all() and (scores["fp"] == 0).all() and (scores["kappa"] == 0).all()
    # Nothing explored, every vote 0: the AUC ranks nothing (ties count half).
    assert (decided["margin"] == 0).all() and (scores["auc"] == 0.5).all()
    empty = reference_decisions(
        one.cubes(),
        label_vector(ispy32, "heavy", one.unexplored),
        dict(one.context_behavior),
        [()] * len(one.unexplored),
        config["spec"],
    )
    assert (empty == -1).all()


def test_dask_backend_gives_the_same_scores(setup, values, weights, config, default_scores):
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
        distributed.Client(cluster) as client,
        joblib.parallel_config(backend="dask"),
        distributed.get_task_stream(client) as stream,
    ):
        oracle = reliability_weights(setup.ds, setup.test, setup.unexplored, config["spec"], n_jobs=2)
        on_dask = run_profile(setup, values, config, jobs=2)
    assert len(stream.data) > 0, "no task ran on the Dask workers"
    pd.testing.assert_frame_equal(on_dask, default_scores)
    expected = exp2_values.wide(weights, UNEXPLORED).loc[setup.test, oracle.columns]
    np.testing.assert_array_equal(oracle.to_numpy(), expected.to_numpy())


def test_oracle_weights_are_the_nested_ones_with_full_exploration(setup, heldout, values, config):
    tables = fold_tables(setup.cubes(), label_vector(setup.ds, "heavy", setup.unexplored), config["spec"])
    mine = heldout[heldout["predicate"] == "heavy"].pivot(index="context", columns="object", values="weight")
    np.testing.assert_allclose(
        mine.loc[list(tables.contexts), setup.unexplored].to_numpy(), tables.nested_kappa[:, tables.n_trials, :]
    )
    oracle = values[(values["estimator"] == "oracle") & (values["predicate"] == "heavy")]
    assert sorted(oracle["object"].unique()) == sorted(setup.unexplored)
    assert (values.loc[values["estimator"] != "oracle", "object"] == -1).all()
    rows = exp2_policies._value_rows(oracle, setup.behaviors, REPETITIONS, setup.unexplored)
    assert rows.shape == (REPETITIONS * len(setup.unexplored), len(setup.behaviors))
    assert len(np.unique(rows, axis=0)) > 1  # each held-out object its own values


def test_the_evaluator_reads_the_full_nested_counts_from_the_contexts_stage(setup, heldout, config):
    """Without a fit set, evaluate fits its own side (own_fits) and reads the nested counts
    with every observation from the contexts stage's held-out table (the oracle's) instead
    of fitting them again: the tables of the reference evaluator bit for bit; and they are
    read: other counts (the objects reversed) change the weights at n = N only."""
    labels = label_vector(setup.ds, "heavy", setup.unexplored)
    cubes = setup.cubes()
    full = exp2_evaluate.full_counts(heldout, "heavy", list(cubes), setup.unexplored)
    np.testing.assert_array_equal(full, heldout_counts(cubes, labels, config["spec"]))
    reference = fold_tables(cubes, labels, config["spec"])
    fitted = exp2_evaluate.own_fits(setup, config["spec"], ["heavy"]).fold_tables("heavy")
    read = exp2_evaluate.own_fits(setup, config["spec"], ["heavy"], heldout).fold_tables("heavy")
    for field in ("outer_mean", "nested_kappa", "outer_predictions"):
        np.testing.assert_array_equal(getattr(read, field), getattr(reference, field))
        np.testing.assert_array_equal(getattr(fitted, field), getattr(reference, field))
    reversed_objects = heldout.assign(object=heldout["object"].map(dict(zip(setup.unexplored, setup.unexplored[::-1]))))
    other = exp2_evaluate.own_fits(setup, config["spec"], ["heavy"], reversed_objects).fold_tables("heavy")
    np.testing.assert_array_equal(other.nested_kappa[:, :-1], reference.nested_kappa[:, :-1])
    assert not np.array_equal(other.nested_kappa[:, -1], reference.nested_kappa[:, -1])
    with pytest.raises(ValueError, match="held-out counts of 'heavy' have no row for context and object"):
        short = heldout.drop(index=heldout.index[heldout["predicate"] == "heavy"][0])
        exp2_evaluate.full_counts(short, "heavy", list(cubes), setup.unexplored)


def test_paper_mode_behavior_weights_are_normalised_behavior_kappas(setup, weights, values):
    """Paper mode: oracle_upper's w_(q,b) = q's behavior-level kappas on O_U, normalised."""
    mine = weights[(weights["objects"] == UNEXPLORED) & (weights["predicate"] == "heavy")]
    kappas = behavior_kappas(mine, setup.context_behavior, ["predicate"]).loc["heavy"]
    upper = values[(values["estimator"] == "oracle_upper") & (values["predicate"] == "heavy")].set_index("behavior")[
        "weight"
    ]
    assert kappas.sum() > 0
    np.testing.assert_allclose(upper[kappas.index].to_numpy(), (kappas / kappas.sum()).to_numpy())


def test_authors_mode_fast_evaluator_decides_as_the_reference(ispy32, weights, heldout, poscos, config):
    """Their weight formula (counts re-weighted, not refitted), A(q,b) unshared, per-second
    values with their times; nested weights with their formula in both evaluators."""
    authors = exp2_setup.Setup.of(ispy32, ["heavy"], Fidelity("authors"))
    metric = authors.fidelity.weight_metric
    reweighted = with_weights(weights.drop(columns="weight"), metric)
    _, chosen = exp2_values.surrogate_values(
        authors,
        reweighted,
        poscos,
        ["ba+lex", "oracle"],
        config["k"],
        config["epsilon"],
        config["value"],
        1,
        config["seed"],
        with_weights(heldout[heldout["predicate"] == "heavy"].drop(columns="weight"), metric),
    )
    ba = chosen[chosen["estimator"] == "ba+lex"].set_index("behavior")["value"]
    assert ba["look"] > 0 and authors.seconds["press"] == authors.seconds["push"] == 22.0
    oracle = chosen[chosen["estimator"] == "oracle"]
    policies = exp2_policies.sample_policies(authors, oracle, [108.0], 1, config["n_walks"], config["seed"], jobs=1)
    fast = exp2_evaluate.evaluate(authors, policies, config["spec"], jobs=1, majority=False)
    cubes, context_behavior = authors.cubes(), dict(authors.context_behavior)
    labels = label_vector(ispy32, "heavy", authors.unexplored)
    for name, part in fast.groupby("estimator", observed=True):
        trial = (
            policies[policies["estimator"] == name].set_index("object").loc[authors.unexplored, "policy"].astype(str)
        )
        reference = reference_decisions(
            cubes, labels, context_behavior, [tuple(p.split(",")) if p else () for p in trial], config["spec"], metric
        )
        np.testing.assert_array_equal(
            part.set_index("object").loc[authors.unexplored, "decision"].to_numpy(), reference
        )


def test_the_policy_table_is_each_tasks_policies_in_task_order(setup, values, config, tmp_path):
    """sample_policies builds one table from its tasks' columns: the same table, to the
    Parquet bytes, as a frame per (estimator, predicate, budget) task from its own
    Generator, concatenated in task order with the label columns as categories and the
    sequences (each policy's behaviors joined by commas) as text."""
    table = exp2_policies.sample_policies(setup, values, BUDGETS, REPETITIONS, config["n_walks"], config["seed"], 2)
    frames, n_objects = [], len(setup.unexplored)
    for (name, q), group in values.groupby(["estimator", "predicate"], sort=False):
        rows = exp2_policies._value_rows(group, setup.behaviors, REPETITIONS, setup.unexplored)
        for budget in BUDGETS:
            rng = task_rng(config["seed"], "policy", name, repr(budget), q)
            sequences, counts = choose_policies_counted(setup.graph, rows, budget, rng, len(rows), config["n_walks"])
            frame = pd.DataFrame(
                {
                    "variant": "base",
                    "estimator": name,
                    "budget": budget,
                    "predicate": q,
                    "repetition": np.repeat(np.arange(REPETITIONS), n_objects).astype(np.int16),
                    "object": np.tile(setup.unexplored, REPETITIONS).astype(np.int16),
                    "policy": [",".join(sequence) for sequence in sequences],
                    "seconds": counts @ np.array(setup.graph.seconds),
                }
            )
            for i, b in enumerate(setup.behaviors):
                frame[f"n_{b}"] = counts[:, i]
            frames.append(frame)
    expected = categorical(pd.concat(frames, ignore_index=True))
    pd.testing.assert_frame_equal(table, expected)
    write_parquet(table, tmp_path / "table.parquet")
    write_parquet(expected, tmp_path / "expected.parquet")
    assert (tmp_path / "table.parquet").read_bytes() == (tmp_path / "expected.parquet").read_bytes()
    assert table["policy"].nunique() > 10 and (table["seconds"] > 0).all()


def pivot_value_rows(values: pd.DataFrame, behaviors, repetitions: int, objects) -> np.ndarray:
    """What _value_rows returns, as a pandas pivot (the stage's code before it was numpy)."""
    if "object" not in values:
        values = values.assign(object=-1)
    table = values.set_index(["repetition", "object", "behavior"])["value"].unstack("behavior")[list(behaviors)]
    reps = table.index.get_level_values("repetition").unique()
    objs = table.index.get_level_values("object").unique()
    r = np.full(repetitions, -1) if list(reps) == [-1] else np.arange(repetitions)
    o = np.full(len(objects), -1) if list(objs) == [-1] else np.asarray(objects)
    return table.reindex(pd.MultiIndex.from_arrays([np.repeat(r, len(o)), np.tile(o, len(r))])).to_numpy()


def test_value_rows_are_the_pivot_of_each_estimators_values(setup, values):
    """Shared values (repetition and object -1), per object (the oracle) and per repetition
    (random): the same rows as the pivot, bit for bit; a missing or repeated row is an error."""
    kinds = set()
    for (name, q), group in values.groupby(["estimator", "predicate"], sort=False):
        rows = exp2_policies._value_rows(group, setup.behaviors, REPETITIONS, setup.unexplored)
        expected = pivot_value_rows(group, setup.behaviors, REPETITIONS, setup.unexplored)
        assert rows.shape == (REPETITIONS * len(setup.unexplored), len(setup.behaviors))
        np.testing.assert_array_equal(rows, expected)
        kinds.add(((group["repetition"] >= 0).any(), (group.get("object", pd.Series([-1])) >= 0).any()))
    assert {(False, False), (False, True), (True, False)} <= kinds
    oracle = values[(values["estimator"] == "oracle") & (values["predicate"] == PREDICATES[0])]
    with pytest.raises(ValueError, match="miss a repetition or a held-out object"):
        exp2_policies._value_rows(oracle.iloc[1:], setup.behaviors, REPETITIONS, setup.unexplored)
    with pytest.raises(ValueError, match="repeat"):
        exp2_policies._value_rows(pd.concat([oracle, oracle.iloc[:1]]), setup.behaviors, REPETITIONS, setup.unexplored)


def test_policy_tables_join_as_their_text_would(setup, values, config, tmp_path):
    """policies.concat (the union of the tables' categories) gives the table that
    pd.concat and categorical give, to the Parquet bytes: a variant's table beside the
    base one (other policies, other categories) and a table tagged by split."""
    base = exp2_policies.sample_policies(setup, values, BUDGETS, REPETITIONS, config["n_walks"], 0, 1)
    mine = values[values["estimator"].isin(["lex", "ba"])]
    variant = exp2_policies.sample_policies(
        setup.variant(uniform_costs=True), mine, [212.0], REPETITIONS, config["n_walks"], 0, 1, "uniform_costs"
    )
    tagged = [t.assign(split=np.int16(i))[["split", *t.columns]] for i, t in enumerate([base, variant])]
    for tables in ([base, variant], tagged):
        joined = exp2_policies.concat(tables)
        expected = categorical(pd.concat(tables, ignore_index=True))
        assert set(joined["estimator"].cat.categories) == set(base["estimator"].cat.categories)
        assert set(joined["policy"]) > set(base["policy"])
        pd.testing.assert_frame_equal(joined, expected)
        write_parquet(joined, tmp_path / "joined.parquet")
        write_parquet(expected, tmp_path / "expected.parquet")
        assert (tmp_path / "joined.parquet").read_bytes() == (tmp_path / "expected.parquet").read_bytes()


def test_the_policy_table_is_the_same_from_the_compiled_loop_and_the_reference(
    setup, values, config, monkeypatch, tmp_path
):
    """A stage's walks in all choose the compiled loop or the numpy reference
    (policies.compiled_for); either gives the same table, to the Parquet bytes."""
    tables = []
    for threshold in (0, 10**15):  # every stage compiled, then none
        monkeypatch.setattr(policies_method, "COMPILE_FROM", threshold)
        tables.append(exp2_policies.sample_policies(setup, values, BUDGETS, REPETITIONS, config["n_walks"], 0, 1))
    assert policies_method.compiled_for(10**15) and not policies_method.compiled_for(0)
    for i, table in enumerate(tables):
        write_parquet(table, tmp_path / f"{i}.parquet")
    assert (tmp_path / "0.parquet").read_bytes() == (tmp_path / "1.parquet").read_bytes()
    assert tables[0]["policy"].nunique() > 10
