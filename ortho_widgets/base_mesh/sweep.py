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


def bound_to_box(centres: np.ndarray, offsets: np.ndarray, reach: np.ndarray, low: np.ndarray, high: np.ndarray):
    """Ring offsets shortened so that no vertex leaves the box ``low``-``high`` (the world box the two images
    span, :meth:`~ortho_widgets.geometry.cameras.StereoPair.image_box`): each vertex moves toward its centre
    until it lies on the box, so a ring keeps its shape where it stays inside. Where a centre lies past a wall
    (a skeleton curving out past an image's edge between key points inside it), its vertices reach no farther
    out than the centre.

    Parameters
    ----------
    centres : (c, s, 3) float, skeleton samples
    offsets : (c, s, r, 3) float, ring vertices relative to their centre
    reach : (c, s) float, at least each ring's farthest vertex distance (only rings that reach a wall are read)
    low, high : (3,) float

    Returns
    -------
    (c, s, r, 3) float, ``offsets`` scaled by a factor in [0, 1] per vertex (the same array when every ring
    is inside)
    """
    ball = reach[..., None]
    near = ((centres - ball < low) | (centres + ball > high)).any(axis=-1).nonzero()
    if not near[0].size:
        return offsets
    centre, ring = centres[near][:, None], offsets[near]  # (n, 1, 3), (n, r, 3)
    vertices = centre + ring
    wall_high, wall_low = np.maximum(high, centre), np.minimum(low, centre)  # (n, 1, 3): a centre outside is its wall
    # each coordinate past its wall gives the share of the offset that reaches the wall
    past = (vertices > wall_high) | (vertices < wall_low)
    with np.errstate(divide="ignore", invalid="ignore"):
        room = np.where(ring > 0, wall_high - centre, wall_low - centre) / ring
    bounded = offsets.copy()
    bounded[near] = ring * np.where(past, room, 1.0).min(axis=-1, keepdims=True)
    return bounded


def signed_volumes(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(c,) the volumes that c closed meshes of one topology enclose, negative for one inside out.

    ``vertices`` (c, n, 3), ``faces`` (m, 3) shared by all. The divergence theorem with the field (0, 0, z):
    each face adds its mean height times its signed area seen from above (a third of a cross product's work).
    """
    x, y, z = vertices[..., 0], vertices[..., 1], vertices[..., 2]
    i, j, k = faces[:, 0], faces[:, 1], faces[:, 2]
    xa, ya = x.take(i, axis=1), y.take(i, axis=1)
    area = (x.take(j, axis=1) - xa) * (y.take(k, axis=1) - ya) - (x.take(k, axis=1) - xa) * (y.take(j, axis=1) - ya)
    return np.einsum("cm,cm->c", z.take(i, axis=1) + z.take(j, axis=1) + z.take(k, axis=1), area) / 6.0


def outward(mesh):
    """``mesh`` (a closed ``trimesh.Trimesh``), or the same surface with its faces reversed when it is inside out."""
    if signed_volumes(np.asarray(mesh.vertices)[None], np.asarray(mesh.faces))[0] >= 0:
        return mesh
    return type(mesh)(mesh.vertices, np.asarray(mesh.faces)[:, ::-1], process=False, validate=False)
