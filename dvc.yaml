stages:
  fetch:
    cmd: python stages/fetch.py
    deps:
      - stages/fetch.py
      - stages/_common.py
      - src/guided_exploration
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
        - stages/_common.py
        - src/guided_exploration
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
        - stages/_common.py
        - src/guided_exploration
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
        - stages/_common.py
        - src/guided_exploration
        - data/processed/${item.dataset}
        - data/processed/embedding/${item.dataset}
      params:
        - protocol.${key}
        - seed
      outs:
        - data/processed/${key}/contexts
        - reports/${key}/sensorimotor_mds.png:
            cache: false
      metrics:
        - reports/${key}/contexts.json:
            cache: false

  surrogate:
    foreach: ${protocol}
    do:
      cmd: python stages/surrogate.py ${key}
      deps:
        - stages/surrogate.py
        - stages/_common.py
        - src/guided_exploration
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
        - stages/_common.py
        - src/guided_exploration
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
        - stages/_common.py
        - src/guided_exploration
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
        - stages/_common.py
        - src/guided_exploration
        - data/processed/${key}/results
      params:
        - estimator.value
        - protocol.${key}
      outs:
        - reports/${key}/summary.md:
            cache: false
        - reports/${key}/figures:
            cache: false
      metrics:
        - reports/${key}/metrics.json:
            cache: false
        - reports/${key}/summary.json:
            cache: false
      plots:
        - reports/${key}/series.csv:
            cache: false

  claims:
    cmd: python stages/claims.py
    deps:
      - stages/claims.py
      - stages/_common.py
      - src/guided_exploration
      - reports/exp1/summary.json
      - reports/exp1_random/summary.json
      - reports/exp2/summary.json
      - reports/exp2_authors/summary.json
      - reports/exp2_balanced/summary.json
      - reports/exp2_authors_balanced/summary.json
    params:
      - protocol
    outs:
      - reports/claims.md:
          cache: false
    metrics:
      - reports/claims.json:
          cache: false

  # Every protocol's results into MLflow, whether DVC ran or skipped the stages above.
  track:
    cmd: python stages/track.py
    always_changed: true
    deps:
      - stages/track.py
      - stages/_common.py
      - src/guided_exploration
      - reports/claims.json
    params:
      - protocol

  classifiers:
    # The Exp 2 classifier study (README "Classifier options"): candidates x combinations,
    # chosen on O_E's known predicates only; the O_U ceiling reported beside.
    cmd: python stages/classifiers.py
    deps:
      - stages/classifiers.py
      - stages/_common.py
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
      - stages/_common.py
      - src/guided_exploration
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
  - reports/exp2_authors/series.csv:
      template: linear
      x: budget
      y: kappa_reference
  - reports/exp2_balanced/series.csv:
      template: linear
      x: budget
      y: kappa
  - reports/exp2_authors_balanced/series.csv:
      template: linear
      x: budget
      y: kappa_reference
  - reports/exp1/series.csv:
      template: linear
      x: n_behaviors
      y: kappa
  - reports/exp1_random/series.csv:
      template: linear
      x: n_behaviors
      y: kappa
  - reports/exp2/figures
  - reports/exp2_authors/figures
  - reports/exp2_balanced/figures
  - reports/exp2_authors_balanced/figures
  - reports/exp1/figures
  - reports/exp1_random/figures
  - reports/figures/exp2_classifiers.png
  - reports/exp2/sensorimotor_mds.png
  - reports/exp1/sensorimotor_mds.png
  - reports/figures/ispy32_embedding_mds.png
  - reports/figures/icra2014_embedding_mds.png
