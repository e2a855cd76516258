"""Bad input stops with an error naming the file, the row and the problem, and leaves
no partial output. Each case is a small fixture built here (never a copy of the data)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from guided_exploration import datasets
from guided_exploration.datasets import icra2014, ispy32
from guided_exploration.errors import DataError
from guided_exploration.sources import Source, fetch

ROOT = Path(__file__).resolve().parents[1]
OBJECTS = ["mug", "can", "box", "ball"]


def make_custom(root: Path, *, annotations: bool = True, behaviors: bool = True) -> Path:
    """A valid 4-object dataset in the documented generic layout."""
    (root / "contexts").mkdir(parents=True)
    (root / "objects.csv").write_text("object,split\nmug,explored\ncan,explored\nbox,unexplored\nball,unexplored\n")
    for context, dim in [("look__color", 3), ("lift__haptics", 2)]:
        rows = ["object,trial," + ",".join(f"f{i}" for i in range(dim))]
        rows += [f"{o},{t}," + ",".join(f"{i * 0.5 + t}" for i in range(dim)) for o in OBJECTS for t in (1, 2)]
        (root / "contexts" / f"{context}.csv").write_text("\n".join(rows) + "\n")
    (root / "labels.csv").write_text(
        "predicate,object,label\nred,mug,1\nred,can,0\nred,box,1\nred,ball,0\nheavy,mug,0\nheavy,can,1\n"
        "heavy,box,1\nheavy,box,0\nheavy,ball,0\n"
    )
    if annotations:
        (root / "behavior_annotations.csv").write_text(
            "annotator,predicate,behavior\na,red,look\nb,red,look\na,heavy,lift\nb,heavy,lift\nb,heavy,look\n"
        )
    if behaviors:
        (root / "behaviors.yaml").write_text(
            "initial_state: table\nbehaviors:\n  look: {seconds: 0.8, from: table, to: table}\n"
            "  lift: {seconds: 11.1, from: table, to: table}\n"
        )
    return root


def read_custom(root: Path) -> datasets.Dataset:
    return datasets.read("custom", {"format": "custom", "path": str(root), "split_seed": 0})


def test_valid_custom_dataset(tmp_path):
    ds = read_custom(make_custom(tmp_path / "mine"))
    assert len(ds.objects) == 4 and sorted(ds.observations) == ["lift__haptics", "look__color"]
    labels = ds.labels.set_index(["predicate", "object"])["label"]
    assert labels["heavy", 2] == -1  # a 1-1 tie between two votes is negative
    assert labels["red", 0] == 1
    a = ds.behavior_annotations.set_index(["predicate", "behavior"])["score"]
    assert a["heavy", "lift"] == 1.0
    assert ds.behaviors.set_index("behavior").loc["lift", "seconds"] == 11.1


def test_custom_defaults_without_optional_files(tmp_path):
    root = make_custom(tmp_path / "mine", annotations=False, behaviors=False)
    (root / "objects.csv").write_text("object\nmug\ncan\nbox\nball\n")
    ds = read_custom(root)
    assert ds.behavior_annotations is None
    assert (ds.objects["split"] == "explored").sum() == 2
    assert read_custom(root).objects.equals(ds.objects)  # the seeded split is stable
    assert ds.behaviors["seconds"].tolist() == [1.0, 1.0]
    assert len(ds.transitions) == 2  # any order: every behavior from the single state


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))


CASES = {
    "wrong number of columns": ("contexts/look__color.csv", "can,1,1.0,1.5,2.0", "can,1,1.0,1.5", r"look__color\.csv, row 4: expected 5 columns, got 4"),
    "non-numeric value": ("contexts/look__color.csv", "box,2,2.0,2.5,3.0", "box,2,2.0,abc,3.0", r"row 7: column 4: non-numeric value 'abc'"),
    "nan value": ("contexts/lift__haptics.csv", "ball,1,1.0,1.5", "ball,1,nan,1.5", r"lift__haptics\.csv, row 8: column 3: 'nan' is not a finite number"),
    "duplicated trial": ("contexts/lift__haptics.csv", "mug,2,", "mug,1,", r"lift__haptics\.csv, row 3: duplicated trial 1 \(first at row 2\)"),
    "missing trial": ("contexts/lift__haptics.csv", "can,2,2.0,2.5\n", "", r"lift__haptics\.csv: missing trial 2"),
    "unknown object in features": ("contexts/look__color.csv", "ball,2,", "bal,2,", r"look__color\.csv, row 9: unknown object name 'bal'"),
    "unknown object in labels": ("labels.csv", "red,can,0", "red,cup,0", r"labels\.csv, row 3: unknown object name 'cup'"),
    "unknown predicate in annotations": ("behavior_annotations.csv", "b,red,look", "b,blue,look", r"behavior_annotations\.csv, row 3: unknown predicate 'blue'"),
    "unknown behavior in annotations": ("behavior_annotations.csv", "a,heavy,lift", "a,heavy,shake", r"row 4: unknown behavior 'shake'"),
    "bad label": ("labels.csv", "red,box,1", "red,box,yes", r"labels\.csv, row 4: label must be 0 or 1"),
    "bad split": ("objects.csv", "box,unexplored", "box,test", r"objects\.csv, row 4: split must be"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_custom_input(tmp_path, case):
    file, old, new, pattern = CASES[case]
    root = make_custom(tmp_path / "mine")
    _edit(root / file, old, new)
    with pytest.raises(DataError, match=pattern) as info:
        read_custom(root)
    assert str(root / file) in str(info.value)


def test_empty_file(tmp_path):
    root = make_custom(tmp_path / "mine")
    (root / "labels.csv").write_text("")
    with pytest.raises(DataError, match=r"labels\.csv: file is empty"):
        read_custom(root)


def test_missing_file(tmp_path):
    root = make_custom(tmp_path / "mine")
    (root / "labels.csv").unlink()
    with pytest.raises(DataError, match=r"labels\.csv: file is missing"):
        read_custom(root)


def test_missing_dataset_folder(tmp_path):
    with pytest.raises(DataError, match="does not exist"):
        read_custom(tmp_path / "nowhere")


def test_mirror_folder_does_not_exist(tmp_path):
    source = Source("object_exploration", "thomason-jesse/object_exploration", "0" * 40)
    with pytest.raises(DataError, match=r"nowhere: mirror folder named by GUIDED_EXPLORATION_DATA does not exist"):
        fetch([source], ROOT / "data" / "manifests", tmp_path / "raw", mirror=tmp_path / "nowhere")
    assert not (tmp_path / "raw").exists()


def test_checksum_mismatch_leaves_nothing(tmp_path, mirror):
    if mirror is None:
        pytest.skip("needs the local mirror")
    fake = tmp_path / "mirror" / "object_exploration" / "data"
    fake.mkdir(parents=True)
    for path in (mirror / "object_exploration" / "data").iterdir():
        (fake / path.name).write_bytes(path.read_bytes())
    with open(fake / "annotations.csv", "a") as handle:
        handle.write("tampered\n")
    source = Source("object_exploration", "thomason-jesse/object_exploration", "0" * 40)
    with pytest.raises(DataError, match=r"object_exploration/data/annotations\.csv: checksum mismatch"):
        fetch([source], ROOT / "data" / "manifests", tmp_path / "raw", mirror=tmp_path / "mirror")
    (fake / "uni.csv").unlink()
    with pytest.raises(DataError, match=r"uni\.csv: file of pinned commit 0000000000 missing from mirror"):
        fetch([source], ROOT / "data" / "manifests", tmp_path / "raw", mirror=tmp_path / "mirror")
    # The source's folder is written whole or not at all: nothing of it, no temporary folder.
    assert not (tmp_path / "raw" / "object_exploration").exists() and not list((tmp_path / "raw").glob(".*"))


def test_ispy32_layout_errors(tmp_path):
    votes = tmp_path / "sparse.csv"
    votes.write_text("sidx,oidx,red,heavy\n0,1,red\n0,2,blue\n")
    with pytest.raises(DataError, match=r"sparse\.csv, row 3: unknown predicate 'blue'"):
        ispy32.read_label_votes(votes, {0, 1, 2})
    votes.write_text("sidx,oidx,red,heavy\n0,1,red\n0,40,red\n")
    with pytest.raises(DataError, match=r"sparse\.csv, row 3: unknown object 40"):
        ispy32.read_label_votes(votes, {0, 1, 2})
    marks = tmp_path / "ba.csv"
    marks.write_text("subject;predicate;behaviors\n0;red;look\n1;squishy;press\n")
    with pytest.raises(DataError, match=r"ba\.csv, row 3: unknown predicate 'squishy'"):
        ispy32.read_behavior_marks(marks, {"red"}, ["look", "press"])
    objects = ispy32.read_objects(_write(tmp_path / "object_list.csv", "mug,1\ncan,2\n"))
    features = tmp_path / "data" / "obj1" / "look" / "color"
    features.mkdir(parents=True)
    (features / "features.csv").write_text("mug_,0.1,0.2\nmug_,0.1,0.2\n")
    (tmp_path / "data" / "obj2" / "look" / "color").mkdir(parents=True)
    (tmp_path / "data" / "obj2" / "look" / "color" / "features.csv").write_text("cup_,0.1,0.2\ncup_,0.3,0.2\n")
    with pytest.raises(DataError, match=r"obj2/look/color/features\.csv, row 1: row id 'cup_' names an unknown object"):
        ispy32.read_observations(tmp_path / "data", objects, ["look"])


def test_icra2014_layout_errors(tmp_path):
    objects = icra2014.read_objects(_write(tmp_path / "objects.txt", "light_blue_rice\nheavy_green_beans\n"))
    folder = tmp_path / "features"
    folder.mkdir()
    _write(folder / "look-color.txt", "light_blue_rice,1,2\nheavy_green_beans,1,2\nheavy_red_beans,1,2\n")
    with pytest.raises(DataError, match=r"look-color\.txt, row 3: unknown object name 'heavy_red_beans'"):
        icra2014.read_observations(folder, objects, ["look"])
    _write(folder / "look-color.txt", "light_blue_rice,1,2\nheavy_green_beans,1,2\nlight_blue_rice,1,2\n")
    with pytest.raises(DataError, match=r"look-color\.txt: object 'heavy_green_beans' has 1 trials, others 2"):
        icra2014.read_observations(folder, objects, ["look"])


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def test_ingest_stage_exits_non_zero_and_writes_nothing(tmp_path):
    root = make_custom(tmp_path / "mine")
    _edit(root / "contexts" / "look__color.csv", "box,2,2.0,2.5,3.0", "box,2,2.0,,3.0")
    work = tmp_path / "work"
    work.mkdir()
    params = {"dataset": {"custom": {"format": "custom", "path": str(root)}}}
    (work / "params.yaml").write_text(yaml.safe_dump(params))
    env = {**os.environ, "PYTHONPATH": str(ROOT / "stages")}
    result = subprocess.run(
        [sys.executable, str(ROOT / "stages" / "ingest.py"), "custom"], cwd=work, env=env, capture_output=True, text=True
    )
    assert result.returncode == 2
    assert "look__color.csv, row 7: column 4: non-numeric value ''" in result.stderr
    assert "Traceback" not in result.stderr
    assert not (work / "data" / "processed" / "custom").exists()
    assert not (work / "reports").exists()


def _stage(tmp_path: Path, script: str, params: dict, *args: str) -> subprocess.CompletedProcess:
    work = tmp_path / "work"
    work.mkdir(exist_ok=True)
    (work / "params.yaml").write_text(yaml.safe_dump(params))
    env = {**os.environ, "PYTHONPATH": str(ROOT / "stages")}
    env["GUIDED_EXPLORATION_TRACKING"] = "0"
    return subprocess.run([sys.executable, str(ROOT / "stages" / script), *args], cwd=work, env=env, capture_output=True, text=True)


@pytest.mark.parametrize(
    "estimator, message",
    [
        ({"names": ["uniform", "magic"], "k": 3, "epsilon": 0.001, "value": "paper"}, "estimator.names: unknown estimator 'magic'"),
        ({"names": ["lex"], "k": 0, "epsilon": 0.001, "value": "paper"}, "estimator.k must be an integer >= 1, got 0"),
        ({"names": ["lex"], "k": 3, "epsilon": 0.001, "value": "hourly"}, "estimator.value must be one of paper, per_second"),
    ],
)
def test_bad_estimator_config(tmp_path, params, estimator, message):
    result = _stage(tmp_path, "surrogate.py", {**params, "estimator": estimator}, "exp2")
    assert result.returncode == 2 and message in result.stderr and "Traceback" not in result.stderr


def test_bad_protocol_config(tmp_path, params):
    protocol = {"exp2": {**params["protocol"]["exp2"], "repetitions": 0}}
    result = _stage(tmp_path, "policies.py", {**params, "protocol": protocol}, "exp2")
    assert result.returncode == 2 and "protocol.exp2.repetitions must be an integer >= 1, got 0" in result.stderr


def test_state_graph_naming_an_unknown_behavior(tmp_path):
    root = make_custom(tmp_path / "mine")
    _edit(root / "behaviors.yaml", "  lift:", "  shake: {seconds: 2.0}\n  lift:")
    with pytest.raises(DataError, match=r"behaviors\.yaml, row 4: behavior 'shake' has no observations in the dataset"):
        read_custom(root)


def test_configuration_names_what_is_missing_and_the_command(tmp_path):
    """A protocol on a dataset that is not selected, or a dataset folder that does not
    exist, stops at the check stage with the key and the command, not a missing path."""
    from guided_exploration.configuration import check
    from guided_exploration.params import compose

    custom = yaml.safe_load(compose(ROOT, ["dataset=custom", f"dataset.custom.path={tmp_path / 'nowhere'}"], output=tmp_path / "p.yaml").read_text())
    with pytest.raises(DataError, match=r"dataset\.custom\.path: .*nowhere does not exist.*-S dataset\.custom\.path=<folder>"):
        check(custom, root=tmp_path)
    make_custom(tmp_path / "nowhere")
    assert check(custom, root=tmp_path) == {"datasets": ["custom"], "protocols": ["custom"]}
    elsewhere = {**custom, "protocol": {"custom": {**custom["protocol"]["custom"], "dataset": "ispy32"}}}
    with pytest.raises(DataError, match=r"protocol\.custom\.dataset: 'ispy32' is not a selected dataset .*dataset=\[custom,ispy32\]"):
        check(elsewhere, root=tmp_path)
    with pytest.raises(DataError, match=r"protocol is 'quick', not a table of protocols.*-S profile=quick"):
        check({**custom, "protocol": "quick"}, root=tmp_path)
    # The paper's datasets read data/raw, which their fetch stages make.
    assert "exp2" in check(yaml.safe_load((ROOT / "params.yaml").read_text()), root=tmp_path)["protocols"]
