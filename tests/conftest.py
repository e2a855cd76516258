"""Shared fixtures: the real data, fetched once per session from the local mirror."""

from __future__ import annotations

import copy
import os
from pathlib import Path

import pytest
import yaml

from guided_exploration import datasets
from guided_exploration.sources import MIRROR_ENV, fetch, sources_from_params

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def params() -> dict:
    return yaml.safe_load((ROOT / "params.yaml").read_text())


@pytest.fixture(scope="session")
def mirror() -> Path | None:
    """The local mirror named by the environment (CI: ../shared/datasets); without one
    the tests fetch the pinned upstream commits, as the pipeline does."""
    value = os.environ.get(MIRROR_ENV)
    return Path(value) if value else None


@pytest.fixture(scope="session")
def raw_dir(tmp_path_factory, params, mirror) -> Path:
    out = tmp_path_factory.mktemp("raw") / "raw"
    fetch(sources_from_params(params["sources"]), ROOT / "data" / "manifests", out, mirror=mirror)
    return out


def dataset_config(params: dict, name: str, raw: Path) -> dict:
    config = copy.deepcopy(params["dataset"][name])
    config["path"] = str(raw)
    return config


@pytest.fixture(scope="session")
def ispy32(params, raw_dir) -> datasets.Dataset:
    return datasets.read("ispy32", dataset_config(params, "ispy32", raw_dir))


@pytest.fixture(scope="session")
def icra2014(params, raw_dir) -> datasets.Dataset:
    return datasets.read("icra2014", dataset_config(params, "icra2014", raw_dir))


# The files that run DVC pipelines, longest first: with `--dist loadfile` each runs whole in
# one worker, so they start first and the other files fill the other worker's time around
# them (pyproject.toml passes --no-loadscope-reorder, which would otherwise start the files
# with the most tests first and these last). `-n 0` runs them first too.
FIRST = ("test_pipeline.py", "test_own_data.py", "test_faults.py")


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    def rank(item: pytest.Item) -> int:
        name = item.path.name
        return FIRST.index(name) if name in FIRST else len(FIRST)

    items.sort(key=rank)  # stable: the order within a file and among the others is kept
