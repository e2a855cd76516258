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
        - data/processed/code/classifiers.json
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
