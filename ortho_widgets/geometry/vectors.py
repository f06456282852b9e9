"""Small vector helpers on (..., 3) arrays, cheaper than their numpy counterparts on short arrays."""

from __future__ import annotations

import numpy as np


def stack_last(components) -> np.ndarray:
    """(..., k) float: the k arrays of ``components``, each shaped like the first (or broadcasting to it),
    side by side along a new last axis (``np.stack(components, axis=-1)`` without its wrapper's cost)."""
    stacked = np.empty(np.shape(components[0]) + (len(components),))
    for k, component in enumerate(components):
        stacked[..., k] = component
    return stacked


def cross(a, b) -> np.ndarray:
    """(..., 3) x (..., 3) -> (..., 3) cross products (broadcasting)."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    ax, ay, az = a[..., 0], a[..., 1], a[..., 2]
    bx, by, bz = b[..., 0], b[..., 1], b[..., 2]
    return stack_last((ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx))


def dot(a, b) -> np.ndarray:
    """(..., d) . (..., d) -> (...) dot products (broadcasting)."""
    return np.add.reduce(np.asarray(a) * np.asarray(b), axis=-1)  # (np.sum's work without its wrapper)


def norm(v, axis: int = -1, keepdims: bool = False) -> np.ndarray:
    """Euclidean lengths along ``axis``: ``np.linalg.norm``'s arithmetic (the root of the summed squares)
    without its wrapper's cost."""
    v = np.asarray(v, dtype=np.float64)
    return np.sqrt(np.add.reduce(v * v, axis=axis, keepdims=keepdims))


def unit(v) -> np.ndarray:
    """(..., d) vectors scaled to unit length (zero vectors stay zero)."""
    v = np.asarray(v, dtype=np.float64)
    length = norm(v, keepdims=True)
    return v / np.where(length > 0, length, 1.0)
