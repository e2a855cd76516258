# The ingest stages (docs/protocols.md, "The stage graph"): one dvc.yaml per stage kind, each with
# its own dvc.lock, so that DVC rewrites a short lock after each stage. They run from the project's
# folder (wdir) and read its params.yaml (vars); `dvc repro` in the project's folder runs them all.
vars:
  - ../../params.yaml
stages:
  ingest:
    foreach: ${dataset}
    do:
      cmd: python stages/ingest.py ${key}
      wdir: ../..  # paths are the project's, as in ../../dvc.yaml
      deps:
        - stages/_common.py
        - stages/ingest.py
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
        - src/guided_exploration/results/__init__.py
        - src/guided_exploration/results/data_report.py
        - data/processed/checked.json
        - ${item.path}
      params:
        - dataset.${key}
      outs:
        - data/processed/records/ingest@${key}.json:  # its tracking record (stage track logs it)
            cache: false
        - data/processed/${key}
        - reports/data/${key}.md:
            cache: false
      metrics:
        - reports/data/${key}.json:
            cache: false
