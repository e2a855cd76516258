# The report stages (docs/protocols.md, "The stage graph"): one dvc.yaml per stage kind, each with
# its own dvc.lock, so that DVC rewrites a short lock after each stage. They run from the project's
# folder (wdir) and read its params.yaml (vars); `dvc repro` in the project's folder runs them all.
vars:
  - ../../params.yaml
stages:
  report:
    foreach: ${protocol}
    do:
      cmd: python stages/report.py ${key}
      wdir: ../..  # paths are the project's, as in ../../dvc.yaml
      deps:
        - stages/_common.py
        - stages/report.py
        - src/guided_exploration/__init__.py
        - src/guided_exploration/beyond/__init__.py
        - src/guided_exploration/beyond/ablations.py
        - src/guided_exploration/beyond/adaptive.py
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
        - src/guided_exploration/protocols/budget/report.py
        - src/guided_exploration/protocols/budget/setup.py
        - src/guided_exploration/protocols/count/__init__.py
        - src/guided_exploration/protocols/count/report.py
        - src/guided_exploration/protocols/count/setup.py
        - src/guided_exploration/protocols/fidelity.py
        - src/guided_exploration/protocols/splits.py
        - src/guided_exploration/results/__init__.py
        - src/guided_exploration/results/budget_summary.py
        - src/guided_exploration/results/claims.py
        - src/guided_exploration/results/count_summary.py
        - src/guided_exploration/results/figures.py
        - src/guided_exploration/results/plan.py
        - src/guided_exploration/results/scoring.py
        - src/guided_exploration/results/stats.py
        - data/processed/protocols/${key}/results
        - reports/${key}/contexts.json  # a side analysis skipped is said in summary.md
      params:
        - estimator
        - protocol.${key}
        - profile
        - seed
      outs:
        - data/processed/records/report@${key}.json:  # its tracking record (stage track logs it)
            cache: false
        - reports/${key}/summary.md:
            cache: false
        - reports/verdicts/${key}.json:
            cache: false
      metrics:
        - reports/${key}/metrics.json:
            cache: false
        - reports/${key}/summary.json:
            cache: false
      plots:
        # `value`: the protocol's primary metric (Cohen's kappa, or the authors' formula).
        - reports/${key}/series.csv:
            cache: false
            x: budget
            y: value
        - reports/${key}/figures:
            cache: false
