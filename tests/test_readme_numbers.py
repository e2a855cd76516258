"""The numbers the results pages state in prose and in their hand-made tables are those of
the committed reports (reports/**.json, reports/*.md), so a rerun that moves them fails here
instead of leaving the prose stale: docs/results.md (Exp 2, power, the classifier study,
Exp 1), docs/beyond.md (the summary of the generated tables), docs/speed.md (make bench,
make bench-scale), docs/data.md's data report table and the README's summary of the claims.
A number no committed report holds is not stated."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]


RESULTS = ROOT / "docs" / "results.md"


def _section(title: str, page: Path = RESULTS) -> str:
    """A page's section from its heading to the next heading of level 2, whitespace collapsed."""
    text = page.read_text()
    start = text.index(title)
    end = text.find("\n## ", start + 1)
    body = text[start : end if end != -1 else None]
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
    assert (
        f"uniform falls to {m['uniform']['40']['kappa']:.3f} at 40 s and {m['uniform']['60']['kappa']:.3f} at 60 s"
        in power
    )
    said = ", ".join(f"{e} {_d(m, e, '40')} / {_d(m, e, '60')}" for e in ("lex", "ba", "ba+lex", "oracle", "random"))
    assert f"Against uniform at 40 / 60 s: {said};" in power


def test_the_split_numbers_are_exp2_splits(power):
    m = _metrics("exp2_splits")
    cell = m["uniform"]["108"]
    assert f"{cell['n_predicates']} test predicates, {cell['predicate_splits']} (predicate, split) pairs" in power
    fixed = _metrics("exp2")
    on = ", ".join(f"{m['uniform'][b]['kappa']:.3f}" for b in ("108", "212", "316"))
    off = ", ".join(f"{fixed['uniform'][b]['kappa']:.3f}" for b in ("108", "212", "316"))
    assert f"(uniform {on} against {off})" in power
    assert f"20 s gives every estimator uniform's {m['uniform']['20']['kappa']:.3f}" in power
    said = ", ".join(f"{e} {_d(m, e, '40')} / {_d(m, e, '60')}" for e in ("lex", "ba", "ba+lex"))
    assert f"({said};" in power
    assert f"`oracle_upper` ({_d(m, 'oracle_upper', '40')} / {_d(m, 'oracle_upper', '60')}," in power


def test_the_detectable_effects_and_shifts_are_the_claims(power):
    rows = {(r["protocol"], r["contrast"]): r for r in _claims() if r["kind"] == "budget"}
    contrasts = ("ba - uniform", "ba+lex - uniform", "lex - uniform")
    before = [f"{rows[('exp2', c)]['mde']:.3f}" for c in contrasts]
    after = [f"{rows[('exp2_splits', c)]['mde']:.3f}" for c in contrasts]
    assert (
        f"falls from {before[0]} (ba), {before[1]} (ba+lex) and {before[2]} (lex) over exp2's 48 predicates "
        f"to {after[0]}, {after[1]} and {after[2]} over exp2_splits' 68"
    ) in power
    shifts = [rows[("exp2_splits", c)] for c in contrasts]
    assert (
        f"ba {shifts[0]['estimate']:+.3f} (Wilcoxon p {shifts[0]['p']:.2g}), ba+lex {shifts[1]['estimate']:+.3f} "
        f"(p {shifts[1]['p']:.2g}), lex {shifts[2]['estimate']:+.3f} (p {shifts[2]['p']:.2g})"
    ) in power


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
        for line in lines[head + 2 :]:
            if not line.startswith("| "):
                break
            rows.append(line)
        assert sorted(r.split(" | ")[0][2:] for r in rows) == sorted(m), protocol
        for row in rows:
            name, *cells = row[2:-2].split(" | ")
            assert cells[:3] == [_cell(m[name][b]) for b in ("108", "212", "316")], (protocol, name)
            if name != "uniform":
                assert cells[3] == " / ".join(
                    f"{m[name][b]['vs_uniform']['diff']:+.3f} (p={m[name][b]['vs_uniform']['p']:.2g})"
                    for b in ("108", "212", "316")
                )


def test_the_exp2_prose_is_the_metrics():
    text = _section("## Experiment 2: 32 objects")
    m = _metrics("exp2")
    ba = [m["ba"][b]["vs_uniform"] for b in ("108", "316")]
    assert (
        f"ba's gains ({ba[0]['diff']:+.3f} at 108 s, {ba[1]['diff']:+.3f} at 316 s; wins/ties/losses "
        f"{ba[0]['wins']}/{ba[0]['ties']}/{ba[0]['losses']} and {ba[1]['wins']}/{ba[1]['ties']}/{ba[1]['losses']}) "
        f"have raw Wilcoxon p of {ba[0]['p']:.2g} and {ba[1]['p']:.2g}"
    ) in text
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
    assert (
        f"ba leads uniform by {', '.join(_d(balanced, 'ba', b) for b in budgets)} and ba+lex by "
        f"{', '.join(_d(balanced, 'ba+lex', b) for b in budgets)}"
    ) in text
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
    for line in lines[start + 2 :]:
        if not line.startswith("| "):
            break
        rows.append([cell.strip() for cell in line.strip()[1:-1].split("|")])
    return rows


@pytest.fixture(scope="module")
def exp1_text() -> str:
    text = RESULTS.read_text()
    start = text.index("## Experiment 1: 36 containers")
    return text[start : text.index("\n## ", start + 1)]


@pytest.mark.parametrize(
    "protocol, head", [("exp1", "`exp1` (stratified):"), ("exp1_random", "`exp1_random` (random draws):")]
)
def test_the_exp1_kappa_tables_are_the_metrics(exp1_text, protocol, head):
    m = _metrics(protocol)
    rows = _table(exp1_text, head)
    header = exp1_text.splitlines()[[i for i, line in enumerate(exp1_text.splitlines()) if head in line][0] + 2]
    levels = [c.strip()[2:] for c in header[2:-2].split(" | ")[1:]]
    assert levels == ["1", "2", "3", "5", "8", "11"]
    assert sorted(r[0] for r in rows) == sorted(m)
    for name, *cells in rows:
        assert cells == [
            f"{m[name][n]['kappa']:.3f} [{m[name][n]['ci_low']:.2f}, {m[name][n]['ci_high']:.2f}]" for n in levels
        ], (protocol, name)


def test_the_exp1_threshold_table_is_the_summaries(exp1_text):
    reach = {p: _summary(p)["reach"] for p in ("exp1", "exp1_random")}
    assert reach["exp1"]["threshold"] == reach["exp1_random"]["threshold"] == 0.95
    rows = _table(exp1_text, "Smallest N with kappa > 0.95 per predicate type")
    assert sorted(r[0] for r in rows) == sorted(reach["exp1"]["smallest_n"])
    for name, *cells in rows:
        want = [
            reach[p]["smallest_n"][name][t] for p in ("exp1", "exp1_random") for t in ("color", "contents", "weight")
        ]
        assert cells == ["-" if n is None else str(n) for n in want], name


def test_the_exp1_per_predicate_table_is_the_verdicts(exp1_text):
    verdicts = json.loads((ROOT / "reports" / "verdicts" / "exp1.json").read_text())
    rows = _table(exp1_text, "Per-predicate kappa with N = 1 (Figure 3, stratified)")
    header = exp1_text.splitlines()[
        [i for i, line in enumerate(exp1_text.splitlines()) if "Per-predicate kappa with N = 1" in line][0] + 2
    ]
    estimators = header[2:-2].split(" | ")[1:]
    assert sorted(estimators) == sorted(verdicts["values"])
    assert [r[0] for r in rows] == verdicts["units"]
    for i, (unit, *cells) in enumerate(rows):
        assert cells == [f"{verdicts['values'][e]['1'][i]:.3f}" for e in estimators], unit


def test_the_exp1_prose_is_the_reports(exp1_text):
    text = " ".join(exp1_text.split())
    m, mr = _metrics("exp1"), _metrics("exp1_random")
    strat, rand = _summary("exp1")["sampling"], _summary("exp1_random")["sampling"]
    assert (
        f"{strat['runs_redrawn']} of the {strat['runs']} runs were redrawn "
        f"({strat['rejected_draws']} draws rejected in all)"
    ) in text
    assert f"{rand['runs_with_a_word_below_2_2']} of its {rand['runs']} runs leave some word" in text
    assert strat["runs_with_a_word_below_2_2"] == 0 and rand["rejected_draws"] == 0
    below = [str(n) for n in range(1, 11)]
    assert all(x["lex"][n]["kappa"] > x["random"][n]["kappa"] for x in (m, mr) for n in below)
    assert all(x["lex"]["11"]["kappa"] == x["random"]["11"]["kappa"] for x in (m, mr))
    vs = {n: m["lex"][n]["vs_random"] for n in ("1", "3", "5")}
    assert (
        f"(stratified: {vs['1']['diff']:+.3f} at N = 1, {vs['3']['diff']:+.3f} at N = 3, {vs['5']['diff']:+.3f} at N "
        "= 5;" in text
    )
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
    assert (
        f"weight words pass with {reach['lex']['weight']} behaviors for lex against "
        f"{reach['random']['weight']} (stratified) or {reach_r['random']['weight']} (random) for random"
    ) in text
    colors = [{f"{x[e]['11']['by_type']['color']:.3f}" for e in ("lex", "random", "uniform")} for x in (m, mr)]
    assert all(len(c) == 1 for c in colors)
    assert f"not even with all 11 behaviors ({colors[0].pop()} stratified, {colors[1].pop()} with random draws:" in text
    assert all(r[e]["color"] is None for r in (reach, reach_r) for e in ("lex", "random", "uniform"))
    assert reach["oracle"]["color"] == 3 and "passes at N = 3)" in text
    assert f"at N = 1 ({m['lex']['1']['by_type']['color']:.3f} vs {m['random']['1']['by_type']['color']:.3f})" in text
    verdicts = json.loads((ROOT / "reports" / "verdicts" / "exp1.json").read_text())
    light = verdicts["units"].index("light")
    assert (
        f"its kappa at N = 1 is {verdicts['values']['lex']['1'][light]:.3f} against "
        f"{verdicts['values']['random']['1'][light]:.3f} for random"
    ) in text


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
        assert cells[0] == (
            f"{row['known_context_kappa_median']:.3f} [{row['known_context_kappa_q1']:.3f}, "
            f"{row['known_context_kappa_q3']:.3f}]"
        ), label
        assert cells[1] == f"{row['known_best_context_kappa_mean']:.3f}", label
        if row["selection_score"] is None:
            assert cells[2:] == ["not run"] * 3, label
            continue
        assert cells[2] == bold(f"{row['selection_score']:.3f}"), label
        ceiling = bold(f"{row['ceiling']:.3f}")
        assert cells[3] == f"{ceiling} / {row['ceiling_reference']:.3f}", label
        family = [
            r for r in study.values() if r["classifier"] == row["classifier"] and r["selection_score"] is not None
        ]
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
    assert (
        f"lifts the median to {chosen['known_context_kappa_median']:.2f} and the best context to "
        f"{chosen['known_best_context_kappa_mean']:.2f} on average"
    ) in study_text
    own = [r for r in study.values() if r["classifier"] == "linear_balanced" and r["selection_score"] is not None]
    assert max(own, key=lambda r: r["selection_score"])["combination"] == "eq1"  # "No combination beats Eq. 1 on O_E"
    assert f"The chosen ceiling is {chosen['ceiling']:.3f} (reference {ref['ceiling']:.3f})" in study_text
    assert "the goal of 0.25 is not reached" in study_text and chosen["ceiling"] < 0.25
    top = max((r for r in study.values() if r["ceiling"] is not None), key=lambda r: r["ceiling"])
    assert top["ceiling"] < 0.25
    assert (
        f"the best ceiling of any candidate x combination in the table is {top['ceiling']:.3f} "
        f"(balanced + {_combination(top)})"
    ) in study_text
    assert top["classifier"] == "linear_balanced" and top["selection_score"] < chosen["selection_score"]
    assert f"({ref['ceiling_reference']:.3f} -> {chosen['ceiling_reference']:.3f})" in study_text
    logreg = study["logreg_std_balanced"]
    assert logreg["selection_score"] is None and "context_only" in logreg["evaluated"]
    assert logreg["known_context_kappa_median"] < chosen["known_context_kappa_median"]


# Speed (docs/speed.md): the make bench table and prose from reports/bench.json, the cost
# curve's tables and prose from reports/bench_scale.json.

SPEED = ROOT / "docs" / "speed.md"
PHASES = {
    "contexts": "contexts (weights, held-out weights)",
    "surrogate": "surrogate_values",
    "policies (compiled walks)": "sample_policies",
    "evaluate with variants and adaptive": "evaluate (fixed, variants, adaptive)",
}


def _report(name: str) -> dict:
    return json.loads((ROOT / "reports" / name).read_text())


def test_the_bench_table_and_prose_are_bench_json():
    bench = _report("bench.json")
    text = " ".join(SPEED.read_text().split())
    modes = [bench["fidelity"][m] for m in ("paper", "authors")]
    rows = {r[0]: r[1:] for r in _table(SPEED.read_text(), "| figure | `paper` | `authors` | target |")}
    targets = bench["targets"]
    assert rows["full protocol from ingested data"] == [
        *(f"{f['full_protocol_seconds']:.0f} s, {f['full_protocol_cpu_seconds']:.0f} CPU s" for f in modes),
        f"<= {targets['full_protocol_seconds']} s: "
        f"{'met' if all(f['full_protocol_seconds'] <= 60 for f in modes) else 'not met'}",
    ]
    for label, key in PHASES.items():
        assert rows[label][:2] == [
            f"{f['phase_seconds'][key]:.1f} s, {f['phase_cpu_seconds'][key]:.1f} CPU s" for f in modes
        ], label
    assert rows["peak memory (parent + workers)"] == [
        *(f"{f['peak_memory_mib']:.0f} MiB" for f in modes),
        f"< {targets['peak_memory_mib']} MiB: "
        f"{'met' if all(f['peak_memory_mib'] < targets['peak_memory_mib'] for f in modes) else 'not met'}",
    ]
    subset = next(k for k in rows if k.startswith("subset "))
    sub = modes[0]["subset"]
    assert subset == (
        f"subset {', '.join(sub['predicates'])} x {', '.join(sub['estimators'])} x {sub['budget']:.0f} s x "
        f"{sub['repetitions']} repetitions ({sub['n_trials']} trials, {sub['n_decisions']} decisions): "
        "reference / fast evaluator"
    )
    assert all(f["subset"] == sub for f in modes)
    assert rows[subset] == [
        *(
            f"{f['subset_reference_seconds']:.1f} s / {f['subset_fast_seconds']:.1f} s ({f['subset_speedup']:.0f}x)"
            for f in modes
        ),
        f">= {targets['subset_speedup']}x",
    ]
    assert all(f["subset_speedup"] >= targets["subset_speedup"] for f in modes)
    assert rows["identical decisions"][:2] == [
        f"{'yes' if f['identical_decisions'] else 'no'} ({f['differing_decisions']} of {sub['n_decisions']} differ)"
        for f in modes
    ]
    machine = bench["machine"]
    load = machine["load_average_1min"]
    assert (
        f"({machine['cpu_count']} cores, {bench['workers']} workers, 1-min load average {load['start']:g} at the "
        "start, "
        f"{load['end']:g} at the end)"
    ) in text
    full = modes[0]["full_protocol"]
    n = (
        len(full["estimators"])
        * len(full["budgets"])
        * full["repetitions"]
        * full["n_test_predicates"]
        * full["n_objects"]
    )
    assert (
        f"{len(full['estimators'])} estimators x {len(full['budgets'])} budgets x {full['repetitions']} repetitions x "
        f"{full['n_test_predicates']} test predicates x {full['n_objects']} held-out objects = {n:,} policies"
    ) in text
    assert f"{full['n_policies']:,} policies in all" in text
    variants = full["ablation_variants"]
    assert set(variants) == {"uniform_costs", "no_preconditions"} and all(v == ["lex", "ba"] for v in variants.values())
    # The ablation variants run at the paper's budgets only (protocols/budget/policies.py).
    paper_budgets = yaml.safe_load((ROOT / "params.yaml").read_text())["protocol"]["exp2"]["paper_budgets"]
    per_budget = n // len(full["estimators"]) // len(full["budgets"])
    assert full["n_policies"] == n + per_budget * len(paper_budgets) * sum(len(v) for v in variants.values())
    assert len(modes[0]["kappa_at_middle_budget"]) == len(modes[1]["kappa_at_middle_budget"]) == 13
    assert "for all 13 rows in both modes" in text


def _scale_point(scale: dict, objects: int, predicates: int) -> dict:
    return next(p for p in scale["points"] if p["n_objects"] == objects and p["n_predicates"] == predicates)


def test_the_cost_curve_tables_and_prose_are_bench_scale_json():
    scale = _report("bench_scale.json")
    page = SPEED.read_text()
    text = " ".join(page.split())
    rows = _table(page, "| objects x predicates | evaluated |")
    assert len(rows) == len(scale["points"])
    for size, evaluated, seconds, cpu, peak in rows:
        objects, predicates = (int(x) for x in size.split(" x "))
        point = _scale_point(scale, objects, predicates)
        assert [evaluated, seconds, cpu, peak] == [
            str(point["n_evaluated_predicates"]),
            f"{point['seconds']:.1f}",
            f"{point['cpu_seconds']:.1f}",
            f"{point['peak_memory_mib']:.0f}",
        ], size
    axes = {r[0].split(" ")[0]: r[1:] for r in _table(page, "| axis | exponent: seconds |")}
    for axis, cells in axes.items():
        fit, target = scale["axes"][axis]["exponents"], scale["targets"][axis]
        assert cells[:3] == [
            f"{fit[k]['exponent']:.2f} ± {fit[k]['stderr']:.2f}" for k in ("seconds", "cpu_seconds", "peak_memory_mib")
        ]
        assert cells[3] == f"<= {target['max_exponent']:g}"
        assert cells[4].startswith("yes") == (target["met"] and target["met_cpu"])
    load = scale["machine"]["load_average_1min"]
    assert f"1-min load average {load['start']:.1f} at the start and {load['end']:.1f} at the end" in text
    mid, big = _scale_point(scale, 128, 80), _scale_point(scale, 256, 80)
    import math

    assert (
        f"128 to 256 objects alone is an exponent of {math.log2(big['cpu_seconds'] / mid['cpu_seconds']):.1f} in CPU "
        "seconds "
        f"({mid['cpu_seconds']:.1f} to {big['cpu_seconds']:.1f} CPU s)"
    ) in text
    phase = big["phase_cpu_seconds"]
    assert f"(contexts: {phase['contexts']:.0f} CPU s)" in text
    assert f"the evaluator ({phase['evaluate']:.0f} CPU s for {big['n_evaluated_predicates']} predicates)" in text
    assert f"policy sampling is {phase['policies']:.1f} CPU s" in text
    growth = big["phase_cpu_seconds"]["evaluate"] / mid["phase_cpu_seconds"]["evaluate"]
    assert f"grow about {growth:.0f}x per doubling" in text and f"an exponent of about {math.log2(growth):.1f})" in text
    dask = scale["dask"]
    assert (
        f"({big['peak_memory_mib']:.0f} MiB at the largest point, {dask['dask_peak_memory_mib']:.0f} MiB on Dask)"
        in text
    )
    assert f"far below the {scale['memory_ceiling_mib']} MiB ceiling" in text
    assert dask["point"] == "256 objects x 80 predicates" and dask["identical"]
    assert (
        f"the largest point took {dask['dask_seconds']:.1f} s ({dask['dask_cpu_seconds']:.1f} CPU s, "
        f"{dask['dask_tasks']} tasks "
        f"on the workers, cluster start {dask['cluster_start_seconds']:.1f} s) against {dask['local_seconds']:.1f} s "
        "locally "
        f"({dask['local_cpu_seconds']:.1f} CPU s;"
    ) in text


# Beyond the paper (docs/beyond.md): the bullets that summarise the generated block state no
# number the block (reports/exp2/beyond.md, itself checked equal to the report) does not.

BEYOND = ROOT / "docs" / "beyond.md"
NUMBER = r"(?<![\w.])[-+]?\d+(?:\.\d+)?(?![\w])"


def _numbers(text: str) -> set[str]:
    import re

    return {n.lstrip("+-") for n in re.findall(NUMBER, text.replace("`", " "))}


def _block_section(report: str, title: str) -> str:
    start = report.index(title)
    end = report.find("\n### ", start + 1)
    return report[start : end if end != -1 else None]


@pytest.mark.parametrize(
    "bullet, title",
    [
        ("**Adaptive exploration at test time buys nothing", "### Adaptive exploration at test time"),
        ("**No annotator-free prior matches the annotators", "### Priors without annotators"),
        ("**The ablations change nothing significantly.**", "### Ablations"),
    ],
)
def test_the_beyond_bullets_state_the_generated_numbers(bullet, title):
    page = BEYOND.read_text()
    start = page.index(bullet)
    end = min(i for i in (page.find("\n- **", start + 1), page.find("\n\n", start)) if i != -1)
    said = _numbers(page[start:end])
    report = (ROOT / "reports" / "exp2" / "beyond.md").read_text()
    known = _numbers(_block_section(report, title))
    assert said, bullet
    assert said <= known, f"{bullet}: not in the generated section: {sorted(said - known)}"


def test_the_beyond_intro_is_exp2s():
    m = _metrics("exp2")["uniform"]["108"]
    assert f"(exp2, {m['n_predicates']} predicates, {m['repetitions']} repetitions)" in BEYOND.read_text()


def test_the_readme_summary_numbers_are_the_claims():
    readme = (ROOT / "README.md").read_text()
    summary = " ".join(readme[readme.index("In short: under the declared plan") :].split("\n\n")[0].split())
    rows = [r for r in _claims() if r["kind"] == "budget"]
    splits = _metrics("exp2_splits")["uniform"]["108"]
    assert f"on the {splits['splits']} repeated splits ({splits['n_predicates']} predicates)" in summary
    over = sorted(r["mde"] for r in rows if r["protocol"] == "exp2" and r["mde"] > 0.05)
    assert f"several detectable effects ({over[0]:.3f}-{over[-1]:.3f}) exceed the margin" in summary


def test_the_rest_of_the_power_section_is_the_reports(power):
    """What test_the_sweep_numbers_are_exp2s and test_the_split_numbers_are_exp2_splits leave:
    the p's and ties at the tight budgets, the splits per predicate, the repetitions' spread
    and its Monte-Carlo error, the claims' SDs."""
    m, s = _metrics("exp2"), _metrics("exp2_splits")
    named = ("lex", "ba", "ba+lex", "oracle", "random")
    p = min(m[e][b]["vs_uniform"]["p"] for e in named for b in ("40", "60"))
    assert f"none significant (raw Wilcoxon p of {p:.2g} or more;" in power
    ties = [m[e]["40"]["vs_uniform"]["ties"] for e in ("lex", "ba", "ba+lex", "oracle")]
    assert (
        f"at 40 s, {min(ties)}-{max(ties)} of the {m['uniform']['40']['n_predicates']} predicates tie with uniform "
        f"for lex, ba, ba+lex and the oracle, {m['random']['40']['vs_uniform']['ties']} for random"
    ) in power
    p = min(s[e][b]["vs_uniform"]["p"] for e in ("lex", "ba", "ba+lex") for b in ("40", "60"))
    assert f"ba+lex {_d(s, 'ba+lex', '40')} / {_d(s, 'ba+lex', '60')}; raw p of {p:.2g} or more)" in power
    upper = [s["oracle_upper"][b]["vs_uniform"]["p"] for b in ("40", "60")]
    assert f"raw p {upper[0]:.2g} / {upper[1]:.2g})" in power
    n = s["uniform"]["20"]["n_predicates"]
    assert all(s[e]["20"]["vs_uniform"]["ties"] == n for e in s if e not in ("uniform", "majority"))
    assert f"({n} ties of {n})" in power
    cell = s["uniform"]["108"]
    assert f"{cell['predicate_splits'] / cell['n_predicates']:.1f} splits per predicate" in power
    assert f"draws {cell['splits']} splits" in power
    import math

    paper = [m[e][b]["kappa_spread"] for e in ("uniform", "lex", "ba", "ba+lex") for b in ("108", "212", "316")]
    rand = [m["random"][b]["kappa_spread"] for b in ("108", "212", "316")]
    reps = m["uniform"]["108"]["repetitions"]
    assert f"over exp2's {reps} repetitions" in power
    assert f"is {min(paper):.3f}-{max(paper):.3f} for the paper's four estimators" in power
    assert f"({min(rand):.2f}-{max(rand):.2f} for random" in power
    assert (
        f"{min(paper) / math.sqrt(reps):.3f}-{max(paper) / math.sqrt(reps):.3f} at {reps} repetitions and "
        f"{min(paper) / math.sqrt(5):.3f}-{max(paper) / math.sqrt(5):.3f} at 5"
    ) in power
    rows = {(r["protocol"], r["contrast"]): r for r in _claims() if r["kind"] == "budget"}
    contrasts = ("ba - uniform", "ba+lex - uniform", "lex - uniform")
    fixed = [rows[("exp2", c)]["sd"] for c in contrasts]
    split = [rows[("exp2_splits", c)]["sd"] for c in contrasts]
    assert (
        f"(SD of the paired differences {min(split):.3f}-{max(split):.3f} against {min(fixed):.3f}-{max(fixed):.3f})"
        in power
    )


def test_the_rest_of_the_exp2_prose_is_the_metrics():
    """The ranges and orderings the Exp 2 prose states, beside the figures test_the_exp2_prose_is_the_metrics checks."""
    text = _section("## Experiment 2: 32 objects")
    budgets = ("108", "212", "316")
    m = _metrics("exp2")
    assert all(m[e][b]["vs_uniform"]["diff"] < 0 for e in ("ba+lex", "lex") for b in budgets)
    assert "ba+lex and lex are below uniform at every budget" in text
    beyond = ("norms", "text", "text+lex", "prior", "lex_all")
    assert "(norms, text, text+lex, prior, lex_all:" in text
    widest = max(abs(m[e][b]["vs_uniform"]["diff"]) for e in beyond for b in budgets)
    assert f"are within ±{widest:.3f} of uniform, none significant" in text
    assert min(m[e][b]["vs_uniform"]["p"] for e in beyond for b in budgets) > 0.05
    methods = [e for e in m if e not in ("majority", "oracle", "oracle_upper")]
    assert all(max(methods, key=lambda e: m[e][b]["kappa"]) == "prior" for b in budgets)
    assert "`prior`, which ignores the word altogether, is the best of the non-oracle rows at every budget" in text
    shown = [e for e in m if e not in ("majority", "oracle_upper")]
    ref = [m[e][b]["kappa_reference"] for e in shown for b in budgets]
    majority = m["majority"]["108"]["kappa_reference"]
    assert max(ref) < majority < m["oracle_upper"]["108"]["kappa_reference"]
    assert f"above every method's {min(ref):.3f}-{max(ref):.3f}" in text
    assert f"tops it: {m['oracle_upper']['108']['kappa_reference']:.3f} at 108 s)" in text
    a = _metrics("exp2_authors")
    shown = [e for e in a if e != "majority"]
    ref = [a[e][b]["kappa_reference"] for e in shown for b in budgets]
    off = max(abs(a[e][b]["vs_uniform"]["diff"]) for e in shown if e != "uniform" for b in budgets)
    assert f"every estimator sits at {min(ref):.3f}-{max(ref):.3f}, within {off:.3f} of uniform" in text
    assert f"`majority` ({a['majority']['108']['kappa_reference']:.3f}) is as good" in text
    kappas = [a[e][b]["kappa"] for e in shown for b in budgets]
    assert f"(Cohen's kappa {max(kappas):.2f} to {min(kappas):.2f})" in text


def test_the_data_report_table_is_the_data_reports():
    """docs/data.md's "The data reports, as measured" table is reports/data/<dataset>.json."""
    ispy, icra = (json.loads((ROOT / "reports" / "data" / f"{d}.json").read_text()) for d in ("ispy32", "icra2014"))
    rows = {r[0]: r[1:] for r in _table((ROOT / "docs" / "data.md").read_text(), "| figure | ispy32 | icra2014 |")}
    positives = {}
    types = dict(
        item.split(": ")
        for item in (ROOT / "reports" / "data" / "icra2014.md")
        .read_text()
        .split("| predicate_types | ")[1]
        .split(" |")[0]
        .split(", ")
    )
    for item in (
        (ROOT / "reports" / "data" / "icra2014.md")
        .read_text()
        .split("| positives_per_predicate | ")[1]
        .split(" |")[0]
        .split(", ")
    ):
        word, n = item.split(": ")
        positives.setdefault(types[word], set()).add(int(n))
    assert all(len(n) == 1 for n in positives.values())
    (weight,), (color,), (contents,) = positives["weight"], positives["color"], positives["contents"]
    assert weight == color
    assert rows["objects"] == [str(ispy["n_objects"]), str(icra["n_objects"])]
    assert rows["contexts"] == [
        f"{ispy['n_contexts']} ({ispy['n_contexts_in_data']} in the data)",
        str(icra["n_contexts"]),
    ]
    assert icra["n_contexts_in_data"] == icra["n_contexts"]
    assert rows["observations per object and context"] == [
        str(ispy["observations_per_context"]),
        str(icra["observations_per_context"]),
    ]
    assert rows["predicates"] == [
        str(ispy["n_predicates"]),
        f"{icra['n_predicates']} (weight and color words {weight} objects each, contents words {contents})",
    ]
    assert rows["label annotator kappa (mean within-group pairwise Cohen's)"] == [
        f"{ispy['label_annotator_kappa']:.3f}",
        "-",
    ]
    kept = ", ".join(str(a) for a in ispy["behavior_annotators_kept"])
    assert rows["behavior annotators kept"] == [f"{kept} (of {ispy['n_behavior_annotators']})", "-"]
    assert rows["their mean pairwise kappa"] == [f"{ispy['behavior_annotator_kappa']:.3f}", "-"]
    assert rows["test predicates (>= 2 +/- in O_U)"] == [str(ispy["n_test_predicates"]), str(icra["n_test_predicates"])]
    assert rows["known predicates (>= 2 +/- in O_E)"] == [
        str(ispy["n_known_predicates"]),
        str(icra["n_known_predicates"]),
    ]


def test_the_majority_anchor_is_the_metrics():
    """'How to read the tables': the majority row scores Cohen's kappa 0, yet 0.6-0.8 under the
    authors' formula, in every protocol (Exp 2's leave-one-out shifts it below 0: stated there)."""
    text = _section("## How to read the tables")
    assert "no skill, Cohen's kappa 0, yet 0.6-0.8 under the authors' formula" in text
    for protocol in (
        "exp1",
        "exp1_random",
        "exp2",
        "exp2_authors",
        "exp2_balanced",
        "exp2_authors_balanced",
        "exp2_splits",
    ):
        for cell in _metrics(protocol)["majority"].values():
            assert 0.6 <= cell["kappa_reference"] <= 0.8, protocol
    assert all(c["kappa"] == 0 for c in _metrics("exp1")["majority"].values())


def test_the_pipeline_table_is_bench_json():
    """docs/speed.md's table of a fresh clone's stages by kind is bench.json's pipeline section."""
    pipeline = _report("bench.json")["pipeline"]
    rows = {r[0]: r[1:] for r in _table(SPEED.read_text(), "| stage kind | stages | wall s | CPU s |")}
    expected = {
        kind: [str(entry["stages"]), f"{entry['wall_seconds']:.1f}", f"{entry['cpu_seconds']:.1f}"]
        for kind, entry in pipeline["by_kind"].items()
    }
    total = sum(entry["stages"] for entry in pipeline["by_kind"].values())
    expected["**all**"] = [str(total), f"{pipeline['total_wall_seconds']:.1f}", f"{pipeline['total_cpu_seconds']:.1f}"]
    assert rows == expected
    assert sum(entry["wall_seconds"] for entry in pipeline["by_kind"].values()) <= pipeline["total_wall_seconds"] + 1
    text = " ".join(SPEED.read_text().split())
    assert f"commit `{pipeline['commit'][:7]}`" in text
    assert f"{pipeline['dvc_overhead_seconds']:.1f} s" in text


def test_the_side_by_side_table_is_bench_json():
    """docs/speed.md's earlier commit beside HEAD's, stage kind by kind, is bench.json's
    baseline and pipeline sections (each cell wall s (CPU s); the ratio of the walls)."""
    report = _report("bench.json")
    after, before = report["pipeline"], report["baseline"]
    head = f"| stage kind | `{before['commit'][:7]}` wall s (CPU s) | `{after['commit'][:7]}` wall s (CPU s) |"
    rows = {r[0]: r[1:] for r in _table(SPEED.read_text(), head)}
    protocols = ["policies", "evaluate", "classifiers", "contexts", "fits", "surrogate", "report"]
    others = [k for k in after["by_kind"] if k not in [*protocols, "controls"]]

    def cell(run: dict, kinds: list[str]) -> tuple[str, float]:
        entries = [run["by_kind"][k] for k in kinds if k in run["by_kind"]]
        if not entries:
            return "–", 0.0
        wall, cpu = (round(sum(e[key] for e in entries), 1) for key in ("wall_seconds", "cpu_seconds"))
        return f"{wall:.1f} ({cpu:.1f})", wall

    def row(kinds: list[str]) -> list[str]:
        (b, wall_before), (a, wall_after) = cell(before, kinds), cell(after, kinds)
        return [b, a, f"{wall_after / wall_before:.0%}" if wall_before else "–"]

    expected = {kind: row([kind]) for kind in [*protocols, "controls"]}
    expected["the protocols (the seven above)"] = row(protocols)
    expected[f"the other {len(others)} kinds"] = row(others)
    expected["**all**"] = [
        f"{before['total_wall_seconds']:.1f} ({before['total_cpu_seconds']:.1f})",
        f"{after['total_wall_seconds']:.1f} ({after['total_cpu_seconds']:.1f})",
        f"{after['total_wall_seconds'] / before['total_wall_seconds']:.0%}",
    ]
    assert rows == expected


def test_the_synthetic_runs_are_bench_json():
    """docs/speed.md's synthetic runs (make bench-synthetic, in turn with an earlier commit)
    are bench.json's synthetic and synthetic_baseline sections: each pair's wall s (CPU s)
    and ratio, the medians, and how many runs met the 45 s target."""
    report = _report("bench.json")
    after, before = report["synthetic"], report["synthetic_baseline"]
    assert after["against_baseline"]["commit"] == before["commit"]
    head = f"| run | `{before['commit'][:7]}` wall s (CPU s) | `{after['commit'][:7]}` wall s (CPU s) | ratio |"
    rows = _table(SPEED.read_text(), head)
    ratios = after["against_baseline"]["ratios"]
    expected = [
        [
            str(i),
            f"{b['wall_seconds']:.1f} ({b['cpu_seconds']:.1f})",
            f"{a['wall_seconds']:.1f} ({a['cpu_seconds']:.1f})",
            f"{r:.2f}",
        ]
        for i, (b, a, r) in enumerate(zip(before["runs"], after["runs"], ratios, strict=True), start=1)
    ]
    expected.append(
        [
            "**median**",
            f"{before['median_wall_seconds']:.1f} ({before['median_cpu_seconds']:.1f})",
            f"{after['median_wall_seconds']:.1f} ({after['median_cpu_seconds']:.1f})",
            f"{after['against_baseline']['median_ratio']:.2f}",
        ]
    )
    assert rows == expected
    assert all(
        a["wall_seconds"] / b["wall_seconds"] == pytest.approx(r, abs=1e-3)
        for a, b, r in zip(after["runs"], before["runs"], ratios)
    )
    met = sum(run["wall_seconds"] <= 45 for run in after["runs"])
    text = " ".join(SPEED.read_text().split())
    assert f"at or under 45 s in {met} of {len(after['runs'])} runs" in text
    assert all(run["store_runs"] > 0 and run["stages_run"] for run in [*after["runs"], *before["runs"]])
