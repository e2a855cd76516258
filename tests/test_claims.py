"""The declared analysis plan and the claims table: the plan in params.yaml, the Holm
family (exactly the plan's claims of a protocol), the verdict rules on hand-made
per-predicate tables, the descriptions, and the claims of the committed run."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from guided_exploration.common.errors import DataError
from guided_exploration.results import claims, plan, stats

ROOT = Path(__file__).resolve().parents[1]
PAPER_BUDGETS = (108.0, 212.0, 316.0)
EIGHT = {"estimate", "ci_low", "ci_high", "p", "p_holm", "family", "mde", "verdict"}


@pytest.fixture(scope="module")
def analysis() -> plan.Plan:
    return plan.load(yaml.safe_load((ROOT / "params.yaml").read_text())["analysis"])


def _table(
    shifts: dict[str, float], n: int = 48, budgets=PAPER_BUDGETS, noise: float = 0.01, seed: int = 0
) -> pd.DataFrame:
    """A per-predicate table: uniform's kappas, each other estimator shifted by its value plus noise."""
    rng = np.random.default_rng(seed)
    base = rng.uniform(0.0, 0.3, (n, len(budgets)))
    rows = []
    for estimator, shift in shifts.items():
        values = base + (shift + rng.normal(0, noise, base.shape) if estimator != "uniform" else 0.0)
        for j, budget in enumerate(budgets):
            rows.append(
                pd.DataFrame(
                    {
                        "estimator": estimator,
                        "budget": budget,
                        "predicate": [f"p{i:02d}" for i in range(n)],
                        "kappa": values[:, j],
                    }
                )
            )
    return pd.concat(rows, ignore_index=True)


def _record(per_predicate: pd.DataFrame, kind: str = "budget") -> dict:
    return {"fidelity": "paper", "classifier": "reference", "kind": kind, **claims.units(per_predicate, "kappa")}


def test_the_plan_declares_the_papers_claims(analysis):
    by_id = {c.id: c for c in analysis.claims}
    assert set(by_id) == {
        "ba_vs_uniform",
        "ba+lex_vs_uniform",
        "ba+lex_vs_ba",
        "ba+lex_vs_lex",
        "lex_vs_uniform",
        "lex_vs_random",
    }
    assert by_id["lex_vs_uniform"].direction == "equivalent"
    assert all(by_id[c].levels == PAPER_BUDGETS and by_id[c].kind == "budget" for c in by_id if c != "lex_vs_random")
    assert by_id["lex_vs_random"].levels == tuple(float(n) for n in range(1, 11))
    assert {c.family for c in analysis.claims} == {"paper"}
    assert (analysis.alpha, analysis.power) == (0.05, 0.8)
    assert all(c.margin == 0.05 for c in analysis.claims)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"direction": "better"}, r"claims\[0\] \(ba_vs_uniform\)\.direction"),
        ({"margin": 0}, "margin must be a positive"),
        ({"levels": []}, "levels must be a non-empty list"),
        ({"b": "ba"}, "a and b are both"),
        ({"kind": "sweep"}, "kind must be one of"),
        ({"colour": "red"}, "unknown keys colour"),
    ],
)
def test_a_bad_plan_names_the_claim_and_key(change, message):
    config = yaml.safe_load((ROOT / "params.yaml").read_text())["analysis"]
    config["claims"][0].update(change)
    with pytest.raises(DataError, match=message):
        plan.load(config)
    config = yaml.safe_load((ROOT / "params.yaml").read_text())["analysis"]
    config["claims"].append(dict(config["claims"][0]))
    with pytest.raises(DataError, match="declared twice"):
        plan.load(config)


def test_verdict_rules_on_a_hand_made_table(analysis):
    # ba clearly above uniform, ba+lex clearly below it, lex identical to it.
    found = claims.protocol(analysis, "toy", _record(_table({"uniform": 0.0, "lex": 0.0, "ba": 0.1, "ba+lex": -0.1})))
    verdicts = {r["claim"]: r["verdict"] for r in found["claims"]}
    assert verdicts == {
        "ba_vs_uniform": plan.SUPPORTED,
        "ba+lex_vs_uniform": plan.CONTRADICTED,
        "ba+lex_vs_ba": plan.CONTRADICTED,
        "ba+lex_vs_lex": plan.CONTRADICTED,
        "lex_vs_uniform": "equivalent within +-0.05",
    }
    ba = next(r for r in found["claims"] if r["claim"] == "ba_vs_uniform")
    assert ba["estimate"] == pytest.approx(0.1, abs=0.005) and ba["ci_low"] < 0.1 < ba["ci_high"]
    assert (ba["n"], ba["wins"], ba["contrast"], ba["levels"]) == (48, 48, "ba - uniform", list(PAPER_BUDGETS))
    assert EIGHT <= set(ba) and ba["metric"] == "kappa"


def test_noisy_small_samples_are_inconclusive_with_their_detectable_effect(analysis):
    found = claims.protocol(
        analysis, "toy", _record(_table({"uniform": 0.0, "lex": 0.0, "ba": 0.02, "ba+lex": 0.02}, n=6, noise=0.3))
    )
    for row in found["claims"]:
        assert row["verdict"] == f"inconclusive (detectable: {row['mde']:.3f})"
        assert row["mde"] == pytest.approx(stats.detectable(row["sd"], 6)) and row["mde"] > 0.1
        assert row["mde_family"] > row["mde"]


def test_the_holm_family_is_exactly_the_plans_claims(analysis):
    found = claims.protocol(
        analysis,
        "toy",
        _record(_table({"uniform": 0.0, "lex": 0.01, "ba": 0.03, "ba+lex": 0.02, "random": 0.0}, noise=0.1)),
    )
    declared = [c.id for c in analysis.claims if c.kind == "budget"]
    assert [r["claim"] for r in found["claims"]] == declared
    assert {r["family_size"] for r in found["claims"]} == {len(declared)}
    assert [r["p_holm"] for r in found["claims"]] == pytest.approx(list(stats.holm([r["p"] for r in found["claims"]])))
    assert [r["p_equivalence_holm"] for r in found["claims"]] == pytest.approx(
        list(stats.holm([r["p_equivalence"] for r in found["claims"]]))
    )
    # random, a baseline, is in the table but in no claim; the count claim is not of this kind.
    assert not found["not_applicable"]
    # Without ba, the claims on ba drop out of the family, named with their reason.
    no_ba = claims.protocol(analysis, "toy", _record(_table({"uniform": 0.0, "lex": 0.01, "ba+lex": 0.02})))
    assert {r["claim"] for r in no_ba["not_applicable"]} == {"ba_vs_uniform", "ba+lex_vs_ba"}
    assert {r["reason"] for r in no_ba["not_applicable"]} == {"not run: ba"}
    assert {r["family_size"] for r in no_ba["claims"]} == {3}


def test_a_sweep_gets_the_claims_at_the_papers_budgets_and_describes_every_budget(analysis):
    budgets = (5.0, 20.0, 60.0, *PAPER_BUDGETS)
    table = _table({"uniform": 0.0, "lex": 0.0, "ba": 0.1, "ba+lex": 0.05}, budgets=budgets)
    # At the tight budgets ba falls behind: the claim (at the paper's budgets) does not see it.
    table.loc[(table["estimator"] == "ba") & (table["budget"] < 100), "kappa"] -= 0.3
    found = claims.protocol(analysis, "sweep", _record(table))
    ba = next(r for r in found["claims"] if r["claim"] == "ba_vs_uniform")
    assert ba["verdict"] == plan.SUPPORTED and ba["levels"] == list(PAPER_BUDGETS)
    cells = {d["level"]: d for d in found["descriptions"] if d["claim"] == "ba_vs_uniform"}
    assert sorted(cells) == list(budgets)
    assert cells[5.0]["estimate"] == pytest.approx(-0.2, abs=0.01) and cells[5.0]["ci_high"] < 0
    assert cells[316.0]["estimate"] == pytest.approx(0.1, abs=0.01)
    assert "budget 5 s" in claims.markdown({"plan": {"alpha": 0.05, "power": 0.8, "confidence": 0.95}, **found})
    # A protocol without one of the paper's budgets does not get the claims.
    short = claims.protocol(analysis, "short", _record(table[table["budget"] != 316.0]))
    assert not short["claims"] and {r["reason"] for r in short["not_applicable"]} == {"levels not run: 316"}


def test_exp1_claim_is_tested_over_words_and_types_are_described(analysis):
    rng = np.random.default_rng(1)
    words = {
        "red": "color",
        "blue": "color",
        "green": "color",
        "yellow": "color",
        "heavy": "weight",
        "light": "weight",
        "medium": "weight",
        "rice": "contents",
        "beans": "contents",
        "screws": "contents",
    }
    rows = []
    for n in range(1, 12):
        for word, t in words.items():
            base = rng.uniform(0.3, 0.9)
            gain = 0.1 if n < 11 else 0.0
            rows += [
                {"estimator": "random", "budget": n, "predicate": word, "kappa": base, "type": t},
                {
                    "estimator": "lex",
                    "budget": n,
                    "predicate": word,
                    "kappa": base + gain + rng.normal(0, 0.01),
                    "type": t,
                },
            ]
    found = claims.protocol(analysis, "exp1", _record(pd.DataFrame(rows), "count"))
    (claim,) = found["claims"]
    assert claim["claim"] == "lex_vs_random" and claim["family_size"] == 1 and claim["n"] == 10
    assert claim["verdict"] == plan.SUPPORTED and claim["p"] == pytest.approx(2 / 2**10)
    assert claim["estimate"] == pytest.approx(0.1, abs=0.01)
    types = {d["level"]: d for d in found["descriptions"] if d["by"] == "type"}
    assert {t: d["n"] for t, d in types.items()} == {"color": 4, "contents": 3, "weight": 3}
    assert types["contents"]["smallest_p"] == 0.25 and types["color"]["smallest_p"] == 0.125
    assert types["contents"]["coverage"] == 0.75
    levels = [d["level"] for d in found["descriptions"] if d["by"] == "level"]
    assert levels == [float(n) for n in range(1, 12)]
    text = claims.markdown({"plan": {"alpha": 0.05, "power": 0.8, "confidence": 0.95}, **found})
    assert "N = 1..10" in text and "smallest two-sided" in text


def test_the_committed_claims_are_the_plan_on_the_committed_tables(analysis):
    """reports/claims.json is what the plan gives on the committed reports/verdicts/ tables;
    the Exp 1 primary claim is there and every claim carries the keys the issue names."""
    committed = json.loads((ROOT / "reports" / "claims.json").read_text())
    rows = committed["claims"]
    assert rows and all(EIGHT <= set(r) for r in rows)
    assert all(
        r["verdict"] in (plan.SUPPORTED, plan.CONTRADICTED)
        or r["verdict"].startswith(("equivalent within +-", "inconclusive (detectable: "))
        for r in rows
    )
    assert any(r["claim"] == "lex_vs_random" and r["protocol"] == "exp1" for r in rows)
    for name in {r["protocol"] for r in rows}:
        record = json.loads((ROOT / "reports" / "verdicts" / f"{name}.json").read_text())
        again = [stats.rounded(r) for r in claims.protocol(analysis, name, record)["claims"]]
        mine = [r for r in rows if r["protocol"] == name]
        assert [(r["claim"], r["verdict"], r["p_holm"], r["estimate"]) for r in again] == [
            (r["claim"], r["verdict"], r["p_holm"], r["estimate"]) for r in mine
        ]
        assert {r["family_size"] for r in mine} == {len(mine)}


def test_the_check_stage_refuses_a_bad_plan_before_any_data_is_read(tmp_path):
    from guided_exploration.config.check import check

    params = yaml.safe_load((ROOT / "params.yaml").read_text())
    assert "exp2" in check(params, root=tmp_path)["protocols"]
    params["analysis"]["claims"][5]["direction"] = "bigger"
    with pytest.raises(DataError, match=r"analysis.claims\[5\] \(lex_vs_random\).direction"):
        check(params, root=tmp_path)


def test_the_readme_summary_of_the_claims_is_what_claims_json_says():
    """The README's "In short" paragraph after the claims table (the claims block stays in the
    README) states verdicts; each statement is checked against reports/claims.json."""
    readme = (ROOT / "README.md").read_text()
    summary = " ".join(readme[readme.index("In short: under the declared plan") :].split("\n\n")[0].split())
    rows = json.loads((ROOT / "reports" / "claims.json").read_text())["claims"]
    count = {r["protocol"]: r["verdict"] for r in rows if r["kind"] == "count"}
    budget = [r for r in rows if r["kind"] == "budget"]
    assert "Exp 1's claim is supported under both samplings" in summary
    assert set(count) == {"exp1", "exp1_random"} and set(count.values()) == {plan.SUPPORTED}
    assert "each of them comes out equivalent within +-0.05" in summary
    assert {r["verdict"] for r in budget} == {"equivalent within +-0.05"}
    assert {(r["fidelity"], r["classifier"] == "reference") for r in budget} == {
        (f, c) for f in ("paper", "authors") for c in (True, False)
    }
