# The surrogate stages (docs/protocols.md, "The stage graph"): one dvc.yaml per stage kind, each with
# its own dvc.lock, so that DVC rewrites a short lock after each stage. They run from the project's
# folder (wdir) and read its params.yaml (vars); `dvc repro` in the project's folder runs them all.
vars:
  - ../../params.yaml
stages:
  surrogate:
    foreach: ${protocol}
    do:
      cmd: python stages/surrogate.py ${key}
      wdir: ../..  # paths are the project's, as in ../../dvc.yaml
      deps:
        - stages/_common.py
        - stages/surrogate.py
        - src/guided_exploration/__init__.py
        - src/guided_exploration/beyond/__init__.py
        - src/guided_exploration/beyond/ablations.py
        - src/guided_exploration/beyond/adaptive.py
        - src/guided_exploration/common
        - src/guided_exploration/datasets
        - src/guided_exploration/embedding/__init__.py
        - src/guided_exploration/embedding/similarity.py
        - src/guided_exploration/embedding/vectors.py
        - src/guided_exploration/method/__init__.py
        - src/guided_exploration/method/classifiers.py
        - src/guided_exploration/method/reliability.py
        - src/guided_exploration/method/surrogate
        - src/guided_exploration/protocols/__init__.py
        - src/guided_exploration/protocols/base.py
        - src/guided_exploration/protocols/budget/__init__.py
        - src/guided_exploration/protocols/budget/setup.py
        - src/guided_exploration/protocols/budget/surrogate.py
        - src/guided_exploration/protocols/count/__init__.py
        - src/guided_exploration/protocols/count/setup.py
        - src/guided_exploration/protocols/count/surrogate.py
        - src/guided_exploration/protocols/fidelity.py
        - src/guided_exploration/protocols/splits.py
        - src/guided_exploration/results/__init__.py
        - src/guided_exploration/results/stats.py
        - data/processed/protocols/${key}/contexts
        - data/processed/embedding/${item.dataset}
      params:
        - estimator
        - protocol.${key}
        - profile
        - seed
      outs:
        - data/processed/records/surrogate@${key}.json:  # its tracking record (stage track logs it)
            cache: false
        - data/processed/protocols/${key}/surrogate
