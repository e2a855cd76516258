# The evaluate stages (docs/protocols.md, "The stage graph"): one dvc.yaml per stage kind, each with
# its own dvc.lock, so that DVC rewrites a short lock after each stage. They run from the project's
# folder (wdir) and read its params.yaml (vars); `dvc repro` in the project's folder runs them all.
vars:
  - ../../params.yaml
stages:
  evaluate:
    foreach: ${protocol}
    do:
      cmd: python stages/evaluate.py ${key}
      wdir: ../..  # paths are the project's, as in ../../dvc.yaml
      deps:
        - data/processed/code/evaluate.json
        - data/processed/protocols/${key}/contexts
        - data/processed/protocols/${key}/policies.parquet
        - data/processed/${item.fits}
      params:
        - protocol.${key}
        - profile
      outs:
        - data/processed/records/evaluate@${key}.json:  # its tracking record (stage track logs it)
            cache: false
        - data/processed/protocols/${key}/results
