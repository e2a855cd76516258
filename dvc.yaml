stages:
  # One stage per upstream source of the selected datasets (none for custom, raw, synthetic).
  fetch:
    foreach: ${sources}
    do:
      cmd: python stages/fetch.py ${key}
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

  # The configuration, before any data is read: clear errors instead of missing paths.
  check:
    cmd: python stages/check.py
    deps:
      - stages/_common.py
      - stages/check.py
      - src/guided_exploration/__init__.py
      - src/guided_exploration/beyond/__init__.py
      - src/guided_exploration/beyond/ablations.py
      - src/guided_exploration/beyond/adaptive.py
      - src/guided_exploration/common
      - src/guided_exploration/config/__init__.py
      - src/guided_exploration/config/check.py
      - src/guided_exploration/datasets
      - src/guided_exploration/embedding/__init__.py
      - src/guided_exploration/embedding/similarity.py
      - src/guided_exploration/method/__init__.py
      - src/guided_exploration/method/classifiers.py
      - src/guided_exploration/method/surrogate/__init__.py
      - src/guided_exploration/method/surrogate/base.py
      - src/guided_exploration/method/surrogate/estimators.py
      - src/guided_exploration/protocols/__init__.py
      - src/guided_exploration/protocols/base.py
      - src/guided_exploration/protocols/budget/__init__.py
      - src/guided_exploration/protocols/budget/setup.py
      - src/guided_exploration/protocols/count/__init__.py
      - src/guided_exploration/protocols/count/setup.py
      - src/guided_exploration/protocols/fidelity.py
      - src/guided_exploration/protocols/splits.py
      - src/guided_exploration/results/__init__.py
      - src/guided_exploration/results/plan.py
      - src/guided_exploration/results/stats.py
      # The whole file, not a list of keys: it checks every block (the fit sets' too), so a
      # change to any of them reruns it (its output is the same when the change is valid).
      - params.yaml
    outs:
      - data/processed/checked.json

  ingest:
    foreach: ${dataset}
    do:
      cmd: python stages/ingest.py ${key}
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

  embed:
    foreach: ${dataset}
    do:
      cmd: python stages/embed.py ${key}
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

  # The classifier fits of one (dataset, classifier) on the dataset's fixed split, shared by the
  # protocols that name it (`fits: fits/<name>`) and the classifier study (docs/speed.md,
  # "Shared classifier fits"): its params are the dataset's (through its folder) and its own.
  fits:
    foreach: ${fits}
    do:
      cmd: python stages/fits.py ${key}
      deps:
        - stages/_common.py
        - stages/fits.py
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
        - src/guided_exploration/protocols/count/__init__.py
        - src/guided_exploration/protocols/count/setup.py
        - src/guided_exploration/protocols/fidelity.py
        - src/guided_exploration/protocols/splits.py
        - src/guided_exploration/results/__init__.py
        - src/guided_exploration/results/stats.py
        - data/processed/checked.json
        - data/processed/${item.dataset}
      params:
        - fits.${key}
        - profile
      outs:
        - data/processed/records/fits@${key}.json:  # its tracking record (stage track logs it)
            cache: false
        - data/processed/fits/${key}

  contexts:
    foreach: ${protocol}
    do:
      cmd: python stages/contexts.py ${key}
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

  surrogate:
    foreach: ${protocol}
    do:
      cmd: python stages/surrogate.py ${key}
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

  policies:
    foreach: ${protocol}
    do:
      cmd: python stages/policies.py ${key}
      deps:
        - stages/_common.py
        - stages/policies.py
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
        - src/guided_exploration/method/policies.py
        - src/guided_exploration/method/surrogate/__init__.py
        - src/guided_exploration/method/surrogate/base.py
        - src/guided_exploration/method/surrogate/estimators.py
        - src/guided_exploration/method/walk_kernel.py
        - src/guided_exploration/protocols/__init__.py
        - src/guided_exploration/protocols/base.py
        - src/guided_exploration/protocols/budget/__init__.py
        - src/guided_exploration/protocols/budget/policies.py
        - src/guided_exploration/protocols/budget/setup.py
        - src/guided_exploration/protocols/count/__init__.py
        - src/guided_exploration/protocols/count/policies.py
        - src/guided_exploration/protocols/count/setup.py
        - src/guided_exploration/protocols/fidelity.py
        - src/guided_exploration/protocols/splits.py
        - src/guided_exploration/results/__init__.py
        - src/guided_exploration/results/stats.py
        - data/processed/protocols/${key}/surrogate
      params:
        - protocol.${key}
        - profile
        - seed
      outs:
        - data/processed/records/policies@${key}.json:  # its tracking record (stage track logs it)
            cache: false
        - data/processed/protocols/${key}/policies.parquet

  evaluate:
    foreach: ${protocol}
    do:
      cmd: python stages/evaluate.py ${key}
      deps:
        - stages/_common.py
        - stages/evaluate.py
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
        - src/guided_exploration/protocols/budget/evaluate.py
        - src/guided_exploration/protocols/budget/fits.py
        - src/guided_exploration/protocols/budget/setup.py
        - src/guided_exploration/protocols/count/__init__.py
        - src/guided_exploration/protocols/count/evaluate.py
        - src/guided_exploration/protocols/count/setup.py
        - src/guided_exploration/protocols/fidelity.py
        - src/guided_exploration/protocols/splits.py
        - src/guided_exploration/results/__init__.py
        - src/guided_exploration/results/scoring.py
        - src/guided_exploration/results/stats.py
        - data/processed/protocols/${key}/contexts
        - data/processed/protocols/${key}/policies.parquet
        - data/processed/${item.fits}
      params:
        - protocol.${key}
        - profile
      outs:
        - data/processed/records/evaluate@${key}.json:  # its tracking record (stage track logs it)
            cache: false
        - data/processed/protocols/${key}/results

  report:
    foreach: ${protocol}
    do:
      cmd: python stages/report.py ${key}
      deps:
        - stages/_common.py
        - stages/report.py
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
        - src/guided_exploration/method/surrogate/__init__.py
        - src/guided_exploration/method/surrogate/base.py
        - src/guided_exploration/method/surrogate/estimators.py
        - src/guided_exploration/protocols/__init__.py
        - src/guided_exploration/protocols/base.py
        - src/guided_exploration/protocols/budget/__init__.py
        - src/guided_exploration/protocols/budget/report.py
        - src/guided_exploration/protocols/budget/setup.py
        - src/guided_exploration/protocols/count/__init__.py
        - src/guided_exploration/protocols/count/report.py
        - src/guided_exploration/protocols/count/setup.py
        - src/guided_exploration/protocols/fidelity.py
        - src/guided_exploration/protocols/splits.py
        - src/guided_exploration/results/__init__.py
        - src/guided_exploration/results/budget_summary.py
        - src/guided_exploration/results/claims.py
        - src/guided_exploration/results/count_summary.py
        - src/guided_exploration/results/figures.py
        - src/guided_exploration/results/plan.py
        - src/guided_exploration/results/scoring.py
        - src/guided_exploration/results/stats.py
        - data/processed/protocols/${key}/results
        - reports/${key}/contexts.json  # a side analysis skipped is said in summary.md
      params:
        - estimator
        - protocol.${key}
        - profile
        - seed
      outs:
        - data/processed/records/report@${key}.json:  # its tracking record (stage track logs it)
            cache: false
        - reports/${key}/summary.md:
            cache: false
        - reports/verdicts/${key}.json:
            cache: false
      metrics:
        - reports/${key}/metrics.json:
            cache: false
        - reports/${key}/summary.json:
            cache: false
      plots:
        # `value`: the protocol's primary metric (Cohen's kappa, or the authors' formula).
        - reports/${key}/series.csv:
            cache: false
            x: budget
            y: value
        - reports/${key}/figures:
            cache: false

  # The declared analysis plan (params `analysis`) tested on every reported protocol
  # (reports/verdicts/ holds each protocol's per-predicate table, written by its report stage).
  claims:
    cmd: python stages/claims.py
    deps:
      - stages/_common.py
      - stages/claims.py
      - src/guided_exploration/__init__.py
      - src/guided_exploration/common/__init__.py
      - src/guided_exploration/common/errors.py
      - src/guided_exploration/common/io.py
      - src/guided_exploration/common/parallel.py
      - src/guided_exploration/common/records.py
      - src/guided_exploration/common/seeding.py
      - src/guided_exploration/common/yamlfile.py
      - src/guided_exploration/method/__init__.py
      - src/guided_exploration/method/classifiers.py
      - src/guided_exploration/results/__init__.py
      - src/guided_exploration/results/claims.py
      - src/guided_exploration/results/plan.py
      - src/guided_exploration/results/stats.py
      - reports/verdicts
    params:
      - analysis
      - protocol  # which protocols' tables it reads
    outs:
      - data/processed/records/claims.json:  # its tracking record (stage track logs it)
          cache: false
      - reports/claims.md:
          cache: false
    metrics:
      - reports/claims.json:
          cache: false

  # Controls with a known answer (docs/results.md, "Controls with a known answer"): synthetic datasets made in memory,
  # a planted positive and a null through the budget protocol's functions, the plan's
  # claims against uniform tested on them, and the power curve. Reads no data.
  controls:
    cmd: python stages/controls.py
    deps:
      - stages/_common.py
      - stages/controls.py
      - src/guided_exploration/__init__.py
      - src/guided_exploration/beyond/__init__.py
      - src/guided_exploration/beyond/ablations.py
      - src/guided_exploration/beyond/adaptive.py
      - src/guided_exploration/common
      - src/guided_exploration/datasets
      - src/guided_exploration/embedding/__init__.py
      - src/guided_exploration/embedding/similarity.py
      - src/guided_exploration/method
      - src/guided_exploration/protocols/__init__.py
      - src/guided_exploration/protocols/base.py
      - src/guided_exploration/protocols/budget/__init__.py
      - src/guided_exploration/protocols/budget/contexts.py
      - src/guided_exploration/protocols/budget/evaluate.py
      - src/guided_exploration/protocols/budget/fits.py
      - src/guided_exploration/protocols/budget/policies.py
      - src/guided_exploration/protocols/budget/setup.py
      - src/guided_exploration/protocols/controls.py
      - src/guided_exploration/protocols/controls_report.py
      - src/guided_exploration/protocols/count/__init__.py
      - src/guided_exploration/protocols/count/setup.py
      - src/guided_exploration/protocols/fidelity.py
      - src/guided_exploration/protocols/splits.py
      - src/guided_exploration/results/__init__.py
      - src/guided_exploration/results/plan.py
      - src/guided_exploration/results/scoring.py
      - src/guided_exploration/results/stats.py
      - src/guided_exploration/synthetic/__init__.py
      - src/guided_exploration/synthetic/features.py
    params:
      - controls
      - analysis
      - estimator
      - profile
    outs:
      - data/processed/records/controls.json:  # its tracking record (stage track logs it)
          cache: false
      - reports/controls.md:
          cache: false
    metrics:
      - reports/controls.json:
          cache: false
    plots:
      - reports/figures/controls_power.png:
          cache: false

  # Every protocol's results into MLflow, whether DVC ran or skipped the stages above.
  track:
    cmd: python stages/track.py
    always_changed: true
    deps:
      - stages/_common.py
      - stages/track.py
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
      - src/guided_exploration/method/surrogate/__init__.py
      - src/guided_exploration/method/surrogate/base.py
      - src/guided_exploration/method/surrogate/estimators.py
      - src/guided_exploration/protocols/__init__.py
      - src/guided_exploration/protocols/base.py
      - src/guided_exploration/protocols/budget/__init__.py
      - src/guided_exploration/protocols/budget/setup.py
      - src/guided_exploration/protocols/count/__init__.py
      - src/guided_exploration/protocols/count/setup.py
      - src/guided_exploration/protocols/fidelity.py
      - src/guided_exploration/protocols/splits.py
      - src/guided_exploration/results/__init__.py
      - src/guided_exploration/results/stats.py
      - src/guided_exploration/tracking
      - reports/claims.json
      # Every stage's record: track runs after the stages claims does not read (the
      # classifier study, the controls), so the store holds what this run produced.
      - data/processed/records
      # The whole file: it logs the protocols', estimators', embedding's, beyond's settings
      # beside the results (it always runs; DVC records what it read).
      - params.yaml

  # Beyond the paper on a budget protocol (docs/beyond.md): adaptive test-time
  # exploration against the fixed policy, the annotation-free priors against the
  # annotators, the authors' unpublished ablations.
  beyond:
    foreach: ${beyond}
    do:
      cmd: python stages/beyond.py ${key}
      deps:
        - stages/_common.py
        - stages/beyond.py
        - src/guided_exploration/__init__.py
        - src/guided_exploration/beyond
        - src/guided_exploration/common
        - src/guided_exploration/datasets
        - src/guided_exploration/embedding/__init__.py
        - src/guided_exploration/embedding/similarity.py
        - src/guided_exploration/method/__init__.py
        - src/guided_exploration/method/classifiers.py
        - src/guided_exploration/method/surrogate/__init__.py
        - src/guided_exploration/method/surrogate/base.py
        - src/guided_exploration/method/surrogate/estimators.py
        - src/guided_exploration/protocols/__init__.py
        - src/guided_exploration/protocols/base.py
        - src/guided_exploration/protocols/budget/__init__.py
        - src/guided_exploration/protocols/budget/setup.py
        - src/guided_exploration/protocols/count/__init__.py
        - src/guided_exploration/protocols/count/setup.py
        - src/guided_exploration/protocols/fidelity.py
        - src/guided_exploration/protocols/splits.py
        - src/guided_exploration/results/__init__.py
        - src/guided_exploration/results/plan.py
        - src/guided_exploration/results/stats.py
        - data/processed/protocols/${key}/results
        - data/processed/protocols/${key}/surrogate
        - data/processed/protocols/${key}/policies.parquet
      params:
        - beyond.${key}
        - protocol.${key}
        - estimator
        - profile
        - seed
      outs:
        - data/processed/records/beyond@${key}.json:  # its tracking record (stage track logs it)
            cache: false
        - reports/${key}/beyond.md:
            cache: false
        - reports/verdicts/${key}.beyond.json:
            cache: false
      metrics:
        - reports/${key}/adaptive.json:
            cache: false
        - reports/${key}/adaptive_tests.json:
            cache: false
        - reports/${key}/priors.json:
            cache: false
        - reports/${key}/ablations.json:
            cache: false
      plots:
        - reports/figures/${key}_kappa_vs_seconds.png:
            cache: false

  # The classifier study of a budget protocol (docs/results.md, "Exp 2 classifier study"): candidates x
  # combinations, chosen on O_E's known predicates only; the O_U ceiling reported beside.
  classifiers:
    foreach: ${classifier_study}
    do:
      cmd: python stages/classifiers.py ${key}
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

  # The synthetic recordings (only when dataset=synthetic is selected).
  synthesize:
    foreach: ${synthesize}
    do:
      cmd: python stages/synthesize.py ${key}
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
