"""Matrix products whose floats are the same on every machine.

numpy's ``@`` hands a product of floats to OpenBLAS, which picks its kernel by the CPU it
runs on (Haswell, SkylakeX, Zen, ...): each kernel sums in its own order and fuses its own
multiply-adds, so the last bit of a product can differ from one machine to the next, and a
float table the pipeline writes (the embed stage's poscos, the surrogate's lex weights)
with it: its hash in dvc.lock no longer matches the committed one (docs/embeddings.md). Here
each product is rounded on its own (np.multiply) and the products are summed by numpy's
reduction, whose order depends on the shapes only."""

from __future__ import annotations

import numpy as np

# Products held at once (8 bytes each): 32 MiB.
CHUNK = 1 << 22


def matmul(a, b) -> np.ndarray:
    """``a @ b`` for ``a`` of shape (n, d) or (d,) and ``b`` of shape (d, m), each entry
    the sum of its d rounded products in numpy's pairwise order: the same floats on every
    machine (within the rounding of a BLAS product)."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    vector = a.ndim == 1
    rows = a[None, :] if vector else a
    if rows.ndim != 2 or b.ndim != 2 or rows.shape[1] != b.shape[0]:
        raise ValueError(f"cannot multiply shapes {a.shape} and {b.shape}")
    n, d = rows.shape
    columns = np.ascontiguousarray(b.T)  # (m, d): each entry's products contiguous
    out = np.zeros((n, columns.shape[0]))
    step = max(1, CHUNK // max(1, columns.size))
    for start in range(0, n if d else 0, step):
        block = rows[start : start + step]
        np.add.reduce(block[:, None, :] * columns[None, :, :], axis=-1, out=out[start : start + step])
    return out[0] if vector else out


def dot(a, b) -> float:
    """The dot product of two vectors, as :func:`matmul` sums (``a @ b`` and np.dot go
    through BLAS's ddot)."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if a.ndim != 1 or a.shape != b.shape:
        raise ValueError(f"cannot take the dot product of shapes {a.shape} and {b.shape}")
    return float(np.add.reduce(a * b))


def norm(vector) -> float:
    """The Euclidean norm of a vector, as :func:`dot` sums (np.linalg.norm of a vector
    goes through BLAS's ddot; with ``axis=`` it does not)."""
    return float(np.sqrt(dot(vector, vector)))
