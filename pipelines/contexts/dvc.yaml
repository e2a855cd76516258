# The contexts stages (docs/protocols.md, "The stage graph"): one dvc.yaml per stage kind, each with
# its own dvc.lock, so that DVC rewrites a short lock after each stage. They run from the project's
# folder (wdir) and read its params.yaml (vars); `dvc repro` in the project's folder runs them all.
vars:
  - ../../params.yaml
stages:
  contexts:
    foreach: ${protocol}
    do:
      cmd: python stages/contexts.py ${key}
      wdir: ../..  # paths are the project's, as in ../../dvc.yaml
      deps:
        - data/processed/code/contexts.json
        - data/processed/checked.json
        - data/processed/${item.dataset}
        - data/processed/embedding/${item.dataset}
        - data/processed/${item.fits}  # its fit set, or its dataset's folder (above) when it fits its own
      params:
        - protocol.${key}
        - profile
        - seed
      outs:
        - data/processed/records/contexts@${key}.json:  # its tracking record (stage track logs it)
            cache: false
        - data/processed/protocols/${key}/contexts
      plots:
        - reports/${key}/sensorimotor_mds.png:
            cache: false
      metrics:
        - reports/${key}/contexts.json:
            cache: false
