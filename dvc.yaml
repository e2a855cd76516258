stages:
  fetch:
    cmd: python stages/fetch.py
    deps:
      - stages/fetch.py
      - src/guided_exploration/sources.py
      - data/manifests
    params:
      - sources
    outs:
      - data/raw

  ingest:
    foreach: ${dataset}
    do:
      cmd: python stages/ingest.py ${key}
      deps:
        - stages/ingest.py
        - src/guided_exploration/datasets
        - src/guided_exploration/report.py
        - src/guided_exploration/agreement.py
        - ${item.path}
      params:
        - dataset.${key}
      outs:
        - data/processed/${key}
        - reports/data/${key}.md:
            cache: false
      metrics:
        - reports/data/${key}.json:
            cache: false

  embed:
    foreach: ${dataset}
    do:
      cmd: python stages/embed.py ${key}
      deps:
        - stages/embed.py
        - src/guided_exploration/embeddings.py
        - src/guided_exploration/similarity.py
        - src/guided_exploration/projection.py
        - data/processed/${key}
      params:
        - embedding
        - seed
      outs:
        - data/processed/embedding/${key}
        - reports/figures/${key}_embedding_mds.png:
            cache: false
      metrics:
        - reports/embedding/${key}.json:
            cache: false

  contexts:
    cmd: python stages/contexts.py
    deps:
      - stages/contexts.py
      - src/guided_exploration/reliability.py
      - src/guided_exploration/classifiers.py
      - src/guided_exploration/structure.py
      - src/guided_exploration/projection.py
      - data/processed/${protocol.exp2.dataset}
      - data/processed/embedding/${protocol.exp2.dataset}
    params:
      - classifier
      - protocol.exp2.dataset
      - seed
    outs:
      - data/processed/exp2/reliability.parquet
      - reports/figures/${protocol.exp2.dataset}_sensorimotor_mds.png:
          cache: false
    metrics:
      - reports/exp2/contexts.json:
          cache: false

  surrogate:
    cmd: python stages/surrogate.py
    deps:
      - stages/surrogate.py
      - src/guided_exploration/surrogate.py
      - src/guided_exploration/similarity.py
      - data/processed/exp2/reliability.parquet
      - data/processed/embedding/${protocol.exp2.dataset}
    params:
      - estimator
      - protocol.exp2.dataset
      - protocol.exp2.predicates
      - protocol.exp2.repetitions
      - seed
    outs:
      - data/processed/exp2/surrogate

  policies:
    cmd: python stages/policies.py
    deps:
      - stages/policies.py
      - src/guided_exploration/policies.py
      - data/processed/exp2/surrogate
    params:
      - protocol.exp2
      - seed
    outs:
      - data/processed/exp2/policies.parquet

  evaluate:
    cmd: python stages/evaluate.py
    deps:
      - stages/evaluate.py
      - src/guided_exploration/evaluation.py
      - src/guided_exploration/classifiers.py
      - src/guided_exploration/decision.py
      - src/guided_exploration/exp2.py
      - data/processed/exp2/policies.parquet
    params:
      - classifier
    outs:
      - data/processed/exp2/results

  report:
    cmd: python stages/report.py
    deps:
      - stages/report.py
      - src/guided_exploration/figures.py
      - data/processed/exp2/results
    params:
      - estimator.value
    outs:
      - reports/exp2/summary.md:
          cache: false
      - reports/figures/exp2_kappa_by_budget.png:
          cache: false
    metrics:
      - reports/exp2/metrics.json:
          cache: false
    plots:
      - reports/exp2/kappa_by_budget.csv:
          cache: false
          template: linear
          x: budget
          y: kappa

