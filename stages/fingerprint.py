"""Stage fingerprint: what code each stage runs (guided_exploration.config.stage_deps).
Writes data/processed/code/<script>.json per stage script: every file it runs (its imports
followed through the package, and stages/_common.py) with its MD5. Each stage depends on
its script's file, so an edit to a module reruns exactly the stages that run it."""

from pathlib import Path

from _common import run

from guided_exploration.config import stage_deps


def main() -> None:
    prints = stage_deps.write_fingerprints(Path("."))
    files = {f for content in prints.values() for f in content["files"]}
    print(f"{stage_deps.FINGERPRINTS}: {len(prints)} stage scripts, {len(files)} files of code")


if __name__ == "__main__":
    run(main)
