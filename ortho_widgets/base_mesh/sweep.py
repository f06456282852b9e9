"""Sweep cross-section rings into a closed, outward-oriented triangle mesh."""

from __future__ import annotations

from functools import lru_cache

import numpy as np


@lru_cache(maxsize=64)
def tube_faces(samples: int, ring: int) -> np.ndarray:
    """Faces of a closed tube: ``samples`` rings of ``ring`` vertices, then the two cap centres.

    Vertex ``i * ring + k`` is vertex k of ring i; vertex ``samples * ring`` is the first cap's centre,
    ``samples * ring + 1`` the last cap's. Rings run counter-clockwise about the tangent (normal,
    binormal = tangent x normal), so these faces point outward.

    Returns
    -------
    faces : (2 * ring * samples, 3) int64 (read-only: shared between calls)
    """
    i, k = np.meshgrid(np.arange(samples - 1), np.arange(ring), indexing="ij")
    a = i * ring + k
    b = i * ring + (k + 1) % ring
    c = a + ring
    d = b + ring
    side = np.concatenate((np.stack((a, b, c), axis=-1).reshape(-1, 3), np.stack((b, d, c), axis=-1).reshape(-1, 3)))
    k = np.arange(ring)
    first_centre, last_centre = samples * ring, samples * ring + 1
    first = np.column_stack((np.full(ring, first_centre), (k + 1) % ring, k))
    last_ring = (samples - 1) * ring
    last = np.column_stack((np.full(ring, last_centre), last_ring + k, last_ring + (k + 1) % ring))
    faces = np.concatenate((side, first, last)).astype(np.int64)
    faces.setflags(write=False)
    return faces


def tube_vertices(centres: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """Vertices of :func:`tube_faces` order.

    Parameters
    ----------
    centres : (samples, 3) float, skeleton samples (the ends are the cap centres)
    offsets : (samples, ring, 3) float, ring offsets from the centres

    Returns
    -------
    vertices : (samples * ring + 2, 3) float
    """
    samples, ring, _ = offsets.shape
    vertices = np.empty((samples * ring + 2, 3))
    # (the rings summed in place and the cap centres set: a concatenation copies them again)
    np.add(centres[:, None, :], offsets, out=vertices[:-2].reshape(samples, ring, 3))
    vertices[-2], vertices[-1] = centres[0], centres[-1]
    return vertices
