"""Fuzzing the custom layout: a valid folder corrupted at random (cells, headers, rows,
whole files, behaviors.yaml's values, encodings) either ingests into valid tables or
stops with a DataError naming a file of the folder, and never leaves output behind.
No other exception, ever: a traceback is a bug in the reader, not in the data.

The hypothesis cases call the ingest stage's steps in-process (read, write the Parquet,
the data report); a few fixed corruptions go through the real stage script for the exit
status and the message."""

from __future__ import annotations

import json
import math
import tempfile
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from guided_exploration import datasets
from guided_exploration.common.errors import DataError
from guided_exploration.common.io import write_json, write_text
from guided_exploration.datasets.graph import BehaviorGraph
from guided_exploration.results.data_report import data_report, markdown

from .test_bad_input import _stage, make_custom

CSV_FILES = [
    "objects.csv",
    "labels.csv",
    "behavior_annotations.csv",
    "modality_norms.csv",
    "contexts/look__color.csv",
    "contexts/lift__haptics.csv",
]
FILES = [*CSV_FILES, "behaviors.yaml"]
CELLS = st.one_of(
    st.sampled_from(
        [
            "",
            " ",
            "nan",
            "NaN",
            "inf",
            "-inf",
            "1e999",
            "-1",
            "0",
            "1",
            "2",
            "3",
            "1.5",
            "1_0",
            "abc",
            "mug",
            "box",
            "red",
            "look",
            "lift",
            "explored",
            "unexplored",
            "object",
            "trial",
            "9" * 400,
            "1" * 200_000,
            '"',
            '"a,b"',
            "\x00",
            "é",
            "\u2028",
            "\r",
            "\x85",
        ]
    ),
    st.text(max_size=6),
)
YAML_VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-3, 10**6),
    st.sampled_from([10**400, -(10**400)]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(["table", "grasped", "look", "lift", "", " ", "0.8"]),
    st.text(max_size=6),
    st.lists(st.sampled_from(["table", "grasped", "table", 1, None]), max_size=3),
    st.dictionaries(
        st.sampled_from(["seconds", "from", "to", "speed"]),
        st.sampled_from([1.0, "table", None, float("nan")]),
        max_size=3,
    ),
)


def valid_folder(root: Path) -> Path:
    root = make_custom(root)
    (root / "modality_norms.csv").write_text("word,color,haptics\nred,4.0,1.0\nheavy,0.5,3\nsquishy,0,2\n")
    return root


def _text(data: bytes) -> str:
    return data.decode("utf-8", errors="surrogateescape")


def _bytes(text: str) -> bytes:
    return text.encode("utf-8", errors="surrogateescape")


def corrupt_csv(draw, data: bytes) -> bytes:
    """One change to a CSV file's cells, header or rows."""
    lines = [line.split(",") for line in _text(data).splitlines()] or [[""]]
    kind = draw(
        st.sampled_from(
            [
                "cell",
                "header_twice",
                "header_drop",
                "header_rename",
                "header_extra",
                "column_extra",
                "row_drop",
                "row_twice",
                "row_truncate",
                "row_extend",
                "row_blank",
                "rows_swap",
            ]
        )
    )
    row = 0 if kind.startswith("header") else draw(st.integers(0, len(lines) - 1))
    lines[row] = lines[row] or [""]
    column = draw(st.integers(0, len(lines[row]) - 1))
    if kind == "cell":
        lines[row][column] = draw(CELLS)
    elif kind == "header_twice":
        lines[0][column] = lines[0][draw(st.integers(0, len(lines[0]) - 1))]
    elif kind == "header_drop":
        del lines[0][column]
    elif kind == "header_rename":
        lines[0][column] = draw(
            st.sampled_from(["", "f0", "Object", "split", "label", "color", "x"]) | st.text(max_size=4)
        )
    elif kind == "header_extra":
        lines[0].append(draw(st.sampled_from(["extra", "object", "f0", ""])))
    elif kind == "column_extra":
        lines = [cells + [draw(CELLS) if i else "extra"] for i, cells in enumerate(lines)]
    elif kind == "row_drop":
        del lines[row]
    elif kind == "row_twice":
        lines.insert(row, list(lines[row]))
    elif kind == "row_truncate":
        lines[row] = lines[row][: draw(st.integers(0, len(lines[row])))]
    elif kind == "row_extend":
        lines[row] = lines[row] + draw(st.lists(CELLS, min_size=1, max_size=3))
    elif kind == "row_blank":
        lines.insert(row, [""])
    else:
        other = draw(st.integers(0, len(lines) - 1))
        lines[row], lines[other] = lines[other], lines[row]
    return _bytes("\n".join(",".join(cells) for cells in lines) + "\n")


def corrupt_yaml(draw, data: bytes) -> bytes:
    """One value of behaviors.yaml set to anything, or the structure broken."""
    try:
        spec = yaml.safe_load(data)
    except yaml.YAMLError:
        spec = None
    if not isinstance(spec, dict) or not isinstance(spec.get("behaviors"), dict) or not spec["behaviors"]:
        return data + _bytes(draw(st.sampled_from(["\n  x: [", "\n: :", "\n\tlook: 1", "\nbehaviors: 3", "\n- a"])))
    behavior = draw(st.sampled_from(sorted(spec["behaviors"])))
    where = draw(
        st.sampled_from(
            [
                "initial_state",
                "behaviors",
                "behavior",
                "seconds",
                "from",
                "to",
                "paper_name",
                "unknown",
                "rename",
                "drop",
            ]
        )
    )
    value = draw(YAML_VALUES)
    entry = spec["behaviors"][behavior]
    if where in ("initial_state", "behaviors"):
        spec[where] = value
    elif where == "behavior":
        spec["behaviors"][behavior] = value
    elif where == "unknown":
        spec[draw(st.sampled_from(["max_uses", "initial"]))] = value
    elif where == "rename":
        spec["behaviors"][draw(st.sampled_from(["shake", "Look", "lift"]))] = spec["behaviors"].pop(behavior)
    elif where == "drop":
        del spec["behaviors"][behavior]
    elif isinstance(entry, dict):
        entry[where] = value
    return _bytes(yaml.safe_dump(spec))


def corrupt_encoding(draw, data: bytes) -> bytes:
    kind = draw(st.sampled_from(["latin-1", "utf-16", "bom", "nul", "crlf", "cr", "non_ascii"]))
    text = _text(data)
    at = draw(st.integers(0, len(data)))
    if kind == "latin-1":
        return ("é" + text).encode("latin-1", errors="replace")
    if kind == "utf-16":
        return text.encode("utf-16", errors="surrogatepass")
    if kind == "bom":
        return b"\xef\xbb\xbf" + data
    if kind == "nul":
        return data[:at] + b"\x00" + data[at:]
    if kind == "crlf":
        return data.replace(b"\n", b"\r\n")
    if kind == "cr":
        return data.replace(b"\n", b"\r")
    return data[:at] + "ü".encode() + data[at:]


@st.composite
def corruptions(draw) -> dict[str, bytes | None]:
    """The valid folder's files (relative path -> bytes, None: deleted) after 1-3 changes."""
    with tempfile.TemporaryDirectory() as tmp:
        root = valid_folder(Path(tmp) / "base")
        files: dict[str, bytes | None] = {name: (root / name).read_bytes() for name in FILES}
    for _ in range(draw(st.integers(1, 3))):
        name = draw(st.sampled_from(FILES))
        kind = draw(
            st.sampled_from(["content", "content", "content", "encoding", "delete", "empty", "garbage", "truncate"])
        )
        data = files[name]
        if kind == "delete":
            files[name] = None
        elif kind == "empty":
            files[name] = b""
        elif kind == "garbage":
            files[name] = draw(st.binary(min_size=1, max_size=64))
        elif data is None:
            continue
        elif kind == "truncate":
            files[name] = data[: draw(st.integers(0, len(data)))]
        elif kind == "encoding":
            files[name] = corrupt_encoding(draw, data)
        else:
            files[name] = (corrupt_yaml if name.endswith(".yaml") else corrupt_csv)(draw, data)
    return files


def ingest(root: Path, work: Path) -> datasets.Dataset:
    """What stages/ingest.py does, in-process, under ``work``."""
    ds = datasets.read("custom", {"format": "custom", "path": str(root), "split_seed": 0})
    datasets.write(ds, work / "data" / "processed" / "custom")
    report = data_report(ds)
    write_json(report, work / "reports" / "data" / "custom.json")
    write_text(markdown("custom", report), work / "reports" / "data" / "custom.md")
    return ds


def check_valid(ds: datasets.Dataset, work: Path) -> None:
    """The tables of a successful ingest hold what every later stage relies on."""
    n_objects = len(ds.objects)
    assert n_objects >= 1 and ds.objects["name"].is_unique and set(ds.objects["split"]) <= {"explored", "unexplored"}
    assert ds.observations
    for obs in ds.observations.values():
        assert np.isfinite(obs.features).all() and obs.features.shape[0] == len(obs.objects) == len(obs.trials)
        n_trials = int(obs.trials.max())
        pairs = set(zip(obs.objects.tolist(), obs.trials.tolist()))
        assert pairs == {(o, t) for o in range(n_objects) for t in range(1, n_trials + 1)} and len(pairs) == len(
            obs.trials
        )
    assert set(ds.behaviors["behavior"]) == {obs.behavior for obs in ds.observations.values()}
    assert all(math.isfinite(s) and s > 0 for s in ds.behaviors["seconds"])
    assert BehaviorGraph.from_tables(ds.behaviors, ds.transitions, ds.initial_state, ds.max_uses).unreachable() == []
    assert set(ds.labels["label"]) <= {-1, 1} and ds.labels["object"].between(0, n_objects - 1).all()
    again = datasets.load(work / "data" / "processed" / "custom")
    assert sorted(again.observations) == sorted(ds.observations) and again.labels.equals(ds.labels)
    json.loads((work / "reports" / "data" / "custom.json").read_text())


def written(work: Path) -> list[str]:
    return sorted(str(p.relative_to(work)) for p in work.rglob("*"))


@settings(
    max_examples=250, deadline=None, derandomize=True, database=None, suppress_health_check=[HealthCheck.too_slow]
)
@given(files=corruptions())
def test_corrupted_custom_folder_ingests_or_names_the_file(files):
    with tempfile.TemporaryDirectory() as tmp:
        root, work = Path(tmp) / "mine", Path(tmp) / "work"
        (root / "contexts").mkdir(parents=True)
        work.mkdir()
        for name, data in files.items():
            if data is not None:
                (root / name).write_bytes(data)
        before = written(root)
        try:
            ds = ingest(root, work)
        except DataError as exc:
            assert exc.file == str(root) or Path(exc.file).is_relative_to(root), exc.file
            assert exc.problem and "\n" not in str(exc), str(exc)
            assert written(work) == [], written(work)  # no Parquet, no report, no .tmp folder
        else:
            check_valid(ds, work)
            assert not [p for p in written(work) if Path(p).name.startswith(".")]
        assert written(root) == before  # the user's folder is read, never written


# Through the real stage script: exit status 2, the message, nothing written.
STAGE_CASES = {
    "binary labels": (
        "labels.csv",
        b"\x89PNG\r\n\x1a\n\x00\x00",
        "labels.csv, row 1: not UTF-8 text (byte 0x89 at position 1)",
    ),
    "NUL in behaviors.yaml": (
        "behaviors.yaml",
        b"initial_state: table\x00\n",
        "behaviors.yaml: not valid YAML: unacceptable character #x0000",
    ),
}


@pytest.mark.parametrize("case", sorted(STAGE_CASES))
def test_ingest_stage_on_a_corrupted_file(tmp_path, case):
    name, data, message = STAGE_CASES[case]
    root = valid_folder(tmp_path / "mine")
    (root / name).write_bytes(data)
    result = _stage(tmp_path, "ingest.py", {"dataset": {"custom": {"format": "custom", "path": str(root)}}}, "custom")
    assert result.returncode == 2 and "Traceback" not in result.stderr, result.stderr
    last = result.stderr.strip().splitlines()[-1]
    assert last.startswith(f"error: {root / name}") and message in last, result.stderr
    assert written(tmp_path / "work") == ["params.yaml"]
