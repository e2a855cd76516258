# The policies stages (docs/protocols.md, "The stage graph"): one dvc.yaml per stage kind, each with
# its own dvc.lock, so that DVC rewrites a short lock after each stage. They run from the project's
# folder (wdir) and read its params.yaml (vars); `dvc repro` in the project's folder runs them all.
vars:
  - ../../params.yaml
stages:
  policies:
    foreach: ${protocol}
    do:
      cmd: python stages/policies.py ${key}
      wdir: ../..  # paths are the project's, as in ../../dvc.yaml
      deps:
        - data/processed/code/policies.json
        - data/processed/protocols/${key}/surrogate
      params:
        - protocol.${key}
        - profile
        - seed
      outs:
        - data/processed/records/policies@${key}.json:  # its tracking record (stage track logs it)
            cache: false
        - data/processed/protocols/${key}/policies.parquet
