"""What every stage script shares: reading params.yaml, turning bad input into a clear
message and a non-zero exit, and writing the stage's tracking record once its outputs are
written (data/processed/records/<stage>.json, a DVC output of the stage: stage track logs it
into MLflow, so that no other stage imports MLflow or opens its store), and ending the
stage's process without tearing its interpreter down."""

from __future__ import annotations

import atexit
import contextlib
import logging
import os
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path

STARTED = time.perf_counter()  # about when the stage's process started (its first import)

# A stage runs the library of the tree it runs in: a queued or --temp experiment runs in
# a copy of the repository (.dvc/tmp/exps/...) whose src/ is its own snapshot, while the
# virtualenv's editable install points at the workspace's src/, edited since. So the
# tree's src/ goes first on the path, for this process and those it starts (workers).
SRC = Path(__file__).resolve().parents[1] / "src"
sys.path.insert(0, str(SRC))
os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(SRC), os.environ.get("PYTHONPATH")]))

import guided_exploration  # noqa: E402

if not Path(guided_exploration.__file__).resolve().is_relative_to(SRC):
    raise ImportError(f"guided_exploration imported from {guided_exploration.__file__}, not from {SRC}")

from guided_exploration.common import records, yamlfile  # noqa: E402
from guided_exploration.common.errors import DataError  # noqa: E402
from guided_exploration.common.parallel import keep_freed_memory  # noqa: E402

keep_freed_memory()

PARAMS = Path("params.yaml")


def params(path: str | Path = PARAMS) -> dict:
    return yamlfile.read(path)


def cpu_seconds() -> float:
    """CPU seconds of this process and of the children it has waited for (its workers)."""
    used = os.times()
    return used.user + used.system + used.children_user + used.children_system


def end(code: int = 0) -> None:
    """End the process with ``code`` once its outputs are written and closed: the exit
    handlers run (atexit's: logging's, multiprocessing's, tempfile's), the standard streams
    are flushed, and the interpreter is not torn down (freeing every module's objects one by
    one takes 0.1-0.4 s after sklearn, matplotlib or gensim, 1.2 s after MLflow and its store,
    in each of the pipeline's stage processes). A process with a thread still running
    exits the usual way instead, which waits for it."""
    main = threading.main_thread()
    if any(t.is_alive() and not t.daemon for t in threading.enumerate() if t is not main):
        sys.exit(code)
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    os._exit(code)


def run(main: Callable[[], records.Tracked | None], ending: bool = True) -> None:
    """Run a stage's ``main``; when it returns a :class:`~guided_exploration.common.records.Tracked`
    record, write it, after ``main`` has written every output, to
    data/processed/records/<stage>.json (<stage>: the DVC stage, the script's name and its
    first argument; dvc.yaml declares that file an output of the stage), and the stage's
    wall and CPU seconds beside the store (guided_exploration.common.records); then, with
    ``ending`` (a stage script's process), :func:`end` the process with exit code 0."""
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    try:
        record = main()
    except DataError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    if isinstance(record, records.Tracked):
        stage = records.stage_name(sys.argv[0], sys.argv[1] if len(sys.argv) > 1 else None)
        records.write(
            record,
            records.record_path(stage),
            time.perf_counter() - STARTED,
            cpu_seconds(),
        )
    if ending:
        end(0)
