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
from guided_exploration.common.errors import DataError
from guided_exploration.datasets import icra2014, ispy32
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
    "wrong number of columns": (
        "contexts/look__color.csv",
        "can,1,1.0,1.5,2.0",
        "can,1,1.0,1.5",
        r"look__color\.csv, row 4: expected 5 columns, got 4",
    ),
    "non-numeric value": (
        "contexts/look__color.csv",
        "box,2,2.0,2.5,3.0",
        "box,2,2.0,abc,3.0",
        r"row 7: column 4: non-numeric value 'abc'",
    ),
    "nan value": (
        "contexts/lift__haptics.csv",
        "ball,1,1.0,1.5",
        "ball,1,nan,1.5",
        r"lift__haptics\.csv, row 8: column 3: 'nan' is not a finite number",
    ),
    "duplicated trial": (
        "contexts/lift__haptics.csv",
        "mug,2,",
        "mug,1,",
        r"lift__haptics\.csv, row 3: duplicated trial 1 \(first at row 2\)",
    ),
    "missing trial": ("contexts/lift__haptics.csv", "can,2,2.0,2.5\n", "", r"lift__haptics\.csv: missing trial 2"),
    "unknown object in features": (
        "contexts/look__color.csv",
        "ball,2,",
        "bal,2,",
        r"look__color\.csv, row 9: unknown object name 'bal'",
    ),
    "unknown object in labels": (
        "labels.csv",
        "red,can,0",
        "red,cup,0",
        r"labels\.csv, row 3: unknown object name 'cup'",
    ),
    "unknown predicate in annotations": (
        "behavior_annotations.csv",
        "b,red,look",
        "b,blue,look",
        r"behavior_annotations\.csv, row 3: unknown predicate 'blue'",
    ),
    "unknown behavior in annotations": (
        "behavior_annotations.csv",
        "a,heavy,lift",
        "a,heavy,shake",
        r"row 4: unknown behavior 'shake'",
    ),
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
        [sys.executable, str(ROOT / "stages" / "ingest.py"), "custom"],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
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
    return subprocess.run(
        [sys.executable, str(ROOT / "stages" / script), *args], cwd=work, env=env, capture_output=True, text=True
    )


@pytest.mark.parametrize(
    "estimator, message",
    [
        (
            {"names": ["uniform", "magic"], "k": 3, "epsilon": 0.001, "value": "paper"},
            "estimator.names: unknown estimator 'magic'",
        ),
        ({"names": ["lex"], "k": 0, "epsilon": 0.001, "value": "paper"}, "estimator.k must be an integer >= 1, got 0"),
        (
            {"names": ["lex"], "k": 3, "epsilon": 0.001, "value": "hourly"},
            "estimator.value must be one of paper, per_second",
        ),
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
    from guided_exploration.config.check import check
    from guided_exploration.config.params import compose

    custom = yaml.safe_load(
        compose(
            ROOT, ["dataset=custom", f"dataset.custom.path={tmp_path / 'nowhere'}"], output=tmp_path / "p.yaml"
        ).read_text()
    )
    with pytest.raises(
        DataError, match=r"dataset\.custom\.path: .*nowhere does not exist.*-S dataset\.custom\.path=<folder>"
    ):
        check(custom, root=tmp_path)
    make_custom(tmp_path / "nowhere")
    assert check(custom, root=tmp_path) == {"datasets": ["custom"], "protocols": ["custom"]}
    elsewhere = {**custom, "protocol": {"custom": {**custom["protocol"]["custom"], "dataset": "ispy32"}}}
    with pytest.raises(
        DataError, match=r"protocol\.custom\.dataset: 'ispy32' is not a selected dataset .*dataset=\[custom,ispy32\]"
    ):
        check(elsewhere, root=tmp_path)
    with pytest.raises(DataError, match=r"protocol is 'quick', not a table of protocols.*-S profile=quick"):
        check({**custom, "protocol": "quick"}, root=tmp_path)
    # The paper's datasets read data/raw, which their fetch stages make.
    assert "exp2" in check(yaml.safe_load((ROOT / "params.yaml").read_text()), root=tmp_path)["protocols"]


# behaviors.yaml: every field checked at ingest, each error with its line ------------------
# The valid file (make_custom): row 1 initial_state, row 2 behaviors, row 3 look, row 4 lift.
BEHAVIOR_CASES = {
    "nan seconds": (
        "seconds: 0.8",
        "seconds: .nan",
        r"row 3: behavior 'look': seconds must be a finite number > 0, got nan",
    ),
    "infinite seconds": (
        "seconds: 11.1",
        "seconds: .inf",
        r"row 4: behavior 'lift': seconds must be a finite number > 0, got inf",
    ),
    "boolean seconds": (
        "seconds: 0.8",
        "seconds: true",
        r"row 3: behavior 'look': seconds must be a finite number > 0, got True",
    ),
    "text seconds": (
        "seconds: 0.8",
        "seconds: '0.8'",
        r"row 3: behavior 'look': seconds must be a finite number > 0, got '0.8'",
    ),
    "negative seconds": (
        "seconds: 0.8",
        "seconds: -0.8",
        r"row 3: behavior 'look': seconds must be a finite number > 0, got -0.8",
    ),
    "zero seconds": (
        "seconds: 11.1",
        "seconds: 0",
        r"row 4: behavior 'lift': seconds must be a finite number > 0, got 0",
    ),
    "no seconds": ("seconds: 0.8, ", "", r"row 3: behavior 'look': seconds must be a finite number > 0, got None"),
    "unknown initial state": (
        "initial_state: table",
        "initial_state: shelf",
        r"row 1: initial_state 'shelf' is not a state of any behavior \(states: table\)",
    ),
    "unreachable behavior": (
        "seconds: 11.1, from: table",
        "seconds: 11.1, from: grasped",
        r"row 4: behavior 'lift' can never run: no state it starts from is reachable from the initial state 'table'",
    ),
    "unknown behavior key": (
        "from: table, to: table}\n  lift",
        "from: table, to: table, speed: 2}\n  lift",
        r"row 3: behavior 'look': unknown key 'speed' \(the keys are seconds, from, to, paper_name\)",
    ),
    "unknown top-level key": (
        "initial_state: table\n",
        "initial_state: table\nmax_speed: 3\n",
        r"row 2: unknown key 'max_speed'",
    ),
    "behavior given twice": (
        "  lift:",
        "  look: {seconds: 2.0}\n  lift:",
        r"row 4: behaviors\.look given twice \(first at row 3\)",
    ),
    "state that is a number": (
        "from: table, to: table}\n  lift",
        "from: 1, to: table}\n  lift",
        r"row 3: behavior 'look': from must be a state or a list of states, got 1",
    ),
    "behaviors as a list": (
        "behaviors:\n  look: {seconds: 0.8, from: table, to: table}\n  lift: {seconds: 11.1, from: table, to: table}\n",
        "behaviors: [look, lift]\n",
        r"behaviors\.yaml, row 2: expected a mapping with a 'behaviors' mapping",
    ),
    "not YAML": ("to: table}\n  lift", "to: table\n  lift", r"row 4: not valid YAML: while parsing a flow mapping"),
    "a Python tag": (
        "seconds: 0.8",
        "seconds: !!python/object/apply:os.system [echo]",
        r"row 3: not valid YAML: .*could not determine a constructor",
    ),
}


@pytest.mark.parametrize("case", sorted(BEHAVIOR_CASES))
def test_bad_behaviors_yaml(tmp_path, case):
    old, new, pattern = BEHAVIOR_CASES[case]
    root = make_custom(tmp_path / "mine")
    _edit(root / "behaviors.yaml", old, new)
    with pytest.raises(DataError, match=pattern) as info:
        read_custom(root)
    assert info.value.file == str(root / "behaviors.yaml")


def test_behaviors_yaml_state_graph_with_lists_and_any_state(tmp_path):
    """States as lists, a behavior without ``from`` (any state), one reached only through
    another: every behavior reachable, so it is accepted as the graph it describes."""
    root = make_custom(tmp_path / "mine")
    (root / "behaviors.yaml").write_text(
        "initial_state: table\nbehaviors:\n  look: {seconds: 0.8}\n  lift: "
        "{seconds: 11.1, from: [held, table], to: held}\n"
    )
    ds = read_custom(root)
    edges = sorted(ds.transitions.itertuples(index=False, name=None))
    assert edges == [
        ("lift", "held", "held"),
        ("lift", "table", "held"),
        ("look", "held", "held"),
        ("look", "table", "table"),
    ]


# CSV headers: a column named twice, unnamed or unknown ------------------------------------
HEADER_CASES = {
    "label named twice": (
        "labels.csv",
        "predicate,object,label\n",
        "predicate,object,label,label\n",
        r"labels\.csv, row 1: column 'label' named twice in the header \(columns 3 and 4\)",
    ),
    "object named twice": (
        "objects.csv",
        "object,split\n",
        "object,object,split\n",
        r"objects\.csv, row 1: column 'object' named twice",
    ),
    "feature named twice": (
        "contexts/lift__haptics.csv",
        "object,trial,f0,f1\n",
        "object,trial,f0,f0\n",
        r"lift__haptics\.csv, row 1: column 'f0' named twice in the header \(columns 3 and 4\)",
    ),
    "unknown column in objects": (
        "objects.csv",
        "object,split\n",
        "object,split,colour\n",
        r"objects\.csv, row 1: unknown column 'colour' \(the columns are object, split\)",
    ),
    "unknown column in labels": (
        "labels.csv",
        "predicate,object,label\n",
        "predicate,object,label,who\n",
        r"labels\.csv, row 1: unknown column 'who'",
    ),
    "unknown column in annotations": (
        "behavior_annotations.csv",
        "annotator,predicate,behavior\n",
        "annotator,predicate,behavior,when\n",
        r"behavior_annotations\.csv, row 1: unknown column 'when'",
    ),
    "unnamed column": (
        "contexts/look__color.csv",
        "object,trial,f0,f1,f2\n",
        "object,trial,f0,,f2\n",
        r"look__color\.csv, row 1: column 4 of the header has no name",
    ),
}


@pytest.mark.parametrize("case", sorted(HEADER_CASES))
def test_bad_csv_header(tmp_path, case):
    file, old, new, pattern = HEADER_CASES[case]
    root = make_custom(tmp_path / "mine")
    _edit(root / file, old, new)
    # Every body row gets one more cell, so only the header is wrong.
    path = root / file
    head, *body = path.read_text().splitlines()
    if head.count(",") > old.count(","):
        path.write_text("\n".join([head, *(f"{line},0" for line in body)]) + "\n")
    with pytest.raises(DataError, match=pattern):
        read_custom(root)


# Files read in bounded memory: size, cell length and encoding are named errors -------------
def test_file_over_the_size_limit(tmp_path):
    root = make_custom(tmp_path / "mine")
    config = {"format": "custom", "path": str(root), "max_file_mib": 100 / 2**20}  # 100 bytes
    size = (root / "contexts" / "lift__haptics.csv").stat().st_size
    with pytest.raises(
        DataError, match=rf"lift__haptics\.csv: file is {size:,} bytes, over the limit of 9.5\d*e-05 MiB"
    ):
        datasets.read("custom", config)
    with pytest.raises(
        DataError, match=r"params\.yaml: dataset\.custom\.max_file_mib must be a number of MiB > 0, got 'big'"
    ):
        datasets.read("custom", {**config, "max_file_mib": "big"})


def test_cell_over_the_csv_field_limit(tmp_path):
    root = make_custom(tmp_path / "mine")
    _edit(root / "contexts" / "look__color.csv", "box,1,1.0,", "box,1," + "1" * 200_000 + ",")
    with pytest.raises(DataError, match=r"look__color\.csv, row 6: a cell is longer than 131072 characters"):
        read_custom(root)


@pytest.mark.parametrize(
    "encode, pattern",
    [
        (
            lambda text: text.replace("mug", "mügg").encode("latin-1"),
            r"objects\.csv, row 2: not UTF-8 text \(byte 0xfc at position 2\)",
        ),
        (lambda text: text.encode("utf-16"), r"objects\.csv, row 1: text is UTF-16: save the file as UTF-8"),
    ],
    ids=["latin-1", "utf-16"],
)
def test_file_not_utf8(tmp_path, encode, pattern):
    root = make_custom(tmp_path / "mine")
    (root / "objects.csv").write_bytes(encode((root / "objects.csv").read_text()))
    with pytest.raises(DataError, match=pattern):
        read_custom(root)


def test_utf8_byte_order_mark_is_read(tmp_path):
    root = make_custom(tmp_path / "mine")
    for name in ("objects.csv", "contexts/look__color.csv"):
        (root / name).write_bytes(b"\xef\xbb\xbf" + (root / name).read_bytes())
    assert sorted(read_custom(root).objects["name"]) == sorted(OBJECTS)


def test_context_file_streamed_in_chunks(tmp_path):
    """A file longer than one parsing chunk: the matrix is the rows in order, and a bad
    value far down names its row."""
    from guided_exploration.datasets import features

    root = make_custom(tmp_path / "mine")
    n = features.CHUNK_CELLS // 3 + 7  # rows of 3 features: two chunks
    lines = ["object,trial,a,b,c"] + [f"{o},{t},{t},{-t},{i}" for i, o in enumerate(OBJECTS) for t in range(1, n + 1)]
    (root / "contexts" / "look__color.csv").write_text("\n".join(lines) + "\n")
    obs = read_custom(root).observations["look__color"]
    assert obs.features.shape == (4 * n, 3) and obs.trials.max() == n
    assert obs.features[n + 4].tolist() == [5.0, -5.0, 1.0] and obs.objects[n + 4] == 1
    lines[3 * n] = lines[3 * n].rsplit(",", 1)[0] + ",1e999"
    (root / "contexts" / "look__color.csv").write_text("\n".join(lines) + "\n")
    with pytest.raises(
        DataError, match=rf"look__color\.csv, row {3 * n + 1}: column 5: '1e999' is not a finite number"
    ):
        read_custom(root)


def test_dataset_config_values_are_checked(tmp_path):
    root = make_custom(tmp_path / "mine")
    for key, value, message in [
        ("max_uses", 0, "an integer >= 1, got 0"),
        ("max_uses", True, "an integer >= 1, got True"),
        ("min_examples", 2.5, "an integer >= 1, got 2.5"),
        ("min_annotator_kappa", 3, "a number in \\[-1, 1\\], got 3"),
    ]:
        with pytest.raises(DataError, match=rf"params\.yaml: dataset\.custom\.{key} must be {message}"):
            datasets.read("custom", {"format": "custom", "path": str(root), key: value})


@pytest.mark.parametrize(
    "file, old, new, message",
    [
        (
            "behaviors.yaml",
            "seconds: 0.8",
            "seconds: .nan",
            "behaviors.yaml, row 3: behavior 'look': seconds must be a finite number > 0, got nan",
        ),
        (
            "labels.csv",
            "predicate,object,label\n",
            "predicate,object,label,label\n",
            "labels.csv, row 1: column 'label' named twice",
        ),
    ],
)
def test_ingest_stage_stops_at_the_door(tmp_path, file, old, new, message):
    """Through the real stage script: exit 2, one line naming the file, nothing written."""
    root = make_custom(tmp_path / "mine")
    _edit(root / file, old, new)
    result = _stage(tmp_path, "ingest.py", {"dataset": {"custom": {"format": "custom", "path": str(root)}}}, "custom")
    assert result.returncode == 2, result.stderr
    assert f"error: {root / file}" in result.stderr and message in result.stderr
    assert "Traceback" not in result.stderr
    work = tmp_path / "work"
    assert sorted(p.name for p in work.rglob("*")) == ["params.yaml"]  # no Parquet, no report, no .tmp
