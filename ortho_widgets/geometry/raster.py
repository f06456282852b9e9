"""Rasterise meshes into a view: silhouette masks and outlines, for drawings, metrics and tests."""

from __future__ import annotations

import cv2
import numpy as np

from .cameras import Camera


def silhouette_mask(vertices, faces, camera: Camera, shape) -> np.ndarray:
    """Pixels covered by a triangle mesh seen by ``camera``: those whose centre is in a projected triangle.

    Centre sampling (:func:`triangle_fragments`) is unbiased: a shape's mask has its area to within the
    pixels along its boundary, which matters for the IoU of thin parts.

    Parameters
    ----------
    vertices : (n, 3) float, world coordinates
    faces : (m, 3) int
    camera : the view
    shape : (height, width) of the image

    Returns
    -------
    mask : (height, width) bool
    """
    vertices = np.asarray(vertices, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    if faces.ndim != 2 or faces.shape[1] != 3:
        raise ValueError(f"faces must have shape (m, 3), got {faces.shape}")
    height, width = int(shape[0]), int(shape[1])
    mask = np.zeros(height * width, bool)
    for _, pixel, _ in triangle_fragments(camera.project(vertices), faces, (height, width)):
        mask[pixel] = True
    return mask.reshape(height, width)


def mesh_silhouette(mesh, camera: Camera, shape) -> np.ndarray:
    """:func:`silhouette_mask` of a ``trimesh.Trimesh``."""
    return silhouette_mask(mesh.vertices, mesh.faces, camera, shape)


def outline(mask: np.ndarray, thickness: int = 1) -> np.ndarray:
    """(H, W) bool mask -> (H, W) bool: the pixels on the mask's boundary, ``thickness`` pixels wide."""
    m = np.asarray(mask, dtype=np.uint8)
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * thickness + 1, 2 * thickness + 1))
    return cv2.morphologyEx(m, cv2.MORPH_GRADIENT, kernel).astype(bool)


def iou(a: np.ndarray, b: np.ndarray) -> float:
    """Intersection over union of two (H, W) bool masks (1.0 when both are empty)."""
    a = np.asarray(a, bool)
    b = np.asarray(b, bool)
    union = np.count_nonzero(a | b)
    return 1.0 if union == 0 else np.count_nonzero(a & b) / union


def triangle_fragments(points, triangles, shape, *, budget: int = 1 << 22):
    """The pixel centres that each 2D triangle covers, in chunks of about ``budget`` candidates.

    Vectorised scan conversion: every pixel of a triangle's bounding box is tested against its three edge
    functions at once. A pixel centre on an edge shared by two triangles belongs to exactly one of them
    (a top-left style tie rule, evaluated on edges in a canonical vertex order so that both triangles compute
    bit-identical values), so a watertight tiling covers every centre exactly once.

    Parameters
    ----------
    points : (n, 2) float, pixel coordinates: x right, y down; pixel ``(row, col)`` has its centre at
        ``(col + 0.5, row + 0.5)``
    triangles : (m, 3) int, indices into ``points``
    shape : (height, width) of the image
    budget : int, the number of (triangle, pixel) candidates tested per chunk (bounds memory)

    Yields
    ------
    face : (k,) int, the triangle index
    pixel : (k,) int, the flat pixel index ``row * width + col``
    barycentric : (k, 3) float, the pixel centre's barycentric coordinates in that triangle
    """
    points = np.asarray(points, dtype=np.float64)
    triangles = np.asarray(triangles, dtype=np.int64)
    if points.ndim != 2 or points.shape[1] != 2:
        raise ValueError(f"points must have shape (n, 2), got {points.shape}")
    if triangles.ndim != 2 or triangles.shape[1] != 3:
        raise ValueError(f"triangles must have shape (m, 3), got {triangles.shape}")
    height, width = int(shape[0]), int(shape[1])
    tri = points[triangles]  # (m, 3, 2)
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    area2 = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]  # twice the signed area
    valid = np.isfinite(area2) & (area2 != 0)
    lo_xy = tri.min(axis=1)
    hi_xy = tri.max(axis=1)
    col0 = np.clip(np.ceil(lo_xy[:, 0] - 0.5), 0, width)
    col1 = np.clip(np.floor(hi_xy[:, 0] - 0.5), -1, width - 1)
    row0 = np.clip(np.ceil(lo_xy[:, 1] - 0.5), 0, height)
    row1 = np.clip(np.floor(hi_xy[:, 1] - 0.5), -1, height - 1)
    cols = np.where(valid, np.maximum(col1 - col0 + 1, 0), 0).astype(np.int64)
    rows = np.where(valid, np.maximum(row1 - row0 + 1, 0), 0).astype(np.int64)
    col0 = np.nan_to_num(col0).astype(np.int64)
    row0 = np.nan_to_num(row0).astype(np.int64)
    count = cols * rows

    # edge k runs between the two vertices other than k. Its edge function is evaluated from the edge's
    # lexicographically smaller end, so two triangles sharing the edge get bit-identical values (up to sign).
    start = tri[:, [1, 2, 0]]
    end = tri[:, [2, 0, 1]]
    swap = (end[..., 0] < start[..., 0]) | ((end[..., 0] == start[..., 0]) & (end[..., 1] < start[..., 1]))
    base = np.where(swap[..., None], end, start)  # (m, 3, 2)
    direction = np.where(swap[..., None], start, end) - base
    sign = np.where(swap, -1.0, 1.0) * np.sign(area2)[:, None]  # makes the edge function >= 0 inside
    # edge function e = sign * (dx * (py - by) - dy * (px - bx)) = ex * px + ey * py + e0
    ex = -sign * direction[..., 1]
    ey = sign * direction[..., 0]
    e0 = sign * (direction[..., 1] * base[..., 0] - direction[..., 0] * base[..., 1])
    keep_on_edge = (ey < 0) | ((ey == 0) & (ex > 0))
    inverse_area = np.divide(1.0, np.abs(area2), out=np.zeros_like(area2), where=valid)
    coefficients = [(ex[:, k].copy(), ey[:, k].copy(), e0[:, k].copy(), keep_on_edge[:, k].copy()) for k in range(3)]

    candidates = np.flatnonzero(count)
    cumulative = np.cumsum(count[candidates])
    chunk_of = (cumulative - 1) // max(int(budget), 1)
    for chunk in np.split(candidates, np.flatnonzero(np.diff(chunk_of)) + 1):
        if len(chunk) == 0:
            continue
        n = count[chunk]
        face = np.repeat(chunk, n)
        local = np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
        width_f = cols[face]
        col = col0[face] + local % width_f
        row = row0[face] + local // width_f
        px = col + 0.5
        py = row + 0.5
        inside = np.ones(len(face), bool)
        for cx, cy, c0, on_edge in coefficients:
            e = cx[face] * px + cy[face] * py + c0[face]
            inside &= (e > 0) | ((e == 0) & on_edge[face])
        face, col, row = face[inside], col[inside], row[inside]
        px, py = col + 0.5, row + 0.5
        weights = np.column_stack([cx[face] * px + cy[face] * py + c0[face] for cx, cy, c0, _ in coefficients])
        yield face, row * width + col, weights * inverse_area[face, None]
