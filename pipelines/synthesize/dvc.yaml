# The synthesize stages (docs/protocols.md, "The stage graph"): one dvc.yaml per stage kind, each with
# its own dvc.lock, so that DVC rewrites a short lock after each stage. They run from the project's
# folder (wdir) and read its params.yaml (vars); `dvc repro` in the project's folder runs them all.
vars:
  - ../../params.yaml
stages:
  # The synthetic recordings (only when dataset=synthetic is selected).
  synthesize:
    foreach: ${synthesize}
    do:
      cmd: python stages/synthesize.py ${key}
      wdir: ../..  # paths are the project's, as in ../../dvc.yaml
      deps:
        - stages/_common.py
        - stages/synthesize.py
        - src/guided_exploration/__init__.py
        - src/guided_exploration/common/__init__.py
        - src/guided_exploration/common/errors.py
        - src/guided_exploration/common/floats.py
        - src/guided_exploration/common/io.py
        - src/guided_exploration/common/kappa.py
        - src/guided_exploration/common/parallel.py
        - src/guided_exploration/common/progress.py
        - src/guided_exploration/common/records.py
        - src/guided_exploration/common/yamlfile.py
        - src/guided_exploration/datasets
        - src/guided_exploration/synthetic/__init__.py
        - src/guided_exploration/synthetic/recordings.py
      params:
        - dataset.${key}.generator
      outs:
        - data/processed/records/synthesize@${key}.json:  # its tracking record (stage track logs it)
            cache: false
        - ${item.path}
