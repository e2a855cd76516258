"""What the selected configuration must hold before any stage reads data (stage
``check``, upstream of every ingest and protocol stage): every protocol runs on a
selected dataset, every dataset's folder exists or is made by a stage (fetch@<source>,
synthesize@<dataset>), the estimator settings and the analysis plan are valid. Each error names the key and
the command that mends it, where DVC would otherwise stop on a missing path."""

from __future__ import annotations

from pathlib import Path

from guided_exploration.common.errors import DataError
from guided_exploration.method.surrogate import check_estimators
from guided_exploration.protocols.base import protocol_table
from guided_exploration.results import plan

RAW = Path("data/raw")


def check(params: dict, root: Path = Path(".")) -> dict:
    """Raise DataError on the first problem; return what was checked."""
    datasets = params.get("dataset") or {}
    protocols = params.get("protocol") or {}
    if not datasets:
        raise DataError(
            "params.yaml",
            "no dataset selected: `dvc exp run -S dataset=<name>` (ispy32, icra2014, custom, raw, synthetic)",
        )
    protocol_table(params)
    made = {Path(t["path"]) for t in (params.get("synthesize") or {}).values()}
    if params.get("sources"):
        made.add(RAW)
    for name, config in datasets.items():
        path = Path(str(config.get("path", "")))
        if path not in made and not (root / path).exists():
            raise DataError(
                "params.yaml",
                f"dataset.{name}.path: {path} does not exist; name the folder holding your "
                f"data: `dvc exp run -S dataset={name} -S dataset.{name}.path=<folder>`",
            )
    for name, config in protocols.items():
        dataset = (config or {}).get("dataset")
        if dataset not in datasets:
            raise DataError(
                "params.yaml",
                f"protocol.{name}.dataset: {dataset!r} is not a selected dataset "
                f"(selected: {', '.join(datasets)}); select it too, e.g. "
                f"`dvc exp run -S 'dataset=[{','.join([*datasets, str(dataset)])}]'`",
            )
    fit_sets = params.get("fits") or {}
    for name, config in fit_sets.items():
        if (config or {}).get("dataset") not in datasets:
            raise DataError(
                "params.yaml",
                f"fits.{name}.dataset: {(config or {}).get('dataset')!r} is not a selected dataset "
                f"(selected: {', '.join(datasets)})",
            )
    for name, config in protocols.items():
        # dvc.yaml reads data/processed/<fits>: a fit set's folder, or the dataset's (its own fits).
        value, dataset = (config or {}).get("fits"), (config or {}).get("dataset")
        own = value == dataset
        shared = isinstance(value, str) and value.startswith("fits/") and value[5:] in fit_sets
        if not own and not (shared and fit_sets[value[5:]].get("dataset") == dataset):
            raise DataError(
                "params.yaml",
                f"protocol.{name}.fits must be {dataset!r} (it fits its own classifiers) or fits/<name> of a fit "
                f"set on {dataset} (configured: {', '.join(f'fits/{n}' for n in fit_sets) or 'none'}), got {value!r}",
            )
    for name in params.get("beyond") or {}:
        if (protocols.get(name) or {}).get("kind") != "budget":
            raise DataError(
                "params.yaml",
                f"beyond.{name}: no protocol {name!r} of kind budget is selected "
                f"(selected protocols: {', '.join(protocols) or 'none'})",
            )
    e = params.get("estimator") or {}
    check_estimators(e.get("names") or [], e.get("k"), e.get("epsilon"), e.get("value"))
    if "analysis" in params:
        plan.load(params["analysis"])
    return {"datasets": sorted(datasets), "protocols": sorted(protocols)}
