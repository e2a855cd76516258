# The fits stages (docs/protocols.md, "The stage graph"): one dvc.yaml per stage kind, each with
# its own dvc.lock, so that DVC rewrites a short lock after each stage. They run from the project's
# folder (wdir) and read its params.yaml (vars); `dvc repro` in the project's folder runs them all.
vars:
  - ../../params.yaml
stages:
  # The classifier fits of one (dataset, classifier) on the dataset's fixed split, shared by the
  # protocols that name it (`fits: fits/<name>`) and the classifier study (docs/speed.md,
  # "Shared classifier fits"): its params are the dataset's (through its folder) and its own.
  fits:
    foreach: ${fits}
    do:
      cmd: python stages/fits.py ${key}
      wdir: ../..  # paths are the project's, as in ../../dvc.yaml
      deps:
        - data/processed/code/fits.json
        - data/processed/checked.json
        - data/processed/${item.dataset}
      params:
        - fits.${key}
        - profile
      outs:
        - data/processed/records/fits@${key}.json:  # its tracking record (stage track logs it)
            cache: false
        - data/processed/fits/${key}
