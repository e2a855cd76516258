"""Stage surrogate of the count kind: v(b) per (estimator, repetition, predicate), with
every embedding Figure 3 compares (method.surrogate.values.behavior_value_table)."""

from __future__ import annotations

import pandas as pd

from guided_exploration.common.errors import DataError
from guided_exploration.embedding import similarity
from guided_exploration.embedding import vectors as embeddings
from guided_exploration.method.surrogate.values import behavior_value_table


def similarities(protocol) -> dict[str, pd.DataFrame]:
    """The pipeline's own embedding, then each backend of ``figure3_embeddings`` that
    is installed (a missing one is skipped and said)."""
    own = protocol.params["embedding"]["backend"]
    out = {own: protocol.similarity()}
    predicates = protocol.setup.predicates
    for name, config in (protocol.config.get("figure3_embeddings") or {}).items():
        if name == own:
            continue
        try:
            kv = embeddings.load_backend(config, words=predicates)
        except (ImportError, DataError) as exc:
            print(f"figure 3: embedding {name!r} skipped: {exc}")
            continue
        vectors, _ = embeddings.predicate_vectors(kv, predicates)
        out[name] = similarity.poscos_matrix(vectors, predicates)
    return out


def run(protocol, tables: dict[str, pd.DataFrame]) -> dict[str, pd.DataFrame]:
    """``behavior_values`` from the contexts stage's ``tables``."""
    estimator = protocol.params["estimator"]
    settings = {**estimator, "k": protocol.config.get("k", estimator["k"]), "ties": protocol.fidelity.ties}
    ds = protocol.ds
    enabled = ds.contexts[ds.contexts["enabled"]]
    extras = {
        "context_modality": enabled.set_index("context")["modality"],
        "norms": None if ds.modality_norms is None else ds.modality_norms.set_index("word"),
        "behavior_similarity": protocol.behavior_similarity(),
    }
    values = behavior_value_table(
        protocol.setup, tables["reliability"], similarities(protocol), protocol.estimators, settings, extras
    )
    return {"behavior_values": values}
