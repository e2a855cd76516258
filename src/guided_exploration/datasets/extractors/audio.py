"""Auditory features: the short-time DFT magnitude of a recording (65 frequency bins for
the default 128-point DFT), averaged over ``time_bins`` equal spans of its frames."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from guided_exploration.common.errors import DataError

# Full scale of each integer sample type, so every recording is in [-1, 1].
_FULL_SCALE = {np.dtype("int16"): 32768.0, np.dtype("int32"): 2.0**31, np.dtype("uint8"): 128.0}


def read_wav(path: Path) -> tuple[int, np.ndarray]:
    """Sample rate and mono samples in [-1, 1] (channels averaged)."""
    from scipy.io import wavfile

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", wavfile.WavFileWarning)
        try:
            rate, samples = wavfile.read(path)
        except Exception as exc:  # scipy's parser fails on malformed files in assorted ways
            raise DataError(path, f"not a readable WAV file: {exc}") from None
    for warning in caught:
        if "EOF" in str(warning.message):  # the data chunk is shorter than its header says
            raise DataError(path, f"truncated WAV file: {warning.message}")
    scale = _FULL_SCALE.get(samples.dtype, 1.0)
    offset = 128.0 if samples.dtype == np.uint8 else 0.0  # 8-bit WAV is unsigned
    samples = (samples.astype(np.float64) - offset) / scale
    if samples.ndim == 2:
        samples = samples.mean(axis=1)
    if not np.isfinite(samples).all():
        raise DataError(path, "samples are not all finite numbers")
    return int(rate), samples


def extract(path: Path, n_fft: int = 128, time_bins: int = 10, sample_rate: int | None = None) -> np.ndarray:
    """[time bin, frequency bin] mean DFT magnitude of Hann-windowed frames of ``n_fft``
    samples (half overlap; samples scaled to [-1, 1], so a full-scale sine peaks at
    n_fft / 4), flattened: ``time_bins * (n_fft // 2 + 1)`` values. ``sample_rate``, when
    set, is the rate every recording must have (the bins' frequencies depend on it)."""
    from scipy.signal import get_window, stft

    rate, samples = read_wav(path)
    if sample_rate is not None and rate != sample_rate:
        raise DataError(path, f"sample rate {rate} Hz, expected {sample_rate} Hz (extractors.audio.sample_rate)")
    if len(samples) < n_fft:
        raise DataError(path, f"recording of {len(samples)} samples is shorter than one DFT window ({n_fft})")
    window = get_window("hann", n_fft)
    _, _, spectrum = stft(samples, fs=rate, window=window, nperseg=n_fft)
    magnitude = np.abs(spectrum) * window.sum()  # undo scipy's scaling: the plain |DFT| of each frame
    if magnitude.shape[1] < time_bins:
        raise DataError(
            path,
            f"recording of {len(samples)} samples gives {magnitude.shape[1]} DFT frames, fewer than time_bins = "
            f"{time_bins}",
        )
    spans = np.array_split(magnitude, time_bins, axis=1)
    return np.stack([span.mean(axis=1) for span in spans]).reshape(-1)
