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
        - data/processed/code/report.json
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
