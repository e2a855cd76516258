stages:
  fetch:
    cmd: python stages/fetch.py
    deps:
      - stages/fetch.py
      - src/guided_exploration/sources.py
      - data/manifests
    params:
      - sources
    outs:
      - data/raw

  ingest:
    foreach: ${dataset}
    do:
      cmd: python stages/ingest.py ${key}
      deps:
        - stages/ingest.py
        - src/guided_exploration/datasets
        - src/guided_exploration/report.py
        - src/guided_exploration/agreement.py
        - ${item.path}
      params:
        - dataset.${key}
      outs:
        - data/processed/${key}
        - reports/data/${key}.md:
            cache: false
      metrics:
        - reports/data/${key}.json:
            cache: false
