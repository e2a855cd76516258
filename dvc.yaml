stages:
  # What code each stage runs (config/stage_deps.py): per stage script, every file it runs with
  # its hash. Each stage depends on its script's file, not on the files: an edit reruns exactly
  # the stages that run the file edited, and the locks stay short (docs/speed.md, "What a stage pays").
  fingerprint:
    cmd: python stages/fingerprint.py
    deps:
      - stages
      - src/guided_exploration
    outs:
      - data/processed/code:
          cache: false

  # The configuration, before any data is read: clear errors instead of missing paths.
  check:
    cmd: python stages/check.py
    deps:
      - data/processed/code/check.json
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
      - data/processed/code/claims.json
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
      - data/processed/code/controls.json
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
      - data/processed/code/track.json
      - reports/claims.json
      # Every stage's record: track runs after the stages claims does not read (the
      # classifier study, the controls), so the store holds what this run produced.
      - data/processed/records
      # The whole file: it logs the protocols', estimators', embedding's, beyond's settings
      # beside the results (it always runs; DVC records what it read).
      - params.yaml
