"""The data report: the dataset's headline figures, computed from the ingested tables."""

from __future__ import annotations

from guided_exploration.datasets import Dataset, agreement


def _round(x: float) -> float:
    return round(float(x), 6)


def data_report(ds: Dataset) -> dict:
    contexts = ds.contexts
    enabled = contexts[contexts["enabled"]]
    per_context = sorted(set(enabled["observations_per_object"]))
    predicates = ds.predicates
    report: dict = {
        "n_objects": int(len(ds.objects)),
        "n_contexts": int(len(enabled)),
        "observations_per_context": per_context[0] if len(per_context) == 1 else per_context,
        "n_predicates": int(len(predicates)),
        "n_contexts_in_data": int(len(contexts)),
        "excluded_contexts": list(ds.excluded_contexts),
        "n_behaviors": int(len(ds.behaviors)),
        "n_known_predicates": int(predicates["known"].sum()),
        "n_test_predicates": int(predicates["test"].sum()),
    }
    if ds.label_votes is not None:
        report["label_annotator_kappa"] = _round(agreement.label_agreement(ds.label_votes))
        report["n_label_annotators"] = int(ds.label_votes["annotator"].nunique())
    annotators = ds.behavior_annotators
    if annotators is not None:
        kept = [int(a) if str(a).isdigit() else a for a in annotators.loc[annotators["kept"], "annotator"]]
        report["n_behavior_annotators"] = int(len(annotators))
        report["behavior_annotators_kept"] = kept
        report["behavior_annotator_kappa"] = _round(agreement.mean_pairwise_kappa(ds.behavior_marks, kept))
    if ds.modality_norms is not None:
        words = set(ds.modality_norms["word"])
        report["n_norm_words"] = int(len(words))
        report["n_predicates_in_norms"] = int(predicates["predicate"].isin(words).sum())
        report["n_test_predicates_in_norms"] = int(predicates.loc[predicates["test"], "predicate"].isin(words).sum())
    if ds.predicate_types:
        report["positives_per_predicate"] = {row.predicate: int(row.n_positive) for row in predicates.itertuples()}
        report["predicate_types"] = ds.predicate_types
    return report


def markdown(name: str, report: dict) -> str:
    lines = [f"# Data report: {name}", "", "| figure | value |", "|---|---|"]
    for key, value in report.items():
        if isinstance(value, dict):
            value = ", ".join(f"{k}: {v}" for k, v in value.items())
        elif isinstance(value, list):
            value = ", ".join(map(str, value)) or "-"
        lines.append(f"| {key} | {value} |")
    return "\n".join(lines) + "\n"
