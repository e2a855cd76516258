"""Synthetic raw recordings: a seeded, deterministic generator writing the raw layout
(docs/raw_recordings.md) for a handful of objects whose properties drive the signals.

Weight drives the lift and shake efforts and the loudness of the drop; contents the
rattle heard when shaking, the damping of the drop's ring and the stiffness felt when
pressing or grasping; color the object's pixels; shape its silhouette, its point cloud,
how fast the gripper closes on it and the pitch of the drop's ring. The predicates are
the property words (heavy, light, full, empty, red, green, blue, round, square)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
from PIL import Image

from guided_exploration.common.io import atomic_dir
from guided_exploration.datasets import EXPLORED, UNEXPLORED

PROPERTIES = {
    "weight": ("heavy", "light"),
    "contents": ("full", "empty"),
    "color": ("red", "green", "blue"),
    "shape": ("round", "square"),
}
COLORS = {"red": (200, 35, 30), "green": (40, 160, 50), "blue": (35, 60, 200)}
BACKGROUND = np.array([185.0, 185.0, 185.0])
JOINTS = ("shoulder", "elbow", "wrist", "gripper")
EFFORT_RATE = 50  # samples per second of effort.csv
AUDIO_SECONDS = 0.5
CAMERA_DISTANCE = 0.6  # m from the sensor (the PCD viewpoint) to the object
# behavior: seconds, from state, to state, the files each trial holds
BEHAVIORS = {
    "look": (1.0, "table", "table", ("image.png", "cloud.pcd")),
    "grasp": (4.0, "table", "grasped", ("effort.csv",)),
    "lift": (3.0, "grasped", "lifted", ("effort.csv", "audio.wav")),
    "shake": (4.0, "lifted", "lifted", ("effort.csv", "audio.wav")),
    "drop": (2.0, "lifted", "table", ("audio.wav",)),
    "press": (3.0, "table", "table", ("effort.csv", "audio.wav")),
}
# The behaviors a careful annotator would use to tell each property.
RELEVANT = {
    "weight": ("lift", "shake"),
    "contents": ("shake", "drop", "press"),
    "color": ("look",),
    "shape": ("look", "grasp"),
}


@dataclass(frozen=True)
class SyntheticObject:
    name: str
    split: str
    weight: str
    contents: str
    color: str
    shape: str
    mass: float  # kg
    size: float  # half of the object's width, m
    stiffness: float  # 0..1, how hard it is to squeeze
    rgb: tuple[int, int, int]

    @property
    def words(self) -> set[str]:
        return {self.weight, self.contents, self.color, self.shape}


def _deal(rng: np.random.Generator, n: int, tries: int = 200) -> list[dict[str, str]]:
    """Property words for ``n`` objects: each property's words dealt as evenly as
    possible, and of ``tries`` random deals the one whose properties correlate least (so
    that no two words pick out the same objects)."""
    best, best_score = None, np.inf
    for _ in range(tries):
        deal = {prop: rng.permutation(np.resize(np.array(words), n)) for prop, words in PROPERTIES.items()}
        indicators = {(prop, w): (deal[prop] == w).astype(float) for prop, words in PROPERTIES.items() for w in words}
        score = max(
            abs(np.corrcoef(a, b)[0, 1])
            for (pa, wa), a in indicators.items()
            for (pb, wb), b in indicators.items()
            if pa < pb and a.std() > 0 and b.std() > 0
        )
        if score < best_score:
            best, best_score = deal, score
    return [{prop: str(best[prop][i]) for prop in PROPERTIES} for i in range(n)]


def make_objects(seed: int, n_objects: int) -> list[SyntheticObject]:
    """Objects alternate between O_E and O_U; within each half every property's words
    are dealt evenly (see :func:`_deal`), so each word has positives and negatives in both."""
    if n_objects < 4:
        raise ValueError(f"n_objects must be >= 4, got {n_objects}")
    rng = np.random.default_rng([seed, 0])
    values: dict[int, dict[str, str]] = {}
    for first in (0, 1):
        members = list(range(first, n_objects, 2))
        values.update(zip(members, _deal(rng, len(members))))
    objects = []
    for i in range(n_objects):
        v = values[i]
        base = np.array(COLORS[v["color"]]) + rng.integers(-20, 21, size=3)
        objects.append(
            SyntheticObject(
                name=f"object_{i + 1:02d}",
                split=EXPLORED if i % 2 == 0 else UNEXPLORED,
                mass=float(rng.uniform(0.8, 1.2) if v["weight"] == "heavy" else rng.uniform(0.1, 0.3)),
                size=float(rng.uniform(0.035, 0.055)),
                stiffness=float(rng.uniform(0.8, 1.0) if v["contents"] == "full" else rng.uniform(0.2, 0.4)),
                rgb=tuple(int(c) for c in np.clip(base, 0, 255)),
                **v,
            )
        )
    return objects


# signals ----------------------------------------------------------------------------------
def _ramp(t: np.ndarray, start: float, end: float) -> np.ndarray:
    """0 before ``start``, 1 after ``end``, smooth in between."""
    x = np.clip((t - start) / max(end - start, 1e-9), 0.0, 1.0)
    return x * x * (3 - 2 * x)


def effort(
    behavior: str, obj: SyntheticObject, rng: np.random.Generator, noise: float = 1.0
) -> tuple[np.ndarray, dict, dict]:
    """Time, effort per joint (N m) and position per joint (rad) of one trial."""
    t = np.arange(int(BEHAVIORS[behavior][0] * EFFORT_RATE)) / EFFORT_RATE
    load = 9.81 * obj.mass  # N on the arm
    e = {
        "shoulder": np.full_like(t, 2.0),
        "elbow": np.full_like(t, 1.0),
        "wrist": np.full_like(t, 0.3),
        "gripper": np.zeros_like(t),
    }
    lifting = _ramp(t, 0.5, 1.5)
    if behavior == "grasp":
        contact = 1.0 + (0.055 - obj.size) * 40  # a wider object is touched sooner
        rise = 0.1 if obj.shape == "square" else 0.4  # flat faces stop the fingers at once
        e["gripper"] += (1.5 + 1.5 * obj.stiffness) * _ramp(t, contact, contact + rise)
    elif behavior == "lift":
        e["shoulder"] += 0.4 * load * lifting
        e["elbow"] += 0.25 * load * lifting
        e["gripper"] += 2.0 + obj.mass
    elif behavior == "shake":
        swing = np.sin(2 * np.pi * 3.0 * t)
        e["shoulder"] += 0.4 * load
        e["elbow"] += 0.25 * load + 1.5 * obj.mass * swing
        e["wrist"] += 1.0 * obj.mass * np.sin(2 * np.pi * 3.0 * t + 0.5)
        if obj.contents == "full":
            e["wrist"] += rng.normal(0, 0.2, len(t))  # the contents sloshing
        e["gripper"] += 2.0 + obj.mass
    elif behavior == "press":
        pressing = _ramp(t, 1.0, 2.0) - _ramp(t, 2.2, 2.8)
        e["wrist"] += 3.0 * obj.stiffness * pressing
        e["elbow"] += 1.0 * obj.stiffness * pressing
    for column in e.values():
        column += rng.normal(0, 0.05 * noise, len(t))
    positions = {j: 0.3 * (k + 1) * lifting + rng.normal(0, 0.002, len(t)) for k, j in enumerate(JOINTS)}
    return t, e, positions


def _ring(t: np.ndarray, start: float, frequency: float, decay: float, amplitude: float) -> np.ndarray:
    after = t >= start
    out = np.zeros_like(t)
    out[after] = amplitude * np.exp(-decay * (t[after] - start)) * np.sin(2 * np.pi * frequency * (t[after] - start))
    return out


def audio(behavior: str, obj: SyntheticObject, rng: np.random.Generator, rate: int, noise: float = 1.0) -> np.ndarray:
    """Samples in [-1, 1] of a trial's recording (AUDIO_SECONDS long)."""
    t = np.arange(int(AUDIO_SECONDS * rate)) / rate
    x = rng.normal(0, 0.005 * noise, len(t))
    hum = (0.02 + 0.02 * obj.mass) * (np.sin(2 * np.pi * 120 * t) + 0.5 * np.sin(2 * np.pi * 240 * t))
    if behavior in ("lift", "shake"):
        x += hum
    if behavior == "shake":
        rate_per_s, amplitude = (60, 0.15) if obj.contents == "full" else (3, 0.02)
        for start in rng.uniform(0, AUDIO_SECONDS, rng.poisson(rate_per_s * AUDIO_SECONDS)):
            x += _ring(t, start, rng.uniform(2000, 3000), 300, amplitude * rng.uniform(0.5, 1.5))
    elif behavior == "drop":
        start = 0.05 + rng.uniform(0, 0.02)
        pitch = 1800 if obj.shape == "round" else 900
        decay = 60 if obj.contents == "full" else 15  # the contents damp the ring
        x += _ring(t, start, pitch * rng.uniform(0.95, 1.05), decay, 0.6 * obj.mass)
        click = (t >= start) & (t < start + 0.005)
        x[click] += rng.normal(0, 0.2 * obj.mass, click.sum())
    elif behavior == "press":
        x += rng.normal(0, 0.01 * noise, len(t))
    return np.clip(x, -1, 1)


def image(obj: SyntheticObject, rng: np.random.Generator, size: int, noise: float = 1.0) -> np.ndarray:
    """[row, column, RGB] uint8: the object on a plain background, seen from above."""
    rows, cols = np.mgrid[0:size, 0:size].astype(np.float64)
    cy, cx = size / 2 + rng.integers(-4, 5), size / 2 + rng.integers(-4, 5)
    r = obj.size / 0.055 * 0.3 * size
    dy, dx = rows - cy, cols - cx
    inside = (dy**2 + dx**2 <= r**2) if obj.shape == "round" else (np.maximum(abs(dy), abs(dx)) <= 0.9 * r)
    pixels = np.broadcast_to(BACKGROUND, (size, size, 3)).copy()
    shade = 0.85 + 0.15 * np.clip(-dy / r, -1, 1)  # lit from the top
    pixels[inside] = np.array(obj.rgb) * shade[inside][:, None]
    pixels += rng.normal(0, 4 * noise, pixels.shape)
    return np.clip(np.rint(pixels), 0, 255).astype(np.uint8)


def cloud(obj: SyntheticObject, rng: np.random.Generator, n_points: int, noise: float = 1.0) -> np.ndarray:
    """[point, xyz] in m: the surface of the object that the sensor at the origin sees."""
    center = np.array([rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02), CAMERA_DISTANCE])
    points = np.empty((0, 3))
    while len(points) < n_points:
        if obj.shape == "round":
            normals = rng.normal(size=(2 * n_points, 3))
            normals /= np.linalg.norm(normals, axis=1, keepdims=True)
            surface = center + obj.size * normals
        else:
            axis = rng.integers(0, 3, 2 * n_points)
            sign = rng.choice([-1.0, 1.0], 2 * n_points)
            surface = rng.uniform(-1, 1, (2 * n_points, 3))
            surface[np.arange(len(axis)), axis] = sign
            normals = np.zeros_like(surface)
            normals[np.arange(len(axis)), axis] = sign
            surface = center + obj.size * surface
        seen = np.einsum("ij,ij->i", normals, -surface) > 0
        points = np.vstack([points, surface[seen]])
    return points[:n_points] + rng.normal(0, 0.0005 * noise, (n_points, 3))


# files ------------------------------------------------------------------------------------
def write_pcd(path: Path, points: np.ndarray) -> None:
    header = (
        "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
        f"COUNT 1 1 1\nWIDTH {len(points)}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {len(points)}\nDATA ascii\n"
    )
    path.write_text(header + "".join(f"{x:.6f} {y:.6f} {z:.6f}\n" for x, y, z in points))


def write_effort(path: Path, t: np.ndarray, efforts: dict, positions: dict) -> None:
    columns = ["time", *efforts, *(f"position_{j}" for j in positions)]
    table = np.column_stack([t, *efforts.values(), *positions.values()])
    path.write_text(",".join(columns) + "\n" + "".join(",".join(f"{v:.6f}" for v in row) + "\n" for row in table))


def write_trial(
    folder: Path,
    behavior: str,
    obj: SyntheticObject,
    rng: np.random.Generator,
    sample_rate: int,
    image_size: int,
    cloud_points: int,
    noise: float,
) -> None:
    from scipy.io import wavfile

    folder.mkdir(parents=True)
    for name in BEHAVIORS[behavior][3]:
        if name == "image.png":
            Image.fromarray(image(obj, rng, image_size, noise)).save(folder / name)
        elif name == "cloud.pcd":
            write_pcd(folder / name, cloud(obj, rng, cloud_points, noise))
        elif name == "effort.csv":
            write_effort(folder / name, *effort(behavior, obj, rng, noise))
        else:
            wavfile.write(
                folder / name,
                sample_rate,
                np.rint(audio(behavior, obj, rng, sample_rate, noise) * 32767).astype(np.int16),
            )


def _labels(objects: list[SyntheticObject], rng: np.random.Generator) -> str:
    """Three votes per (predicate, object): two annotators are right, the third errs 15% of the time."""
    lines = ["predicate,object,label"]
    for words in PROPERTIES.values():
        for word in words:
            for obj in objects:
                truth = word in obj.words
                for vote in (truth, truth, truth != (rng.random() < 0.15)):
                    lines.append(f"{word},{obj.name},{int(vote)}")
    return "\n".join(lines) + "\n"


def _annotations(rng: np.random.Generator, n_annotators: int = 6) -> str:
    """Which behaviors each annotator would use per predicate: the first ones mostly mark
    the relevant behaviors, the last marks at random (and is dropped by the kappa filter)."""
    lines = ["annotator,predicate,behavior"]
    for a in range(n_annotators):
        careless = a == n_annotators - 1
        for prop, words in PROPERTIES.items():
            for word in words:
                for behavior in BEHAVIORS:
                    p = 0.4 if careless else (0.9 if behavior in RELEVANT[prop] else 0.05)
                    if rng.random() < p:
                        lines.append(f"a{a + 1},{word},{behavior}")
    return "\n".join(lines) + "\n"


def generate(
    out: Path,
    seed: int = 0,
    n_objects: int = 18,
    trials: int = 3,
    sample_rate: int = 8000,
    image_size: int = 64,
    cloud_points: int = 400,
    noise: float = 1.0,
) -> list[SyntheticObject]:
    """Write the raw layout of ``n_objects`` objects explored ``trials`` times with every
    behavior under ``out`` (replaced as a whole, atomically); ``noise`` scales every
    sensor's noise. The same arguments give byte-identical files."""
    objects = make_objects(seed, n_objects)
    with atomic_dir(out) as tmp:
        for i, obj in enumerate(objects):
            for b, behavior in enumerate(BEHAVIORS):
                for k in range(1, trials + 1):
                    rng = np.random.default_rng([seed, 1, i, b, k])
                    write_trial(
                        tmp / obj.name / behavior / f"trial_{k}",
                        behavior,
                        obj,
                        rng,
                        sample_rate,
                        image_size,
                        cloud_points,
                        noise,
                    )
        (tmp / "objects.csv").write_text("object,split\n" + "".join(f"{o.name},{o.split}\n" for o in objects))
        (tmp / "labels.csv").write_text(_labels(objects, np.random.default_rng([seed, 2])))
        (tmp / "behavior_annotations.csv").write_text(_annotations(np.random.default_rng([seed, 3])))
        spec = {
            "initial_state": "table",
            "behaviors": {b: {"seconds": s, "from": f, "to": t} for b, (s, f, t, _) in BEHAVIORS.items()},
        }
        (tmp / "behaviors.yaml").write_text(yaml.safe_dump(spec, sort_keys=False))
    return objects
