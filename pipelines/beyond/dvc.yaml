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
        - stages/_common.py
        - stages/beyond.py
        - src/guided_exploration/__init__.py
        - src/guided_exploration/beyond
        - src/guided_exploration/common
        - src/guided_exploration/datasets
        - src/guided_exploration/embedding/__init__.py
        - src/guided_exploration/embedding/similarity.py
        - src/guided_exploration/method/__init__.py
        - src/guided_exploration/method/classifiers.py
        - src/guided_exploration/method/surrogate/__init__.py
        - src/guided_exploration/method/surrogate/base.py
        - src/guided_exploration/method/surrogate/estimators.py
        - src/guided_exploration/protocols/__init__.py
        - src/guided_exploration/protocols/base.py
        - src/guided_exploration/protocols/budget/__init__.py
        - src/guided_exploration/protocols/budget/setup.py
        - src/guided_exploration/protocols/count/__init__.py
        - src/guided_exploration/protocols/count/setup.py
        - src/guided_exploration/protocols/fidelity.py
        - src/guided_exploration/protocols/splits.py
        - src/guided_exploration/results/__init__.py
        - src/guided_exploration/results/plan.py
        - src/guided_exploration/results/stats.py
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
