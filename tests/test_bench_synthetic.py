"""make bench-synthetic's errors (benchmarks/synthetic.py): a bad argument or a checkout
that cannot be cloned stops it with a message naming the problem and a non-zero exit,
before anything is written. (Its runs are `dvc exp run -S dataset=synthetic` in fresh
clones, which tests/test_pipeline.py exercises; the benchmark itself is `make bench-synthetic`.)"""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def bench(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "benchmarks/synthetic.py", *args], cwd=ROOT, capture_output=True, text=True, timeout=120
    )


def test_no_runs_is_an_argument_error(tmp_path):
    out = tmp_path / "bench.json"
    done = bench("--runs", "0", "--out", str(out))
    assert done.returncode == 2
    assert "--runs must be at least 1" in done.stderr
    assert not out.exists()


def test_a_checkout_that_cannot_be_cloned_is_named(tmp_path):
    out, missing = tmp_path / "bench.json", tmp_path / "no-such-repository"
    done = bench("--repo", str(missing), "--runs", "1", "--out", str(out))
    assert done.returncode == 1
    assert f"git clone -q {missing}" in done.stderr and "failed" in done.stderr
    assert not out.exists()
