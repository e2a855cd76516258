# The classifiers stages (docs/protocols.md, "The stage graph"): one dvc.yaml per stage kind, each with
# its own dvc.lock, so that DVC rewrites a short lock after each stage. They run from the project's
# folder (wdir) and read its params.yaml (vars); `dvc repro` in the project's folder runs them all.
vars:
  - ../../params.yaml
stages:
  # The classifier study of a budget protocol (docs/results.md, "Exp 2 classifier study"): candidates x
  # combinations, chosen on O_E's known predicates only; the O_U ceiling reported beside.
  classifiers:
    foreach: ${classifier_study}
    do:
      cmd: python stages/classifiers.py ${key}
      wdir: ../..  # paths are the project's, as in ../../dvc.yaml
      deps:
        - stages/_common.py
        - stages/classifiers.py
        - src/guided_exploration/__init__.py
        - src/guided_exploration/beyond/__init__.py
        - src/guided_exploration/beyond/ablations.py
        - src/guided_exploration/beyond/adaptive.py
        - src/guided_exploration/common
        - src/guided_exploration/datasets
        - src/guided_exploration/embedding/__init__.py
        - src/guided_exploration/embedding/similarity.py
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
        - src/guided_exploration/protocols/budget/fits.py
        - src/guided_exploration/protocols/budget/setup.py
        - src/guided_exploration/protocols/classifier_study.py
        - src/guided_exploration/protocols/count/__init__.py
        - src/guided_exploration/protocols/count/setup.py
        - src/guided_exploration/protocols/fidelity.py
        - src/guided_exploration/protocols/splits.py
        - src/guided_exploration/results/__init__.py
        - src/guided_exploration/results/stats.py
        - data/processed/${item.dataset}
        - data/processed/fits  # read for a candidate whose classifier is a fit set's
      params:
        - classifier_study.${key}
        - protocol.${key}.dataset
        - protocol.${key}.predicates
      outs:
        - data/processed/records/classifiers@${key}.json:  # its tracking record (stage track logs it)
            cache: false
        - reports/${key}/classifiers.md:
            cache: false
      plots:
        - reports/figures/${key}_classifiers.png:
            cache: false
      metrics:
        - reports/${key}/classifiers.json:
            cache: false
