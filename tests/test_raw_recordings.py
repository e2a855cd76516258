"""Raw recordings: each extractor's output shape and a physical property it must show, the
synthetic generator, the raw layout reader, and bad recordings (an error naming the file,
the ingest stage exiting 2 with nothing written). Fixtures are generated here."""

from __future__ import annotations

import dataclasses
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image
from scipy.io import wavfile

from guided_exploration import datasets
from guided_exploration.common.errors import DataError
from guided_exploration.config.params import compose
from guided_exploration.datasets.extractors import EXTRACTORS, FILES, audio, color, deep, haptic, shape
from guided_exploration.synthetic import recordings as synthetic

ROOT = Path(__file__).resolve().parents[1]
CORE = ["audio", "haptics", "color"]


def has(module: str) -> bool:
    try:
        __import__(module)
    except Exception:  # not installed, a system library missing, or built for another torch
        return False
    return True


HAS_OPEN3D = has("open3d")
SMALL = {"seed": 0, "n_objects": 6, "trials": 2, "cloud_points": 200}


def tone(path: Path, frequency: float, rate: int, seconds: float = 0.5, amplitude: float = 0.5) -> Path:
    t = np.arange(int(rate * seconds)) / rate
    wavfile.write(path, rate, np.rint(amplitude * np.sin(2 * np.pi * frequency * t) * 32767).astype(np.int16))
    return path


def picture(path: Path, rgb: tuple[int, int, int], background=(200, 200, 200), mode: str = "RGB") -> Path:
    pixels = np.full((32, 32, 3), background, dtype=np.uint8)
    pixels[8:24, 8:24] = rgb
    Image.fromarray(pixels).convert(mode).save(path)
    return path


# extractors ---------------------------------------------------------------------------------
def test_registry_maps_trial_files_to_modalities():
    assert FILES["audio.wav"] == ("audio",) and FILES["effort.csv"] == ("haptics",)
    assert FILES["image.png"] == FILES["image.jpg"] == ("color", "cnn") and FILES["cloud.pcd"] == ("fpfh",)
    assert EXTRACTORS["audio"].defaults() == {"n_fft": 128, "time_bins": 10, "sample_rate": None}


@pytest.mark.parametrize("rate", [8000, 16000])
def test_a_1khz_tone_lands_in_its_dft_bin(tmp_path, rate):
    features = audio.extract(tone(tmp_path / "audio.wav", 1000, rate))
    assert features.shape == (10 * 65,)
    spectrum = features.reshape(10, 65)
    assert (spectrum.argmax(axis=1) == round(1000 * 128 / rate)).all()  # in every time bin
    assert spectrum.max() == pytest.approx(0.5 * 128 / 4, rel=0.05)  # a sine of amplitude a peaks at a n_fft / 4
    assert audio.extract(tmp_path / "audio.wav", n_fft=256, time_bins=4).shape == (4 * 129,)


def test_audio_sample_rate_and_length_are_checked(tmp_path):
    with pytest.raises(DataError, match=r"audio\.wav: sample rate 16000 Hz, expected 8000 Hz"):
        audio.extract(tone(tmp_path / "audio.wav", 1000, 16000), sample_rate=8000)
    with pytest.raises(DataError, match=r"audio\.wav: recording of 100 samples is shorter than one DFT window"):
        audio.extract(tone(tmp_path / "audio.wav", 1000, 8000, seconds=100 / 8000))


def _lift_efforts(tmp_path: Path, mass: float) -> np.ndarray:
    obj = dataclasses.replace(synthetic.make_objects(0, 4)[0], mass=mass)
    path = tmp_path / f"effort_{mass}.csv"
    synthetic.write_effort(path, *synthetic.effort("lift", obj, np.random.default_rng(7)))
    return haptic.extract(path, joints=list(synthetic.JOINTS))


def test_a_heavier_object_gives_a_larger_lift_effort(tmp_path):
    heavy, light = _lift_efforts(tmp_path, 1.0), _lift_efforts(tmp_path, 0.2)
    assert heavy.shape == light.shape == (4 * 10,)
    shoulder = slice(0, 10)  # features are [joint, time bin]; the shoulder comes first
    assert heavy[shoulder][-3:].mean() > light[shoulder][-3:].mean() + 2.0  # once lifted: 0.4 g (1.0 - 0.2) N m more
    assert abs(heavy[shoulder][0] - light[shoulder][0]) < 0.2  # before the lift, the same


def test_haptic_resampling_averages_equal_time_spans(tmp_path):
    t = np.linspace(0, 2, 201)
    path = tmp_path / "effort.csv"
    path.write_text("time,a,position_a\n" + "".join(f"{x},{x},{-x}\n" for x in t))
    features = haptic.extract(path, time_bins=4)
    assert features == pytest.approx([0.25, 0.75, 1.25, 1.75], abs=0.01)
    assert haptic.extract(path, time_bins=4, positions=True)[4:] == pytest.approx(
        [-0.25, -0.75, -1.25, -1.75], abs=0.01
    )
    sparse = tmp_path / "sparse.csv"
    sparse.write_text("time,a\n0,0\n10,10\n")  # spans without samples are interpolated
    assert haptic.extract(sparse, time_bins=5) == pytest.approx([0, 3, 5, 7, 10])


def test_a_red_object_fills_the_red_bins(tmp_path):
    features = color.extract(picture(tmp_path / "image.png", (230, 20, 20)))
    assert features.shape == (3 * 8,)
    red, green, blue = features.reshape(3, 8)
    assert red[7] == 1.0 and green[0] == 1.0 and blue[0] == 1.0  # the grey background is left out
    assert color.extract(tmp_path / "image.png", bins=4).shape == (12,)
    whole = tmp_path / "close_up.png"
    Image.fromarray(np.full((8, 8, 3), (20, 20, 230), dtype=np.uint8)).save(whole)
    assert color.extract(whole).reshape(3, 8)[2, 7] == 1.0  # no background: the whole image
    rgba = np.zeros((8, 8, 4), dtype=np.uint8)
    rgba[2:6, 2:6] = (20, 230, 20, 255)  # transparency, not the border, marks the object
    Image.fromarray(rgba).save(tmp_path / "cutout.png")
    assert color.extract(tmp_path / "cutout.png").reshape(3, 8)[1, 7] == 1.0


@pytest.mark.skipif(not HAS_OPEN3D, reason="the shape extra (open3d) is not installed")
def test_fpfh_of_a_flat_surface_is_peakier_than_a_curved_one(tmp_path):
    rng = np.random.default_rng(0)
    plane = np.column_stack(
        [rng.uniform(-0.05, 0.05, 400), rng.uniform(-0.05, 0.05, 400), 0.6 + rng.normal(0, 5e-4, 400)]
    )
    synthetic.write_pcd(tmp_path / "plane.pcd", plane)
    ball = dataclasses.replace(synthetic.make_objects(0, 4)[0], shape="round")
    synthetic.write_pcd(tmp_path / "ball.pcd", synthetic.cloud(ball, rng, 400))
    flat, curved = shape.extract(tmp_path / "plane.pcd"), shape.extract(tmp_path / "ball.pcd")
    assert flat.shape == curved.shape == (33,) and np.isfinite(flat).all()

    def peaks(h):  # the largest bin of each of the three angle histograms
        return h.reshape(3, 11).max(axis=1).sum()

    assert peaks(flat) > peaks(curved) + 50
    scaled = tmp_path / "plane_mm.pcd"
    synthetic.write_pcd(scaled, plane * 1000)  # radii are relative: units do not matter
    assert shape.extract(scaled) == pytest.approx(flat, abs=1.0)


def test_deep_features_from_the_bundled_efficientnet(tmp_path):
    pytest.importorskip("torch", reason="the deep extra (torch) is not installed")
    pytest.importorskip("efficientnet_lite_pytorch", reason="the deep extra is not installed")
    red = deep.extract(picture(tmp_path / "red.png", (230, 20, 20)))
    blue = deep.extract(picture(tmp_path / "blue.png", (20, 20, 230)))
    assert red.shape == (1280,) and np.isfinite(red).all() and (red >= 0).all()  # pooled ReLU6 outputs
    assert np.array_equal(red, deep.extract(tmp_path / "red.png"))
    assert np.linalg.norm(red - blue) > 1.0


@pytest.mark.skipif(not has("torchvision"), reason="VGG16 fc7 needs torchvision, not part of the deep extra")
def test_vgg16_fc7_with_the_users_weights(tmp_path):
    import torch
    from torchvision import models

    weights = tmp_path / "vgg16.pth"
    torch.save(models.vgg16(weights=None).state_dict(), weights)
    features = deep.extract(picture(tmp_path / "image.png", (230, 20, 20)), backbone="vgg16", weights=str(weights))
    assert features.shape == (4096,) and np.isfinite(features).all()


def test_vgg16_without_weights_is_a_clear_error(tmp_path):
    pytest.importorskip("torch", reason="the deep extra (torch) is not installed")
    image = picture(tmp_path / "image.png", (230, 20, 20))
    if not has("torchvision"):
        with pytest.raises(
            DataError, match=r"image\.png: needs the optional extra 'deep' \(torchvision does not import"
        ):
            deep.extract(image, backbone="vgg16")
        return
    with pytest.raises(DataError, match="backbone vgg16 needs extractors.cnn.weights"):
        deep.extract(image, backbone="vgg16")


# the synthetic generator and the raw layout -------------------------------------------------
@pytest.fixture(scope="module")
def synthetic_root(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("synthetic") / "recordings"
    synthetic.generate(root, **SMALL)
    return root


def modalities() -> list[str]:
    return CORE + (["fpfh"] if HAS_OPEN3D else [])


def read_raw(root: Path, **config) -> datasets.Dataset:
    return datasets.read("raw", {"format": "raw", "path": str(root), "modalities": modalities(), **config})


def copy_of(root: Path, tmp_path: Path) -> Path:
    return Path(shutil.copytree(root, tmp_path / "recordings"))


def test_generator_is_deterministic(tmp_path, synthetic_root):
    again = tmp_path / "again"
    synthetic.generate(again, **SMALL)
    files = sorted(p.relative_to(synthetic_root) for p in synthetic_root.rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(again) for p in again.rglob("*") if p.is_file())
    assert all((synthetic_root / f).read_bytes() == (again / f).read_bytes() for f in files)
    other = tmp_path / "other"
    synthetic.generate(other, **{**SMALL, "seed": 1})
    wav = Path("object_01/drop/trial_1/audio.wav")
    assert (other / wav).read_bytes() != (synthetic_root / wav).read_bytes()
    first, second = read_raw(synthetic_root), read_raw(again)
    for context, obs in first.observations.items():
        assert np.array_equal(obs.features, second.observations[context].features)


def test_objects_split_so_every_word_has_both_labels_in_both_halves():
    objects = synthetic.make_objects(0, 18)
    for words in synthetic.PROPERTIES.values():
        for word in words:
            for part in (datasets.EXPLORED, datasets.UNEXPLORED):
                half = [o for o in objects if o.split == part]
                positive = sum(word in o.words for o in half)
                assert 2 <= positive <= len(half) - 2, (word, part)


def test_reading_the_synthetic_layout(synthetic_root):
    ds = read_raw(synthetic_root)
    expected = {
        "look__color",
        "grasp__haptics",
        "lift__haptics",
        "lift__audio",
        "shake__haptics",
        "shake__audio",
        "drop__audio",
        "press__haptics",
        "press__audio",
    } | ({"look__fpfh"} if HAS_OPEN3D else set())
    assert set(ds.observations) == expected
    dims = ds.contexts.set_index("context")["dimension"]
    assert dims["drop__audio"] == 650 and dims["lift__haptics"] == 40 and dims["look__color"] == 24
    assert set(ds.contexts["observations_per_object"]) == {2} and ds.max_uses == 2
    assert len(ds.objects) == 6 and set(ds.predicates["predicate"]) == {
        w for ws in synthetic.PROPERTIES.values() for w in ws
    }
    assert ds.behaviors.set_index("behavior").loc["grasp", "seconds"] == 4.0
    assert ds.initial_state == "table" and ("lift", "grasped", "lifted") in set(map(tuple, ds.transitions.to_numpy()))
    annotations = ds.behavior_annotations.set_index(["predicate", "behavior"])["score"]
    assert annotations["heavy", "lift"] > annotations["heavy", "look"]
    assert not ds.behavior_annotators.set_index("annotator").loc["a6", "kept"]  # the careless annotator
    assert ds.notes["n_skipped_files"] == ({} if HAS_OPEN3D else {"cloud.pcd": 12})
    lift = ds.observations["lift__haptics"]
    heavy = ds.objects.loc[[("heavy" in o.words) for o in synthetic.make_objects(0, 6)], "object"].to_numpy()
    lifted = lift.features[:, 7:10].mean(axis=1)  # the shoulder once lifted
    assert lifted[np.isin(lift.objects, heavy)].min() > lifted[~np.isin(lift.objects, heavy)].max()


def test_unknown_files_are_counted_and_files_of_unselected_modalities_skipped(tmp_path, synthetic_root, caplog):
    root = copy_of(synthetic_root, tmp_path)
    (root / "object_02" / "look" / "trial_1" / "notes.txt").write_text("camera refocused")
    (root / "README.txt").write_text("recorded in the lab")
    with caplog.at_level("INFO"):
        ds = read_raw(root, modalities=["haptics"])
    assert set(ds.observations) == {"grasp__haptics", "lift__haptics", "shake__haptics", "press__haptics"}
    skipped = ds.notes["n_skipped_files"]
    assert skipped["notes.txt"] == 1 and skipped["README.txt"] == 1 and skipped["audio.wav"] == 6 * 4 * 2
    assert skipped["image.png"] == 12 and skipped["cloud.pcd"] == 12
    assert "skipped 1 file(s) named notes.txt" in caplog.text


def _break(root: Path, case: str) -> tuple[Path, str]:
    """Damage one recording; returns the file named by the error and its pattern."""
    trial = root / "object_03" / "shake" / "trial_2"
    if case == "corrupt wav":
        (trial / "audio.wav").write_bytes(b"RIFF\x10\x00\x00\x00WAVEnot audio at all")
        return trial / "audio.wav", "not a readable WAV file"
    if case == "truncated wav":
        data = (trial / "audio.wav").read_bytes()
        (trial / "audio.wav").write_bytes(data[: len(data) // 2])
        return trial / "audio.wav", "truncated WAV file: Reached EOF prematurely"
    if case == "missing joint":
        lines = (trial / "effort.csv").read_text().splitlines()
        drop = lines[0].split(",").index("elbow")
        (trial / "effort.csv").write_text(
            "\n".join(",".join(c for i, c in enumerate(line.split(",")) if i != drop) for line in lines) + "\n"
        )
        return trial / "effort.csv", "row 1: no column for joint 'elbow'"
    if case == "non-numeric effort":
        lines = (trial / "effort.csv").read_text().splitlines()
        lines[5] = lines[5].replace(",", ",x", 1)
        (trial / "effort.csv").write_text("\n".join(lines) + "\n")
        return trial / "effort.csv", "row 6: column 2: non-numeric value"
    look = root / "object_03" / "look" / "trial_2"
    if case == "16-bit image":
        Image.fromarray(np.full((8, 8), 30000, dtype=np.uint16)).save(look / "image.png")
        return look / "image.png", "image mode 'I;16' is not supported"
    if case == "CMYK image":
        (look / "image.png").unlink()
        picture(look / "image.jpg", (230, 20, 20), mode="CMYK")
        return look / "image.jpg", "image mode 'CMYK' is not supported"
    if case == "two images":
        shutil.copy(look / "image.png", look / "image.jpg")
        return look, "holds both image.jpg and image.png"
    if case == "truncated pcd":
        data = (look / "cloud.pcd").read_bytes()
        (look / "cloud.pcd").write_bytes(data[: len(data) // 2])
        return look / "cloud.pcd", "truncated PCD: the header declares 200 points, the data holds"
    if case == "missing file":
        (trial / "audio.wav").unlink()
        return trial / "audio.wav", r"missing trial 2 of context shake__audio \(expected trials 1\.\.2\)"
    if case == "missing trial":
        shutil.rmtree(trial)
        return trial / "audio.wav", "missing trial 2 of context shake__audio"
    if case == "stray folder":
        (root / "object_03" / "shake" / "extra").mkdir()
        return root / "object_03" / "shake" / "extra", r"expected only trial_<k> folders"
    if case == "unknown object folder":
        (root / "object_99").mkdir()
        return root / "object_99", "folder names no object of objects.csv"
    raise AssertionError(case)


CASES = [
    "corrupt wav",
    "truncated wav",
    "missing joint",
    "non-numeric effort",
    "16-bit image",
    "CMYK image",
    "two images",
    "truncated pcd",
    "missing file",
    "missing trial",
    "stray folder",
    "unknown object folder",
]


@pytest.mark.parametrize("case", CASES)
def test_bad_recordings_name_the_file(tmp_path, synthetic_root, case):
    if case == "truncated pcd" and not HAS_OPEN3D:
        pytest.skip("the shape extra (open3d) is not installed")
    root = copy_of(synthetic_root, tmp_path)
    path, pattern = _break(root, case)
    with pytest.raises(DataError, match=pattern) as info:
        read_raw(root, extractors={"haptics": {"joints": list(synthetic.JOINTS)}})
    assert info.value.file == str(path)


def test_a_missing_extra_is_an_error_naming_the_file_and_the_extra(tmp_path, synthetic_root, monkeypatch):
    monkeypatch.setitem(sys.modules, "open3d", None)  # as if the shape extra were not installed
    with pytest.raises(
        DataError,
        match=r"look/trial_1/cloud\.pcd: needs the optional extra 'shape' \(open3d does not "
        r"import.*requirements-shape\.lock",
    ):
        read_raw(synthetic_root, modalities=["fpfh"])


def test_bad_extractor_config(synthetic_root):
    with pytest.raises(DataError, match=r"params\.yaml: dataset\.raw\.modalities: unknown modality 'smell'"):
        read_raw(synthetic_root, modalities=["audio", "smell"])
    with pytest.raises(
        DataError,
        match=r"dataset\.raw\.extractors\.audio: unknown parameter 'nfft'; known: n_fft, time_bins, sample_rate",
    ):
        read_raw(synthetic_root, extractors={"audio": {"nfft": 64}})


def test_ingest_stage_exits_2_and_writes_nothing(tmp_path, synthetic_root):
    root = copy_of(synthetic_root, tmp_path)
    path, problem = _break(root, "corrupt wav")
    work = tmp_path / "work"
    work.mkdir()
    config = {"format": "raw", "path": str(root), "modalities": CORE}
    (work / "params.yaml").write_text(yaml.safe_dump({"dataset": {"raw": config}}))
    env = {**os.environ, "PYTHONPATH": str(ROOT / "stages")}
    result = subprocess.run(
        [sys.executable, str(ROOT / "stages" / "ingest.py"), "raw"], cwd=work, env=env, capture_output=True, text=True
    )
    assert result.returncode == 2
    assert f"error: {path}: {problem}" in result.stderr and "Traceback" not in result.stderr
    assert not (work / "data").exists() and not (work / "reports").exists()


def test_synthesize_and_ingest_stages(tmp_path):
    work = tmp_path / "work"
    work.mkdir()
    config = {
        **yaml.safe_load((ROOT / "conf" / "dataset" / "synthetic.yaml").read_text())["dataset"]["synthetic"],
        "modalities": CORE,
    }
    config["generator"] = {**config["generator"], **SMALL}
    (work / "params.yaml").write_text(
        yaml.safe_dump({"dataset": {"synthetic": config}, "synthesize": {"synthetic": {"path": "data/synthetic"}}})
    )
    env = {**os.environ, "PYTHONPATH": str(ROOT / "stages")}
    for cmd in (["synthesize.py", "synthetic"], ["ingest.py", "synthetic"]):
        result = subprocess.run(
            [sys.executable, str(ROOT / "stages" / cmd[0]), *cmd[1:]], cwd=work, env=env, capture_output=True, text=True
        )
        assert result.returncode == 0, result.stderr
    ds = datasets.load(work / "data" / "processed" / "synthetic")
    assert len(ds.objects) == 6 and ds.predicate_types["heavy"] == "weight"
    assert (work / "reports" / "data" / "synthetic.json").is_file()


def test_profiles_compose(tmp_path):
    config = yaml.safe_load(compose(ROOT, ["dataset=synthetic"], output=tmp_path / "p.yaml").read_text())
    # Selecting a dataset brings its protocol, and nothing of the paper's data.
    assert list(config["dataset"]) == ["synthetic"] and config["dataset"]["synthetic"]["format"] == "raw"
    assert list(config["protocol"]) == ["synthetic"] and config["protocol"]["synthetic"]["dataset"] == "synthetic"
    assert config["sources"] == {} and config["classifier_study"] == {} and list(config["synthesize"]) == ["synthetic"]
    raw = yaml.safe_load(
        compose(ROOT, ["dataset=raw", "dataset.raw.path=/mine"], output=tmp_path / "r.yaml").read_text()
    )
    assert raw["dataset"]["raw"]["path"] == "/mine" and set(raw["dataset"]["raw"]["extractors"]) == set(EXTRACTORS)
