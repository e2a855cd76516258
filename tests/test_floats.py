"""Float tables and figures the same on every machine: common.floats.matmul, the poscos
and lex products built on it, and the MDS figure (its coordinates rounded) do not depend
on the BLAS kernel OpenBLAS picks for the CPU."""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys

import numpy as np
import pytest

from guided_exploration.common import floats

# Run in a fresh interpreter (OpenBLAS and numpy read their environment when loaded): the
# sha256 of poscos over random 300-d vectors, of a behavior description's vector (the mean
# of its words' unit vectors), of a lex-shaped product (a few neighbours'
# poscos times their context weights), and of Figure 1a's MDS of them and its PNG.
SCRIPT = """
import hashlib, json, sys
import numpy as np
from gensim.models import KeyedVectors
from guided_exploration.common.floats import matmul
from guided_exploration.embedding import projection
from guided_exploration.embedding.similarity import poscos_matrix
from guided_exploration.embedding.vectors import description_vector

rng = np.random.default_rng(7)
words = [f"w{chr(97 + i % 26)}{chr(97 + i // 26)}" for i in range(60)]  # letters only: a description's words
kv = KeyedVectors(300)
kv.add_vectors(words, rng.normal(size=(60, 300)).astype(np.float32))
neighbours, known = rng.uniform(0.5, 1.0, size=5), rng.dirichlet(np.ones(90), size=5)
digest = lambda a: hashlib.sha256(np.ascontiguousarray(a).tobytes()).hexdigest()
poscos = poscos_matrix(kv, words)
coords = projection.mds(1.0 - poscos, seed=0)
projection.plot(coords, sys.argv[1], "random words: MDS of 1 - poscos")
print(json.dumps({
    "poscos": digest(poscos.to_numpy()),
    "description": digest(description_vector(kv, "the wba of wca, wda and wea")),
    "mds": digest(coords.to_numpy()),
    "png": hashlib.sha256(open(sys.argv[1], "rb").read()).hexdigest(),
    "lex": digest(matmul(neighbours, known)),
}))
"""


def _digests(env: dict, png) -> dict:
    out = subprocess.run(
        [sys.executable, "-c", SCRIPT, str(png)],
        env={**os.environ, "MPLBACKEND": "Agg", **env},
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(out.stdout)


def test_matmul_is_the_product_within_rounding():
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=(7, 300)), rng.normal(size=(300, 11))
    np.testing.assert_allclose(floats.matmul(a, b), a @ b, rtol=1e-12, atol=1e-12)
    v = rng.uniform(size=4)
    np.testing.assert_allclose(floats.matmul(v, b[:4]), v @ b[:4], rtol=1e-12, atol=1e-12)
    assert floats.matmul(v, b[:4]).shape == (11,)
    assert np.array_equal(floats.matmul(np.zeros((3, 0)), np.zeros((0, 2))), np.zeros((3, 2)))
    with pytest.raises(ValueError, match=r"cannot multiply shapes \(7, 300\) and \(299, 11\)"):
        floats.matmul(a, b[:299])


def test_dot_and_norm_are_the_vectors_within_rounding():
    rng = np.random.default_rng(2)
    a, b = rng.normal(size=300), rng.normal(size=300)
    assert floats.dot(a, b) == pytest.approx(float(a @ b), rel=1e-12, abs=1e-12)
    assert floats.norm(a) == pytest.approx(float(np.linalg.norm(a)), rel=1e-12)
    assert floats.norm([3.0, 4.0]) == 5.0 and floats.dot([], []) == 0.0
    with pytest.raises(ValueError, match=r"cannot take the dot product of shapes \(300,\) and \(299,\)"):
        floats.dot(a, b[:299])


def test_matmul_is_the_same_floats_whatever_the_chunk(monkeypatch):
    rng = np.random.default_rng(1)
    a, b = rng.normal(size=(50, 300)), rng.normal(size=(300, 40))
    whole = floats.matmul(a, b)
    monkeypatch.setattr(floats, "CHUNK", 300 * 40 * 3)  # three rows at a time, the last block short
    assert np.array_equal(floats.matmul(a, b), whole)
    monkeypatch.setattr(floats, "CHUNK", 1)  # below one row: a row at a time
    assert np.array_equal(floats.matmul(a, b), whole)


def _openblas() -> bool:
    from threadpoolctl import threadpool_info

    return any(info.get("internal_api") == "openblas" for info in threadpool_info())


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="the kernels named are x86-64's")
def test_poscos_lex_and_the_mds_figure_are_the_same_under_every_blas_kernel(tmp_path):
    """PRESCOTT (SSE3) runs on every x86-64 CPU and sums in another order than the
    kernels of newer CPUs: with `@` this machine's poscos and the generic kernel's differ
    in their last bits (dvc.lock's hash of the embed stage's table with them), and so do
    unrounded MDS coordinates and the figure's title pixels. numpy's own SIMD paths are
    switched off too (NPY_DISABLE_CPU_FEATURES)."""
    if not _openblas():
        pytest.skip("numpy's BLAS is not OpenBLAS")
    from numpy._core._multiarray_umath import __cpu_features__

    simd = [f for f in ("AVX512F", "AVX512_SKX", "AVX2", "FMA3") if __cpu_features__.get(f)]
    here = _digests({}, tmp_path / "here.png")  # this environment's kernel
    generic = _digests({"OPENBLAS_CORETYPE": "PRESCOTT"}, tmp_path / "generic.png")
    plain = _digests({"NPY_DISABLE_CPU_FEATURES": ",".join(simd)}, tmp_path / "plain.png") if simd else here
    for key in ("poscos", "description", "lex", "mds", "png"):
        assert generic[key] == here[key] == plain[key], key
