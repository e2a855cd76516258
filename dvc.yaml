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
        - src/guided_exploration/extractors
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
    foreach: ${protocol}
    do:
      cmd: python stages/contexts.py ${key}
      deps:
        - stages/contexts.py
        - src/guided_exploration/experiments.py
        - src/guided_exploration/exp1.py
        - src/guided_exploration/exp2.py
        - src/guided_exploration/reliability.py
        - src/guided_exploration/classifiers.py
        - src/guided_exploration/structure.py
        - src/guided_exploration/projection.py
        - data/processed/${item.dataset}
        - data/processed/embedding/${item.dataset}
      params:
        - protocol.${key}
        - seed
      outs:
        - data/processed/${key}/contexts
      metrics:
        - reports/${key}/contexts.json:
            cache: false

  surrogate:
    foreach: ${protocol}
    do:
      cmd: python stages/surrogate.py ${key}
      deps:
        - stages/surrogate.py
        - src/guided_exploration/surrogate.py
        - src/guided_exploration/similarity.py
        - data/processed/${key}/contexts
        - data/processed/embedding/${item.dataset}
      params:
        - estimator
        - protocol.${key}
        - seed
      outs:
        - data/processed/${key}/surrogate

  policies:
    foreach: ${protocol}
    do:
      cmd: python stages/policies.py ${key}
      deps:
        - stages/policies.py
        - src/guided_exploration/policies.py
        - data/processed/${key}/surrogate
      params:
        - protocol.${key}
        - seed
      outs:
        - data/processed/${key}/policies.parquet

  evaluate:
    foreach: ${protocol}
    do:
      cmd: python stages/evaluate.py ${key}
      deps:
        - stages/evaluate.py
        - src/guided_exploration/evaluation.py
        - src/guided_exploration/decision.py
        - src/guided_exploration/combine.py
        - src/guided_exploration/classifiers.py
        - src/guided_exploration/scoring.py
        - data/processed/${key}/contexts
        - data/processed/${key}/policies.parquet
      params:
        - protocol.${key}
      outs:
        - data/processed/${key}/results

  report:
    foreach: ${protocol}
    do:
      cmd: python stages/report.py ${key}
      deps:
        - stages/report.py
        - src/guided_exploration/figures.py
        - data/processed/${key}/results
      params:
        - estimator.value
        - protocol.${key}
      outs:
        - reports/${key}/summary.md:
            cache: false
      metrics:
        - reports/${key}/metrics.json:
            cache: false
        - reports/${key}/summary.json:
            cache: false
      plots:
        - reports/${key}/series.csv:
            cache: false

  classifiers:
    # The Exp 2 classifier study (README "Classifier options"): candidates x combinations,
    # chosen on O_E's known predicates only; the O_U ceiling reported beside.
    cmd: python stages/classifiers.py
    deps:
      - stages/classifiers.py
      - src/guided_exploration
      - data/processed/${protocol.exp2.dataset}
    params:
      - classifier_study
      - protocol.exp2.dataset
      - protocol.exp2.predicates
    outs:
      - reports/exp2/classifiers.md:
          cache: false
      - reports/figures/exp2_classifiers.png:
          cache: false
    metrics:
      - reports/exp2/classifiers.json:
          cache: false

  synthesize:
    cmd: python stages/synthesize.py
    deps:
      - stages/synthesize.py
      - src/guided_exploration/synthetic.py
      - conf/dataset/synthetic.yaml
    params:
      - dataset
    outs:
      - data/synthetic

# The figures (written by the stages above) and the CSV series, for `dvc plots show/diff`.

plots:
  - reports/exp2/series.csv:
      template: linear
      x: budget
      y: kappa
  - reports/exp1/series.csv:
      template: linear
      x: n_behaviors
      y: kappa
  - reports/figures/exp2_kappa_by_budget.png
  - reports/figures/exp2_classifiers.png
  - reports/figures/exp1_kappa_by_behaviors.png
  - reports/figures/exp1_kappa_n1.png
  - reports/figures/ispy32_sensorimotor_mds.png
  - reports/figures/icra2014_sensorimotor_mds.png
  - reports/figures/ispy32_embedding_mds.png
  - reports/figures/icra2014_embedding_mds.png
