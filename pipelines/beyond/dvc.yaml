# The beyond stages (docs/protocols.md, "The stage graph"): one dvc.yaml per stage kind, each with
# its own dvc.lock, so that DVC rewrites a short lock after each stage. They run from the project's
# folder (wdir) and read its params.yaml (vars); `dvc repro` in the project's folder runs them all.
vars:
  - ../../params.yaml
stages:
  # Beyond the paper on a budget protocol (docs/beyond.md): adaptive test-time
  # exploration against the fixed policy, the annotation-free priors against the
  # annotators, the authors' unpublished ablations.
  beyond:
    foreach: ${beyond}
    do:
      cmd: python stages/beyond.py ${key}
      wdir: ../..  # paths are the project's, as in ../../dvc.yaml
      deps:
        - data/processed/code/beyond.json
        - data/processed/protocols/${key}/results
        - data/processed/protocols/${key}/surrogate
        - data/processed/protocols/${key}/policies.parquet
      params:
        - beyond.${key}
        - protocol.${key}
        - estimator
        - profile
        - seed
      outs:
        - data/processed/records/beyond@${key}.json:  # its tracking record (stage track logs it)
            cache: false
        - reports/${key}/beyond.md:
            cache: false
        - reports/verdicts/${key}.beyond.json:
            cache: false
      metrics:
        - reports/${key}/adaptive.json:
            cache: false
        - reports/${key}/adaptive_tests.json:
            cache: false
        - reports/${key}/priors.json:
            cache: false
        - reports/${key}/ablations.json:
            cache: false
      plots:
        - reports/figures/${key}_kappa_vs_seconds.png:
            cache: false
