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
