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
        - stages/_common.py
        - stages/contexts.py
        - src/guided_exploration/__init__.py
        - src/guided_exploration/beyond/__init__.py
        - src/guided_exploration/beyond/ablations.py
        - src/guided_exploration/beyond/adaptive.py
        - src/guided_exploration/common
        - src/guided_exploration/datasets
        - src/guided_exploration/embedding/__init__.py
        - src/guided_exploration/embedding/projection.py
        - src/guided_exploration/embedding/similarity.py
        - src/guided_exploration/embedding/structure.py
        - src/guided_exploration/method/__init__.py
        - src/guided_exploration/method/classifiers.py
        - src/guided_exploration/method/decision.py
        - src/guided_exploration/method/evaluation.py
        - src/guided_exploration/method/fits.py
        - src/guided_exploration/method/reliability.py
        - src/guided_exploration/method/surrogate/__init__.py
        - src/guided_exploration/method/surrogate/base.py
        - src/guided_exploration/method/surrogate/estimators.py
        - src/guided_exploration/protocols/__init__.py
        - src/guided_exploration/protocols/base.py
        - src/guided_exploration/protocols/budget/__init__.py
        - src/guided_exploration/protocols/budget/contexts.py
        - src/guided_exploration/protocols/budget/fits.py
        - src/guided_exploration/protocols/budget/setup.py
        - src/guided_exploration/protocols/count/__init__.py
        - src/guided_exploration/protocols/count/contexts.py
        - src/guided_exploration/protocols/count/setup.py
        - src/guided_exploration/protocols/fidelity.py
        - src/guided_exploration/protocols/splits.py
        - src/guided_exploration/results/__init__.py
        - src/guided_exploration/results/stats.py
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
