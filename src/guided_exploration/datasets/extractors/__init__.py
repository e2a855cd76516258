"""Feature extractors for raw recordings: each turns one file of a trial folder into one
fixed-length feature vector (docs/raw_recordings.md). ``EXTRACTORS`` maps a modality to
the file names it reads and its function; ``FILES`` maps a file name to its modalities
(an image gives both ``color`` and ``cnn``)."""

from __future__ import annotations

import inspect
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from guided_exploration.datasets.extractors import audio, color, deep, haptic, shape


@dataclass(frozen=True)
class Extractor:
    """``function(path, **params)`` -> 1-d vector; ``infer(path)`` fills the parameters
    left null in the config from the first file of the modality."""

    files: tuple[str, ...]
    function: Callable[..., np.ndarray]
    infer: Callable[[Path], dict] | None = None

    def defaults(self) -> dict:
        return {
            name: p.default
            for name, p in inspect.signature(self.function).parameters.items()
            if p.default is not inspect.Parameter.empty
        }


EXTRACTORS = {
    "audio": Extractor(("audio.wav",), audio.extract),
    "haptics": Extractor(("effort.csv",), haptic.extract, infer=lambda path: {"joints": haptic.joint_names(path)}),
    "color": Extractor(color.FILES, color.extract),
    "fpfh": Extractor(("cloud.pcd",), shape.extract),
    "cnn": Extractor(color.FILES, deep.extract),
}

FILES = {
    name: tuple(modality for modality, e in EXTRACTORS.items() if name in e.files)
    for extractor in EXTRACTORS.values()
    for name in extractor.files
}
