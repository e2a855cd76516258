"""An example robot's pre-extracted features in the generic layout (docs/data.md, "Your own
data"): what a user's folder looks like, for the walkthrough
``guided-exploration example <folder>``. Twelve objects with a color, a weight and a
sound; five behaviors, each with one sensor (look: color, press and lift: haptics,
shake and drop: audio) and three trials; labels for six words; ``behaviors.yaml`` with the times and a
state graph; no behavior annotations (so ba and ba+lex are not run on it)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from guided_exploration.common.errors import DataError

# Each object's latent properties: (color, weight, sound); the words below are read off them.
OBJECTS = {
    "red_mug": ("red", "heavy", "quiet"),
    "red_ball": ("red", "light", "noisy"),
    "red_box": ("red", "heavy", "noisy"),
    "red_cup": ("red", "light", "quiet"),
    "green_jar": ("green", "heavy", "quiet"),
    "green_can": ("green", "light", "noisy"),
    "green_tin": ("green", "heavy", "noisy"),
    "green_pot": ("green", "light", "quiet"),
    "blue_bottle": ("blue", "heavy", "quiet"),
    "blue_rattle": ("blue", "light", "noisy"),
    "blue_brick": ("blue", "heavy", "noisy"),
    "blue_sponge": ("blue", "light", "quiet"),
}
WORDS = {"red": 0, "green": 0, "heavy": 1, "light": 1, "noisy": 2, "loud": 2}
COLORS = {"red": [0.9, 0.1, 0.1], "green": [0.1, 0.8, 0.2], "blue": [0.1, 0.2, 0.9]}
BEHAVIORS_YAML = """\
# Seconds per behavior and the state graph (from -> to): shake and drop need the object held.
initial_state: table
behaviors:
  look: {seconds: 1.0, from: table, to: table}
  press: {seconds: 3.0, from: table, to: table}
  lift: {seconds: 6.0, from: table, to: held}
  shake: {seconds: 4.0, from: held, to: held}
  drop: {seconds: 2.0, from: held, to: table}
"""
CONTEXTS = {
    "look__color": "look",
    "press__haptics": "press",
    "lift__haptics": "lift",
    "shake__audio": "shake",
    "drop__audio": "drop",
}
NOISE = 0.4
TRIALS = 3


def _features(props: tuple[str, str, str], behavior: str, rng: np.random.Generator) -> np.ndarray:
    """One trial's feature vector: each behavior senses some properties, some weakly."""
    color, weight, sound = props
    heavy, noisy = weight == "heavy", sound == "noisy"
    if behavior == "look":  # an RGB histogram-like summary
        base = np.array(COLORS[color] + [0.5, 0.5])
    elif behavior == "press":  # joint efforts of a press: weight shows a little
        base = np.array([1.0, 1.0, 0.5]) * (1.2 if heavy else 1.0)
    elif behavior == "lift":  # joint efforts of a lift: weight shows clearly
        base = np.array([2.0, 1.5, 0.5, 0.2]) * (2.0 if heavy else 1.0)
    elif behavior == "shake":  # audio band energies of a shake
        base = np.array([0.3, 0.6, 0.9, 0.6, 0.3]) * (2.5 if noisy else 0.8)
    else:  # drop: audio, loud for heavy and for noisy objects
        base = np.array([0.5, 0.8, 0.5]) * (1.0 + 0.8 * heavy + 0.8 * noisy)
    return base + rng.normal(0.0, NOISE, size=base.shape)


def write_example(root: str | Path, seed: int = 0) -> Path:
    """Write the example folder at ``root`` (which must not exist); returns it."""
    root = Path(root)
    if root.exists():
        raise DataError(root, "already exists: name a new folder for the example")
    rng = np.random.default_rng(seed)
    (root / "contexts").mkdir(parents=True)
    names = list(OBJECTS)
    # Half the objects explored (O_E: their words are the known ones), half not (O_U): two of
    # each color on each side, so every word has >= 2 positives and negatives on both.
    split = ["explored" if i % 4 < 2 else "unexplored" for i in range(len(names))]
    pd.DataFrame({"object": names, "split": split}).to_csv(root / "objects.csv", index=False)
    for context, behavior in CONTEXTS.items():
        rows = []
        for name in names:
            for trial in range(1, TRIALS + 1):
                values = _features(OBJECTS[name], behavior, rng)
                rows.append(
                    {"object": name, "trial": trial, **{f"f{i}": round(float(v), 4) for i, v in enumerate(values)}}
                )
        pd.DataFrame(rows).to_csv(root / "contexts" / f"{context}.csv", index=False)
    labels = [
        {
            "predicate": word,
            "object": name,
            "label": int(OBJECTS[name][WORDS[word]] == ("noisy" if word == "loud" else word)),
        }
        for word in WORDS
        for name in names
    ]
    pd.DataFrame(labels).to_csv(root / "labels.csv", index=False)
    (root / "behaviors.yaml").write_text(BEHAVIORS_YAML)
    return root
