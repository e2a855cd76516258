"""``behaviors.yaml`` of the generic layouts (custom, raw): each behavior's time and its
preconditions, the state graph the exploration policies walk::

    initial_state: table
    behaviors:
      look:  {seconds: 0.8,  from: table,   to: table}
      grasp: {seconds: 22.0, from: table,   to: grasped}
      drop:  {seconds: 9.8,  from: grasped, to: table}

Every field is checked where it enters, each error naming the file and the line: the
keys (``initial_state``, ``behaviors``; per behavior ``seconds``, ``from``, ``to``,
``paper_name``), a finite number of seconds > 0, states that are names, an initial state
that some behavior starts from or leads to, and every behavior reachable from the initial
state (one no walk can ever take would silently never be explored)."""

from __future__ import annotations

import math
from pathlib import Path

import yaml

from guided_exploration.common.errors import DataError
from guided_exploration.datasets.dataset import behaviors_from_config
from guided_exploration.datasets.features import MAX_FILE_MIB, check_file
from guided_exploration.datasets.graph import BehaviorGraph

KEYS = ("initial_state", "behaviors")
BEHAVIOR_KEYS = ("seconds", "from", "to", "paper_name")


def _lines(path: Path, node: yaml.Node, depth: int = 3, where: tuple = ()) -> dict[tuple, int]:
    """The 1-based line of every mapping key down to ``depth``; a key given twice is an
    error (YAML would keep the last silently)."""
    lines = {where: node.start_mark.line + 1}
    if not isinstance(node, yaml.MappingNode) or len(where) >= depth:
        return lines
    for key, value in node.value:
        if not isinstance(key, yaml.ScalarNode) or key.tag == "tag:yaml.org,2002:merge":
            continue
        inner = (*where, key.value)
        if inner in lines:
            raise DataError(path, f"{_name(inner)} given twice (first at row {lines[inner]})", key.start_mark.line + 1)
        lines.update(_lines(path, value, depth, inner))
        lines[inner] = key.start_mark.line + 1
    return lines


def _name(where: tuple) -> str:
    return ".".join(map(str, where)) or "the document"


def _load(path: Path, max_mib: float) -> tuple[object, dict[tuple, int]]:
    check_file(path, max_mib)
    loader = None
    try:
        loader = yaml.SafeLoader(path.read_bytes())  # decoding starts here
        node = loader.get_single_node()
        lines = _lines(path, node) if node is not None else {}
        return (loader.construct_document(node) if node is not None else None), lines
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = " ".join(p for p in (exc.context, exc.problem) if p)
        raise DataError(path, f"not valid YAML: {problem}", mark.line + 1 if mark else None) from None
    except yaml.YAMLError as exc:
        raise DataError(path, f"not valid YAML: {str(exc).splitlines()[0]}") from None
    except RecursionError:
        raise DataError(path, "not valid YAML: nested too deeply") from None
    finally:
        if loader is not None:
            loader.dispose()


def _positive(seconds) -> bool:
    """A finite number > 0 (YAML's true and false are not numbers)."""
    if isinstance(seconds, bool) or not isinstance(seconds, (int, float)):
        return False
    try:
        return math.isfinite(seconds) and seconds > 0
    except OverflowError:  # an integer too large for a float
        return False


def _state(value) -> bool:
    return isinstance(value, str) and bool(value.strip())


def read_behaviors(
    path: Path, behaviors: list[str], keep: list[str] | None = None, max_mib: float = MAX_FILE_MIB
) -> dict:
    """The spec of ``behaviors`` (every behavior of the data's folders) as
    :func:`~.dataset.behaviors_from_config` reads it, restricted to ``keep`` (default:
    all); without the file every behavior costs 1 s and runs in any state."""
    keep = behaviors if keep is None else keep
    if not path.exists():
        return {"behaviors": {b: {"seconds": 1.0} for b in keep}}
    spec, lines = _load(path, max_mib)

    def fail(problem: str, *where) -> DataError:
        while where and tuple(map(str, where)) not in lines:
            where = where[:-1]
        return DataError(path, problem, lines.get(tuple(map(str, where))))

    if not isinstance(spec, dict) or not isinstance(spec.get("behaviors"), dict):
        raise fail("expected a mapping with a 'behaviors' mapping (and optionally 'initial_state')", "behaviors")
    for key in spec:
        if key not in KEYS:
            raise fail(f"unknown key {key!r} (the keys are {', '.join(KEYS)})", key)
    described = spec["behaviors"]
    for name in described:
        if not isinstance(name, str):
            raise fail(f"behavior name {name!r} is not a name", "behaviors", name)
    unknown = sorted(set(described) - set(behaviors))
    if unknown:
        raise fail(f"behavior {unknown[0]!r} has no observations in the dataset", "behaviors", unknown[0])
    missing = sorted(set(behaviors) - set(described))
    if missing:
        raise fail(f"behavior {missing[0]!r} of contexts/ is not described", "behaviors")
    for name, b in described.items():
        if not isinstance(b, dict):
            raise fail(
                f"behavior {name!r}: expected a mapping of {', '.join(BEHAVIOR_KEYS)}, got {b!r}", "behaviors", name
            )
        for key in b:
            if key not in BEHAVIOR_KEYS:
                raise fail(
                    f"behavior {name!r}: unknown key {key!r} (the keys are {', '.join(BEHAVIOR_KEYS)})",
                    "behaviors",
                    name,
                    key,
                )
        seconds = b.get("seconds")
        if not _positive(seconds):
            raise fail(
                f"behavior {name!r}: seconds must be a finite number > 0, got {seconds!r}", "behaviors", name, "seconds"
            )
        starts = b.get("from")
        starts = [starts] if isinstance(starts, str) else starts
        if starts is not None and (not isinstance(starts, list) or not starts or not all(map(_state, starts))):
            raise fail(
                f"behavior {name!r}: from must be a state or a list of states, got {b.get('from')!r}",
                "behaviors",
                name,
                "from",
            )
        if starts is not None and len(set(starts)) != len(starts):
            raise fail(f"behavior {name!r}: from names a state twice", "behaviors", name, "from")
        if b.get("to") is not None and not _state(b["to"]):
            raise fail(f"behavior {name!r}: to must be a state, got {b['to']!r}", "behaviors", name, "to")
        if "paper_name" in b and not _state(b["paper_name"]):
            raise fail(
                f"behavior {name!r}: paper_name must be a name, got {b['paper_name']!r}",
                "behaviors",
                name,
                "paper_name",
            )
    states = {
        s for b in described.values() for s in ([b["from"]] if isinstance(b.get("from"), str) else b.get("from") or [])
    }
    states |= {b["to"] for b in described.values() if b.get("to")}
    initial = spec.get("initial_state")
    if initial is not None and not _state(initial):
        raise fail(f"initial_state must be a name, got {initial!r}", "initial_state")
    if initial is not None and states and initial not in states:
        raise fail(
            f"initial_state {initial!r} is not a state of any behavior (states: {', '.join(sorted(states))})",
            "initial_state",
        )
    spec = {**spec, "behaviors": {b: described[b] for b in keep}}
    if spec["behaviors"]:
        table, transitions, start = behaviors_from_config(spec)
        if start in set(transitions["from_state"]) | set(transitions["to_state"]):
            never = BehaviorGraph.from_tables(table, transitions, start, 1).unreachable()
        else:  # only behaviors left out (raw: no selected modality) touch the initial state
            never = list(table["behavior"])
        if never:
            raise fail(
                f"behavior {never[0]!r} can never run: no state it starts from is reachable from the initial state "
                f"{start!r}",
                "behaviors",
                never[0],
                "from",
            )
    return spec
