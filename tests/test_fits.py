"""Shared classifier fits (protocols/budget/fits.py, method/fits.py) on the real data: a fit
set's tables, read through Parquet, give exactly what each reader computed by fitting its
own (the contexts stage's weights and held-out weights, the evaluator's fold tables, the
classifier study's tables) in both fidelity modes, and the decisions of the per-trial
reference evaluator; a reader never takes a fit set of another classifier, predicate set
or dataset. Two test predicates."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from guided_exploration.method import fits
from guided_exploration.method.classifiers import ClassifierSpec
from guided_exploration.method.decision import sign
from guided_exploration.method.evaluation import fold_tables, reference_votes, votes
from guided_exploration.method.reliability import label_vector
from guided_exploration.protocols import classifier_study
from guided_exploration.protocols.budget import contexts
from guided_exploration.protocols.budget import fits as fit_sets
from guided_exploration.protocols.budget.setup import Setup
from guided_exploration.protocols.fidelity import Fidelity
from tests.helpers import ROOT

PREDICATES = ["heavy", "red"]
SPEC = ClassifierSpec()


@pytest.fixture(scope="module")
def folder(ispy32, tmp_path_factory):
    params = {"fits": {"linear": {"dataset": "ispy32", "classifier": {}, "predicates": PREDICATES}}}
    meta, sides = fit_sets.compute("linear", params, ispy32, jobs=2)
    out = tmp_path_factory.mktemp("fits") / "linear"
    out.mkdir()
    fits.write(out, meta, sides)
    return out


def setup_of(ispy32, mode: str) -> Setup:
    return Setup.of(ispy32, PREDICATES, Fidelity(mode))


def sides_of(folder, setup, spec=SPEC):
    return fit_sets.for_setup(folder, setup, spec, "test")


@pytest.mark.parametrize("mode", ["paper", "authors"])
def test_contexts_tables_equal_the_fitted_ones(ispy32, folder, mode):
    setup = setup_of(ispy32, mode)
    sides = sides_of(folder, setup)
    assert sides is not None
    pd.testing.assert_frame_equal(
        contexts.shared_context_weights(setup, sides), contexts.context_weights(setup, SPEC, jobs=2)
    )
    pd.testing.assert_frame_equal(
        contexts.shared_heldout_weights(setup, sides[fit_sets.UNEXPLORED_SIDE]),
        contexts.heldout_weights(setup, SPEC, jobs=2),
    )


@pytest.mark.parametrize("metric", ["cohen", "reference"])
def test_fold_tables_equal_the_fitted_ones(ispy32, folder, metric):
    setup = setup_of(ispy32, "paper")
    side = sides_of(folder, setup)[fit_sets.UNEXPLORED_SIDE]
    cubes = setup.cubes()
    for q in PREDICATES:
        mine = side.fold_tables(q, metric)
        theirs = fold_tables(cubes, label_vector(ispy32, q, setup.unexplored), SPEC, metric)
        assert mine.contexts == theirs.contexts
        for name in ("outer_mean", "nested_kappa", "outer_predictions"):
            a, b = getattr(mine, name), getattr(theirs, name)
            assert a.dtype == b.dtype and np.array_equal(a, b), name


def test_votes_equal_the_reference_evaluator(ispy32, folder):
    """Random policies on O_U: the fit set's tables decide as the per-trial reference does
    (the same votes up to the order of the float sums)."""
    setup = setup_of(ispy32, "authors")
    side = sides_of(folder, setup)[fit_sets.UNEXPLORED_SIDE]
    behaviors = list(dict.fromkeys(setup.context_behavior))
    context_behavior = np.array([behaviors.index(b) for b in setup.context_behavior])
    rng = np.random.default_rng(0)
    cubes = setup.cubes()
    for q in PREDICATES:
        counts = rng.integers(0, 6, size=(2, len(setup.unexplored), len(behaviors)))
        fast = votes(side.fold_tables(q, "reference"), counts, context_behavior)
        for r in range(len(counts)):
            policies = [tuple(b for b, n in zip(behaviors, row) for _ in range(n)) for row in counts[r]]
            slow = reference_votes(
                cubes,
                label_vector(ispy32, q, setup.unexplored),
                dict(setup.context_behavior),
                policies,
                SPEC,
                "reference",
            )
            np.testing.assert_array_equal(sign(fast[r]), sign(slow))
            np.testing.assert_allclose(fast[r], slow, rtol=1e-12, atol=1e-12)


def test_study_tables_equal_the_fitted_ones(ispy32, folder):
    setup = setup_of(ispy32, "paper")
    known = setup.known[:6]
    contexts_ = list(setup.context_behavior.index)
    shared = classifier_study._shared([folder], ispy32, {"reference": SPEC}, setup, known, PREDICATES, contexts_)
    assert set(shared) == {"reference"}
    for side, objects, predicates in (
        (fit_sets.EXPLORED_SIDE, setup.explored, known),
        (fit_sets.UNEXPLORED_SIDE, setup.unexplored, PREDICATES),
    ):
        mine = classifier_study.SideTables.of_fits(shared["reference"][side])
        theirs = classifier_study.side_tables(ispy32, {"reference": SPEC}, predicates, objects, contexts_, 2)[
            "reference"
        ]
        for name in ("labels", "outer_mean", "nested_kappa", "loo_kappa"):
            a, b = getattr(mine, name), getattr(theirs, name)
            assert a.dtype == b.dtype and np.array_equal(a, b), (side, name)


def test_a_fit_set_of_another_classifier_or_predicates_is_not_read(ispy32, folder, capsys):
    setup = setup_of(ispy32, "paper")
    assert sides_of(folder, setup, ClassifierSpec(C=2.0)) is None
    assert "its classifier" in capsys.readouterr().out
    # The combination of context decisions is not part of the fits.
    assert sides_of(folder, setup, ClassifierSpec(combine="power", combine_param=2.0)) is not None
    assert sides_of(folder, Setup.of(ispy32, ["heavy", "red", "empty"])) is None
    assert "lacks some unexplored predicates" in capsys.readouterr().out
    # A subset of its predicates is read.
    assert sides_of(folder, Setup.of(ispy32, ["red"])) is not None


def test_check_names_a_bad_fits_key(params):
    """Stage check: a protocol's ``fits`` is its dataset or a fit set of that dataset."""
    from guided_exploration.common.errors import DataError
    from guided_exploration.config.check import check

    bad = {**params, "protocol": {**params["protocol"], "exp2": {**params["protocol"]["exp2"], "fits": "fits/none"}}}
    with pytest.raises(DataError, match="protocol.exp2.fits must be 'ispy32'"):
        check(bad, root=ROOT)
    wrong = {**params, "fits": {**params["fits"], "ispy32_linear": {**params["fits"]["ispy32_linear"], "dataset": "x"}}}
    with pytest.raises(DataError, match="fits.ispy32_linear.dataset: 'x' is not a selected dataset"):
        check(wrong, root=ROOT)
