# The embed stages (docs/protocols.md, "The stage graph"): one dvc.yaml per stage kind, each with
# its own dvc.lock, so that DVC rewrites a short lock after each stage. They run from the project's
# folder (wdir) and read its params.yaml (vars); `dvc repro` in the project's folder runs them all.
vars:
  - ../../params.yaml
stages:
  embed:
    foreach: ${dataset}
    do:
      cmd: python stages/embed.py ${key}
      wdir: ../..  # paths are the project's, as in ../../dvc.yaml
      deps:
        - stages/_common.py
        - stages/embed.py
        - src/guided_exploration/__init__.py
        - src/guided_exploration/common/__init__.py
        - src/guided_exploration/common/errors.py
        - src/guided_exploration/common/floats.py
        - src/guided_exploration/common/io.py
        - src/guided_exploration/common/kappa.py
        - src/guided_exploration/common/parallel.py
        - src/guided_exploration/common/plotting.py
        - src/guided_exploration/common/progress.py
        - src/guided_exploration/common/records.py
        - src/guided_exploration/common/yamlfile.py
        - src/guided_exploration/datasets
        - src/guided_exploration/embedding/__init__.py
        - src/guided_exploration/embedding/projection.py
        - src/guided_exploration/embedding/similarity.py
        - src/guided_exploration/embedding/vectors.py
        - data/processed/${key}
      params:
        - embedding
        - seed
        - dataset.${key}  # its behavior descriptions, when it has some
      outs:
        - data/processed/records/embed@${key}.json:  # its tracking record (stage track logs it)
            cache: false
        - data/processed/embedding/${key}
      plots:
        - reports/figures/${key}_embedding_mds.png:
            cache: false
      metrics:
        - reports/embedding/${key}.json:
            cache: false
