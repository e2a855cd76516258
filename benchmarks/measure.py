"""What the benchmarks measure and how (make bench: exp2.py and pipeline.py, make bench-scale:
scale.py, make bench-synthetic: synthetic.py): wall-clock and CPU seconds of the process tree
(of a command: :func:`timed`, often in a :func:`fresh_clone`), the sampled peak of its resident memory
(RSS of this process and its descendants, summed), named phases, and the machine.

The RSS sum counts shared pages (libraries, memory maps) once per process, so it errs
high; sampling can miss a spike shorter than the interval."""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import threading
import time
from pathlib import Path

import joblib
import numpy as np
import psutil
import sklearn
from joblib import Parallel, delayed

MIB = 2**20


class TreeMemory(threading.Thread):
    """Samples the summed RSS of this process and its descendants; ``peak`` in bytes."""

    def __init__(self, interval: float):
        super().__init__(daemon=True)
        self.interval = interval
        self.peak = 0
        self.peak_processes = 0
        self.samples = 0
        self._stop_event = threading.Event()
        self._root = psutil.Process()

    def sample(self) -> None:
        total, processes = 0, 0
        for process in [self._root, *self._root.children(recursive=True)]:
            try:
                total += process.memory_info().rss
                processes += 1
            except (psutil.NoSuchProcess, psutil.AccessDenied, psutil.ZombieProcess):
                pass
        self.samples += 1
        if total > self.peak:
            self.peak, self.peak_processes = total, processes

    def run(self) -> None:
        while not self._stop_event.is_set():
            self.sample()
            self._stop_event.wait(self.interval)

    def reset(self) -> None:
        self.peak, self.peak_processes = 0, 0

    def stop(self) -> None:
        self._stop_event.set()
        self.join()
        self.sample()


def tree_cpu_seconds() -> float:
    """User + system CPU seconds of this process, its live descendants and its reaped
    children (a worker that exited unreaped is not counted)."""
    root = psutil.Process()
    times = root.cpu_times()
    total = times.user + times.system + times.children_user + times.children_system
    for process in root.children(recursive=True):
        try:
            t = process.cpu_times()
            total += t.user + t.system
        except (psutil.NoSuchProcess, psutil.AccessDenied, psutil.ZombieProcess):
            pass
    return total


class Phases:
    """Wall-clock seconds, CPU seconds of the process tree and the sampled memory peak
    of named phases."""

    def __init__(self, memory: TreeMemory):
        self.memory = memory
        self.seconds: dict[str, float] = {}
        self.cpu_seconds: dict[str, float] = {}
        self.peak_mib: dict[str, float] = {}

    def run(self, name: str, call, *args, **kwargs):
        print(f"[bench] {name} ...", file=sys.stderr, flush=True)
        self.memory.reset()
        cpu = tree_cpu_seconds()
        start = time.perf_counter()
        out = call(*args, **kwargs)
        self.seconds[name] = round(time.perf_counter() - start, 3)
        self.cpu_seconds[name] = round(tree_cpu_seconds() - cpu, 3)
        self.memory.sample()
        self.peak_mib[name] = round(self.memory.peak / MIB, 1)
        print(
            f"[bench] {name}: {self.seconds[name]:.1f} s ({self.cpu_seconds[name]:.1f} CPU s), "
            f"tree RSS peak {self.peak_mib[name]:.0f} MiB",
            file=sys.stderr,
            flush=True,
        )
        return out


def warm_up(jobs: int) -> None:
    """Start the worker pool outside the timings (loky keeps it for the next calls)."""
    Parallel(n_jobs=jobs)(delayed(os.getpid)() for _ in range(max(jobs, 1)))


def machine() -> dict:
    """The machine and the library versions a timing depends on."""
    return {
        "cpu_count": os.cpu_count(),
        "memory_total_mib": round(psutil.virtual_memory().total / MIB),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scikit-learn": sklearn.__version__,
        "joblib": joblib.__version__,
    }


def timed(command: list[str], cwd: Path, log, env: dict | None = None) -> tuple[float, float, int]:
    """Wall seconds, CPU seconds (user + system of the process and the children it reaped)
    and the exit status of ``command``."""
    start = time.perf_counter()
    process = subprocess.Popen(command, cwd=cwd, stdout=log, stderr=subprocess.STDOUT, env=env)
    _, status, usage = os.wait4(process.pid, 0)
    process.returncode = os.waitstatus_to_exitcode(status)
    return time.perf_counter() - start, usage.ru_utime + usage.ru_stime, process.returncode


def bin_first(bin_dir: Path | None) -> str:
    """PATH with ``bin_dir`` (a virtualenv's bin folder) first; this process's PATH when None."""
    return os.environ["PATH"] if bin_dir is None else f"{bin_dir}{os.pathsep}{os.environ['PATH']}"


def fresh_clone(repo: Path, dest: Path, rev: str | None = None) -> str:
    """``git clone`` of ``repo`` into ``dest``, checked out at ``rev`` (else the clone's
    HEAD); returns the commit. A git command that fails stops the benchmark, naming it."""
    for command, cwd in (
        (["git", "clone", "-q", str(repo), str(dest)], dest.parent),
        (["git", "checkout", "-q", rev] if rev else None, dest),
    ):
        if command:
            done = subprocess.run(command, cwd=cwd, capture_output=True, text=True)
            if done.returncode != 0:
                raise SystemExit(f"error: `{' '.join(command)}` failed: {done.stderr.strip()}")
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=dest, capture_output=True, text=True, check=True)
    return head.stdout.strip()
