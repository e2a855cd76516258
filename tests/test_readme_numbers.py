"""The numbers the README's "Power: tight budgets and repeated splits" section states in
prose are those of the committed reports (metrics.json, claims.json), so a rerun that
moves them fails here instead of leaving the prose stale."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _section(title: str) -> str:
    readme = (ROOT / "README.md").read_text()
    start = readme.index(title)
    end = readme.find("\n## ", start + 1)
    body = readme[start:end if end != -1 else None]
    return " ".join(body.split())


def _metrics(protocol: str) -> dict:
    return json.loads((ROOT / "reports" / protocol / "metrics.json").read_text())


def _claims() -> list[dict]:
    return json.loads((ROOT / "reports" / "claims.json").read_text())["claims"]


def _d(metrics: dict, estimator: str, budget: str) -> str:
    return f"{metrics[estimator][budget]['vs_uniform']['diff']:+.3f}"


@pytest.fixture(scope="module")
def power() -> str:
    return _section("### Power: tight budgets and repeated splits")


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
