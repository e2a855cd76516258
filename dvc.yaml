stages:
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

  # The declared analysis plan (params `analysis`) tested on every reported protocol
  # (reports/verdicts/ holds each protocol's per-predicate table, written by its report stage).
  claims:
    cmd: python stages/claims.py
    deps:
      - stages/_common.py
      - stages/claims.py
      - src/guided_exploration/__init__.py
      - src/guided_exploration/common/__init__.py
      - src/guided_exploration/common/arrays.py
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
