# The fetch stages (docs/protocols.md, "The stage graph"): one dvc.yaml per stage kind, each with
# its own dvc.lock, so that DVC rewrites a short lock after each stage. They run from the project's
# folder (wdir) and read its params.yaml (vars); `dvc repro` in the project's folder runs them all.
vars:
  - ../../params.yaml
stages:
  fetch:
    foreach: ${sources}
    do:
      cmd: python stages/fetch.py ${key}
      wdir: ../..  # paths are the project's, as in ../../dvc.yaml
      deps:
        - stages/_common.py
        - stages/fetch.py
        - src/guided_exploration/__init__.py
        - src/guided_exploration/common/__init__.py
        - src/guided_exploration/common/errors.py
        - src/guided_exploration/common/io.py
        - src/guided_exploration/common/parallel.py
        - src/guided_exploration/common/records.py
        - src/guided_exploration/common/yamlfile.py
        - src/guided_exploration/sources.py
        - data/manifests/${key}.sha256
      params:
        - sources.${key}
      outs:
        - data/processed/records/fetch@${key}.json:  # its tracking record (stage track logs it)
            cache: false
        - data/raw/${key}
