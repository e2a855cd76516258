"""What the tests that run the real pipeline share: a command run with the virtualenv's
tools, a copy of the repository as a clean clone would have it, a robot folder of the
tests' own (the custom layout)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd

from guided_exploration.protocols.budget import policies as policies_module

ROOT = Path(__file__).resolve().parents[1]


def run(cmd: list[str], cwd: Path, check: bool = True, **env_vars: str) -> subprocess.CompletedProcess:
    """``cmd`` in ``cwd`` with the virtualenv's tools first on PATH (and ``env_vars`` set)."""
    env = {
        **os.environ,
        "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
        "DVC_NO_ANALYTICS": "1",
        **env_vars,
    }
    result = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    if check and result.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed ({result.returncode}):\n{result.stdout}\n{result.stderr}")
    return result


def copy_repository(dest: Path, which: list[str]) -> Path:
    """The files `git ls-files <which>` lists, committed in a new git repository at ``dest``."""
    files = subprocess.run(
        ["git", "ls-files", *which], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.split()
    for rel in files:
        if (ROOT / rel).is_file():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / rel, dest / rel)
    for cmd in (
        ["git", "init", "-q"],
        ["git", "add", "-A"],
        ["git", "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "copy"],
    ):
        run(cmd, dest)
    return dest


def working_copy(dest: Path) -> Path:
    """The working tree's files (tracked and new, not ignored) committed in a new git
    repository at ``dest``: what a clean clone of them would hold."""
    return copy_repository(dest, ["-co", "--exclude-standard"])


# A robot of the test's own: 10 objects, 3 behaviors with their times and state graph
# (behaviors.yaml), no behavior annotations. Each object has a color, a hardness and a sound.
ROBOT = {
    "apple": ("red", "hard", "quiet"),
    "cherry": ("red", "soft", "loud"),
    "brick": ("red", "hard", "loud"),
    "tomato": ("red", "soft", "quiet"),
    "sky_ball": ("blue", "soft", "loud"),
    "lapis": ("blue", "hard", "quiet"),
    "jeans": ("blue", "soft", "quiet"),
    "anvil": ("blue", "hard", "loud"),
    "plum": ("blue", "soft", "quiet"),
    "stone": ("red", "hard", "loud"),
}
ROBOT_WORDS = {"red": 0, "blue": 0, "hard": 1, "soft": 1, "loud": 2, "quiet": 2}


def make_robot(root: Path, words: dict[str, int] = ROBOT_WORDS) -> Path:
    import numpy as np

    rng = np.random.default_rng(7)
    (root / "contexts").mkdir(parents=True)
    names = list(ROBOT)
    rows = ["object,split"] + [f"{n},{'explored' if i % 2 == 0 else 'unexplored'}" for i, n in enumerate(names)]
    (root / "objects.csv").write_text("\n".join(rows) + "\n")
    sense = {"look__rgb": 0, "squeeze__force": 1, "tap__sound": 2}
    for context, prop in sense.items():
        lines = ["object,trial,a,b,c"]
        for n in names:
            signal = float(ROBOT[n][prop] in ("red", "hard", "loud"))
            for t in range(1, 4):
                lines.append(f"{n},{t}," + ",".join(f"{signal * w + rng.normal(0, 0.3):.4f}" for w in (1.0, 0.5, -0.5)))
        (root / "contexts" / f"{context}.csv").write_text("\n".join(lines) + "\n")
    labels = ["predicate,object,label"] + [f"{w},{n},{int(ROBOT[n][p] == w)}" for w, p in words.items() for n in names]
    (root / "labels.csv").write_text("\n".join(labels) + "\n")
    (root / "behaviors.yaml").write_text(
        "initial_state: table\nbehaviors:\n  look: {seconds: 1.5, from: table, to: table}\n"
        "  squeeze: {seconds: 4.0, from: table, to: table}\n  tap: {seconds: 2.5, from: table, to: table}\n"
    )
    return root


def categorical(policies: pd.DataFrame) -> pd.DataFrame:
    """A reference frame's label columns as categories (a column already categorical is
    left as it is) and its sequences as text, as protocols.budget.policies.sample_policies
    makes them."""
    for column in policies_module.TEXT_COLUMNS:
        if not isinstance(policies[column].dtype, pd.CategoricalDtype):
            policies[column] = policies[column].astype("category")
    policies[policies_module.POLICY] = policies[policies_module.POLICY].astype("str")
    return policies
