"""The numbers the results pages state in prose and in their hand-made tables are those of
the committed reports (reports/**.json, reports/*.md), so a rerun that moves them fails here
instead of leaving the prose stale: docs/results.md (Exp 2, power, the classifier study,
Exp 1), docs/beyond.md (the summary of the generated tables), docs/speed.md (make bench,
make bench-scale) and the README's summary of the claims."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


RESULTS = ROOT / "docs" / "results.md"


def _section(title: str, page: Path = RESULTS) -> str:
    """A page's section from its heading to the next heading of level 2, whitespace collapsed."""
    text = page.read_text()
    start = text.index(title)
    end = text.find("\n## ", start + 1)
    body = text[start:end if end != -1 else None]
    return " ".join(body.split())


def _metrics(protocol: str) -> dict:
    return json.loads((ROOT / "reports" / protocol / "metrics.json").read_text())


def _claims() -> list[dict]:
    return json.loads((ROOT / "reports" / "claims.json").read_text())["claims"]


def _d(metrics: dict, estimator: str, budget: str) -> str:
    return f"{metrics[estimator][budget]['vs_uniform']['diff']:+.3f}"


@pytest.fixture(scope="module")
def power() -> str:
    return _section("## Power: tight budgets and repeated splits")


def test_the_sweep_numbers_are_exp2s(power):
    m = _metrics("exp2")
    look = {round(m[e][b]["kappa"], 3) for e in m if e != "majority" for b in ("5", "10", "20")}
    assert len(look) == 1 and f"look alone scores {look.pop():.3f} at 5, 10 and 20 s for every estimator" in power
    assert f"near uniform's {m['uniform']['108']['kappa']:.3f} at 108 s" in power
    assert f"uniform falls to {m['uniform']['40']['kappa']:.3f} at 40 s and {m['uniform']['60']['kappa']:.3f} at 60 s" in power
    said = ", ".join(f"{e} {_d(m, e, '40')} / {_d(m, e, '60')}" for e in ("lex", "ba", "ba+lex", "oracle", "random"))
    assert f"Against uniform at 40 / 60 s: {said};" in power


def test_the_split_numbers_are_exp2_splits(power):
    m = _metrics("exp2_splits")
    cell = m["uniform"]["108"]
    assert f"{cell['n_predicates']} test predicates, {cell['predicate_splits']} (predicate, split) pairs" in power
    fixed = _metrics("exp2")
    on = ", ".join(f"{m['uniform'][b]['kappa']:.3f}" for b in ("108", "212", "316"))
    off = ", ".join(f"{fixed['uniform'][b]['kappa']:.3f}" for b in ("108", "212", "316"))
    assert f"(uniform {on} against {off};" in power
    assert f"20 s gives every estimator uniform's {m['uniform']['20']['kappa']:.3f}" in power
    said = ", ".join(f"{e} {_d(m, e, '40')} / {_d(m, e, '60')}" for e in ("lex", "ba", "ba+lex"))
    assert f"({said};" in power
    assert f"`oracle_upper` ({_d(m, 'oracle_upper', '40')} / {_d(m, 'oracle_upper', '60')}," in power


def test_the_detectable_effects_and_shifts_are_the_claims(power):
    rows = {(r["protocol"], r["contrast"]): r for r in _claims() if r["kind"] == "budget"}
    contrasts = ("ba - uniform", "ba+lex - uniform", "lex - uniform")
    before = [f"{rows[('exp2', c)]['mde']:.3f}" for c in contrasts]
    after = [f"{rows[('exp2_splits', c)]['mde']:.3f}" for c in contrasts]
    assert (f"falls from {before[0]} (ba), {before[1]} (ba+lex) and {before[2]} (lex) over exp2's 48 predicates "
            f"to {after[0]}, {after[1]} and {after[2]} over exp2_splits' 68") in power
    shifts = [rows[("exp2_splits", c)] for c in contrasts]
    assert (f"ba {shifts[0]['estimate']:+.3f} (Wilcoxon p {shifts[0]['p']:.2g}), ba+lex {shifts[1]['estimate']:+.3f} "
            f"(p {shifts[1]['p']:.2g}), lex {shifts[2]['estimate']:+.3f} (p {shifts[2]['p']:.2g})") in power


def _cell(cell: dict) -> str:
    other = "kappa_reference" if cell["primary"] == "kappa" else "kappa"
    return f"{cell[cell['primary']]:.3f} [{cell['ci_low']:.3f}, {cell['ci_high']:.3f}] / {cell[other]:.3f}"


def test_the_exp2_tables_are_the_metrics():
    """Every row of the four Exp 2 tables of docs/results.md (exp2, exp2_authors, exp2_balanced,
    exp2_authors_balanced, in that order) is its metrics.json at the paper's budgets."""
    lines = RESULTS.read_text().splitlines()
    heads = [i for i, line in enumerate(lines) if "vs uniform (diff, raw Wilcoxon p: a description)" in line]
    assert len(heads) == 4
    for head, protocol in zip(heads, ("exp2", "exp2_authors", "exp2_balanced", "exp2_authors_balanced")):
        m = _metrics(protocol)
        rows = []
        for line in lines[head + 2:]:
            if not line.startswith("| "):
                break
            rows.append(line)
        assert sorted(r.split(" | ")[0][2:] for r in rows) == sorted(m), protocol
        for row in rows:
            name, *cells = row[2:-2].split(" | ")
            assert cells[:3] == [_cell(m[name][b]) for b in ("108", "212", "316")], (protocol, name)
            if name != "uniform":
                assert cells[3] == " / ".join(
                    f"{m[name][b]['vs_uniform']['diff']:+.3f} (p={m[name][b]['vs_uniform']['p']:.2g})" for b in ("108", "212", "316"))


def test_the_exp2_prose_is_the_metrics():
    text = _section("## Experiment 2: 32 objects")
    m = _metrics("exp2")
    ba = [m["ba"][b]["vs_uniform"] for b in ("108", "316")]
    assert (f"ba's gains ({ba[0]['diff']:+.3f} at 108 s, {ba[1]['diff']:+.3f} at 316 s; wins/ties/losses "
            f"{ba[0]['wins']}/{ba[0]['ties']}/{ba[0]['losses']} and {ba[1]['wins']}/{ba[1]['ties']}/{ba[1]['losses']}) "
            f"have raw Wilcoxon p of {ba[0]['p']:.2g} and {ba[1]['p']:.2g}") in text
    prior = [m["prior"][b]["vs_uniform"] for b in ("108", "212", "316")]
    diffs, ps = ", ".join(f"{c['diff']:+.3f}" for c in prior), ", ".join(f"{c['p']:.2g}" for c in prior)
    assert f"({diffs}; raw p {ps})" in text
    upper = m["oracle_upper"]["108"]["vs_uniform"]
    assert f"leads by {upper['diff']:+.3f} at 108 s (raw p {upper['p']:.2g};" in text
    assert f"test object ({', '.join(_d(m, 'oracle', b) for b in ('108', '212', '316'))}) is not" in text
    assert f"`majority` scores {m['majority']['108']['kappa']:.3f}" in text
    assert f"yet {m['majority']['108']['kappa_reference']:.3f} under the authors'" in text
    balanced = _metrics("exp2_balanced")
    budgets = ("108", "212", "316")
    uniform = ", ".join(f"{balanced['uniform'][b]['kappa']:.3f}" for b in budgets)
    assert f"(uniform {uniform})" in text
    assert (f"ba leads uniform by {', '.join(_d(balanced, 'ba', b) for b in budgets)} and ba+lex by "
            f"{', '.join(_d(balanced, 'ba+lex', b) for b in budgets)}") in text
    assert f"`oracle_upper` leads at 108 s by {_d(balanced, 'oracle_upper', '108')}." in text


# Experiment 1 (docs/results.md): the two kappa tables, the threshold table, the per-predicate
# table at N = 1 and every number of the prose, from metrics.json, summary.json and the
# per-predicate verdicts of exp1 and exp1_random.

def _summary(protocol: str) -> dict:
    return json.loads((ROOT / "reports" / protocol / "summary.json").read_text())


def _table(text: str, head: str) -> list[list[str]]:
    """The rows of the first markdown table after the line that contains `head`, cells split."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if head in line)
    while not lines[start].startswith("| "):
        start += 1
    rows = []
    for line in lines[start + 2:]:
        if not line.startswith("| "):
            break
        rows.append(line[2:-2].split(" | "))
    return rows


@pytest.fixture(scope="module")
def exp1_text() -> str:
    text = RESULTS.read_text()
    start = text.index("## Experiment 1: 36 containers")
    return text[start:text.index("\n## ", start + 1)]


@pytest.mark.parametrize("protocol, head", [("exp1", "`exp1` (stratified):"), ("exp1_random", "`exp1_random` (random draws):")])
def test_the_exp1_kappa_tables_are_the_metrics(exp1_text, protocol, head):
    m = _metrics(protocol)
    rows = _table(exp1_text, head)
    header = exp1_text.splitlines()[[i for i, line in enumerate(exp1_text.splitlines()) if head in line][0] + 2]
    levels = [c.strip()[2:] for c in header[2:-2].split(" | ")[1:]]
    assert levels == ["1", "2", "3", "5", "8", "11"]
    assert sorted(r[0] for r in rows) == sorted(m)
    for name, *cells in rows:
        assert cells == [f"{m[name][n]['kappa']:.3f} [{m[name][n]['ci_low']:.2f}, {m[name][n]['ci_high']:.2f}]"
                         for n in levels], (protocol, name)


def test_the_exp1_threshold_table_is_the_summaries(exp1_text):
    reach = {p: _summary(p)["reach"] for p in ("exp1", "exp1_random")}
    assert reach["exp1"]["threshold"] == reach["exp1_random"]["threshold"] == 0.95
    rows = _table(exp1_text, "Smallest N with kappa > 0.95 per predicate type")
    assert sorted(r[0] for r in rows) == sorted(reach["exp1"]["smallest_n"])
    for name, *cells in rows:
        want = [reach[p]["smallest_n"][name][t] for p in ("exp1", "exp1_random") for t in ("color", "contents", "weight")]
        assert cells == ["-" if n is None else str(n) for n in want], name


def test_the_exp1_per_predicate_table_is_the_verdicts(exp1_text):
    verdicts = json.loads((ROOT / "reports" / "verdicts" / "exp1.json").read_text())
    rows = _table(exp1_text, "Per-predicate kappa with N = 1 (Figure 3, stratified)")
    header = exp1_text.splitlines()[[i for i, line in enumerate(exp1_text.splitlines())
                                     if "Per-predicate kappa with N = 1" in line][0] + 2]
    estimators = header[2:-2].split(" | ")[1:]
    assert sorted(estimators) == sorted(verdicts["values"])
    assert [r[0] for r in rows] == verdicts["units"]
    for i, (unit, *cells) in enumerate(rows):
        assert cells == [f"{verdicts['values'][e]['1'][i]:.3f}" for e in estimators], unit


def test_the_exp1_prose_is_the_reports(exp1_text):
    text = " ".join(exp1_text.split())
    m, mr = _metrics("exp1"), _metrics("exp1_random")
    strat, rand = _summary("exp1")["sampling"], _summary("exp1_random")["sampling"]
    assert (f"{strat['runs_redrawn']} of the {strat['runs']} runs were redrawn "
            f"({strat['rejected_draws']} draws rejected in all)") in text
    assert f"{rand['runs_with_a_word_below_2_2']} of its {rand['runs']} runs leave some word" in text
    assert strat["runs_with_a_word_below_2_2"] == 0 and rand["rejected_draws"] == 0
    below = [str(n) for n in range(1, 11)]
    assert all(x["lex"][n]["kappa"] > x["random"][n]["kappa"] for x in (m, mr) for n in below)
    assert all(x["lex"]["11"]["kappa"] == x["random"]["11"]["kappa"] for x in (m, mr))
    vs = {n: m["lex"][n]["vs_random"] for n in ("1", "3", "5")}
    assert f"(stratified: {vs['1']['diff']:+.3f} at N = 1, {vs['3']['diff']:+.3f} at N = 3, {vs['5']['diff']:+.3f} at N = 5;" in text
    wins = [m["lex"][str(n)]["vs_random"]["wins"] for n in range(1, 6)]
    assert f"it wins on {min(wins)}-{max(wins)} of the 10 predicates at each N up to 5" in text
    uni = {n: m["uniform"][n]["vs_random"] for n in ("1", "3")}
    assert f"random ({uni['1']['diff']:+.3f} at N = 1, {uni['3']['diff']:+.3f} at N = 3;" in text
    losses = [uni[n]["losses"] for n in ("1", "3")]
    assert f"it loses on {min(losses)}-{max(losses)} of 10 predicates" in text
    reach = _summary("exp1")["reach"]["smallest_n"]
    reach_r = _summary("exp1_random")["reach"]["smallest_n"]
    assert f"(lex at N = {reach['lex']['contents']}, random at N = {reach['random']['contents']};" in text
    assert reach_r["lex"]["contents"] is None and reach_r["random"]["contents"] is None
    assert f"neither ever does: {mr['lex']['11']['by_type']['contents']:.3f} with all 11 behaviors" in text
    assert (f"weight words pass with {reach['lex']['weight']} behaviors for lex against "
            f"{reach['random']['weight']} (stratified) or {reach_r['random']['weight']} (random) for random") in text
    colors = [{f"{x[e]['11']['by_type']['color']:.3f}" for e in ("lex", "random", "uniform")} for x in (m, mr)]
    assert all(len(c) == 1 for c in colors)
    assert f"not even with all 11 behaviors ({colors[0].pop()} stratified, {colors[1].pop()} with random draws:" in text
    assert all(r[e]["color"] is None for r in (reach, reach_r) for e in ("lex", "random", "uniform"))
    assert reach["oracle"]["color"] == 3 and "passes at N = 3)" in text
    assert f"at N = 1 ({m['lex']['1']['by_type']['color']:.3f} vs {m['random']['1']['by_type']['color']:.3f})" in text
    verdicts = json.loads((ROOT / "reports" / "verdicts" / "exp1.json").read_text())
    light = verdicts["units"].index("light")
    assert (f"its kappa at N = 1 is {verdicts['values']['lex']['1'][light]:.3f} against "
            f"{verdicts['values']['random']['1'][light]:.3f} for random") in text


# The Exp 2 classifier study (docs/results.md): every cell of its table and every figure of its
# prose from reports/exp2/classifiers.json.

STUDY_ROWS = {  # the table's rows, in order, and the candidate each one is
    "reference: linear SVC, C = 1": "reference",
    "**linear SVC, C = 1, balanced (chosen)**": "linear_balanced",
    "linear SVC, C = 1, standardized": "linear_std",
    "linear SVC, C = 1, standardized, balanced": "linear_std_balanced",
    "linear SVC, C = 0.1, standardized, balanced": "linear_std_balanced_C0p1",
    "RBF SVC, C = 1, standardized, balanced": "rbf_std_balanced",
    "RBF SVC, C = 10, standardized, balanced": "rbf_std_balanced_C10",
    "logistic regression, C = 1, standardized, balanced": "logreg_std_balanced",
}


def _study() -> dict:
    return json.loads((ROOT / "reports" / "exp2" / "classifiers.json").read_text())


def _combination(row: dict) -> str:
    params = row["params"]
    return params["combine"] if params["combine_param"] is None else f"{params['combine']} {params['combine_param']:g}"


@pytest.fixture(scope="module")
def study_text() -> str:
    return _section("## Exp 2 classifier study")


def test_the_classifier_study_table_is_classifiers_json():
    study = _study()
    rows = _table(RESULTS.read_text(), "| classifier | context kappa median [q1, q3] (O_E)")
    assert [r[0] for r in rows] == list(STUDY_ROWS)
    candidates = {name for name, row in study.items() if row["combination"] == "eq1"}
    assert candidates == set(STUDY_ROWS.values())
    chosen = [name for name, row in study.items() if row["chosen"]]
    assert chosen == ["linear_balanced"]
    for label, *cells in rows:
        name = STUDY_ROWS[label]
        row = study[name]
        bold = (lambda s: f"**{s}**") if row["chosen"] else (lambda s: s)
        assert cells[0] == (f"{row['known_context_kappa_median']:.3f} [{row['known_context_kappa_q1']:.3f}, "
                            f"{row['known_context_kappa_q3']:.3f}]"), label
        assert cells[1] == f"{row['known_best_context_kappa_mean']:.3f}", label
        if row["selection_score"] is None:
            assert cells[2:] == ["not run"] * 3, label
            continue
        assert cells[2] == bold(f"{row['selection_score']:.3f}"), label
        ceiling = bold(f"{row['ceiling']:.3f}")
        assert cells[3] == f"{ceiling} / {row['ceiling_reference']:.3f}", label
        family = [r for r in study.values() if r["classifier"] == row["classifier"] and r["selection_score"] is not None]
        best = max(family, key=lambda r: r["selection_score"])
        assert cells[4] == f"{_combination(best)}: {best['selection_score']:.3f}, {best['ceiling']:.3f}", label


def test_the_classifier_study_prose_is_classifiers_json(study_text):
    study = _study()
    ref, chosen = study["reference"], study["linear_balanced"]
    n_known, n_test = ref["n_known_predicates"], ref["n_test_predicates"]
    assert f"mean over the {n_known} known predicates" in study_text
    assert f"O_U with the {n_test} test predicates" in study_text
    assert f"on these {n_known} known predicates" in study_text
    assert f"({ref['known_weight_zero_fraction']:.0%} of the reference's context weights are 0" in study_text
    assert f"balanced leaves {chosen['known_weight_zero_fraction']:.0%} at 0" in study_text
    assert (f"lifts the median to {chosen['known_context_kappa_median']:.2f} and the best context to "
            f"{chosen['known_best_context_kappa_mean']:.2f} on average") in study_text
    own = [r for r in study.values() if r["classifier"] == "linear_balanced" and r["selection_score"] is not None]
    assert max(own, key=lambda r: r["selection_score"])["combination"] == "eq1"  # "No combination beats Eq. 1 on O_E"
    assert f"The chosen ceiling is {chosen['ceiling']:.3f} (reference {ref['ceiling']:.3f})" in study_text
    assert "the goal of 0.25 is not reached" in study_text and chosen["ceiling"] < 0.25
    top = max((r for r in study.values() if r["ceiling"] is not None), key=lambda r: r["ceiling"])
    assert top["ceiling"] < 0.25
    assert (f"the best ceiling of any candidate x combination in the table is {top['ceiling']:.3f} "
            f"(balanced + {_combination(top)})") in study_text
    assert top["classifier"] == "linear_balanced" and top["selection_score"] < chosen["selection_score"]
    assert f"({ref['ceiling_reference']:.3f} -> {chosen['ceiling_reference']:.3f})" in study_text
    logreg = study["logreg_std_balanced"]
    assert logreg["selection_score"] is None and "context_only" in logreg["evaluated"]
    assert logreg["known_context_kappa_median"] < chosen["known_context_kappa_median"]
