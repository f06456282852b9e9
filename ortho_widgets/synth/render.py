"""Shaded pictures of meshes from any direction (for docs, notebooks and reports; no GPU, no browser)."""

from __future__ import annotations

import numpy as np

from ..geometry.cameras import Camera
from .zbuffer import render_depth

#: one colour per part, cycled (RGB, 0-255); the widgets' 3D preview uses the same palette
PALETTE = np.array(
    [
        [76, 120, 168],
        [245, 133, 24],
        [84, 162, 75],
        [228, 87, 86],
        [114, 183, 178],
        [238, 202, 59],
        [178, 121, 162],
        [255, 157, 166],
        [157, 117, 93],
        [186, 176, 172],
    ],
    dtype=np.float64,
)


def _turn(azimuth: float, elevation: float) -> np.ndarray:
    """(3, 3) rotation taking world coordinates to a camera that orbits by azimuth, then elevation (degrees)."""
    a, e = np.radians(azimuth), np.radians(elevation)
    yaw = np.array([[np.cos(a), 0.0, -np.sin(a)], [0.0, 1.0, 0.0], [np.sin(a), 0.0, np.cos(a)]])
    pitch = np.array([[1.0, 0.0, 0.0], [0.0, np.cos(e), -np.sin(e)], [0.0, np.sin(e), np.cos(e)]])
    return pitch @ yaw


def shaded_view(
    meshes, *, azimuth: float = 35.0, elevation: float = 15.0, size=(400, 400), colors=None, margin: float = 0.06
) -> np.ndarray:
    """A Lambert-shaded orthographic picture of one or more meshes.

    Parameters
    ----------
    meshes : a ``trimesh.Trimesh`` or a list of them (each gets its own colour)
    azimuth, elevation : degrees; (0, 0) is the front view, azimuth 90 the side view
    size : (height, width)
    colors : (k, 3) RGB 0-255 per mesh; default :data:`PALETTE`

    Returns
    -------
    image : (height, width, 3) uint8 RGB, white background
    """
    meshes = meshes if isinstance(meshes, (list, tuple)) else [meshes]
    colors = PALETTE if colors is None else np.asarray(colors, dtype=np.float64)
    turn = _turn(azimuth, elevation)
    vertices = [np.asarray(m.vertices, dtype=np.float64) @ turn.T for m in meshes]
    offsets = np.cumsum([0] + [len(v) for v in vertices[:-1]])
    stacked = np.concatenate(vertices)
    faces = np.concatenate([np.asarray(m.faces) + o for m, o in zip(meshes, offsets, strict=True)])
    owner = np.repeat(np.arange(len(meshes)), [len(m.faces) for m in meshes])
    height, width = int(size[0]), int(size[1])
    low, high = stacked.min(axis=0), stacked.max(axis=0)
    scale = (1.0 - 2.0 * margin) * min(width / max(high[0] - low[0], 1e-12), height / max(high[1] - low[1], 1e-12))
    centre = 0.5 * (low + high)
    camera = Camera("front", (width / 2.0 - centre[0] * scale, height / 2.0 + centre[1] * scale), scale)
    image = render_depth(stacked, faces, camera, (height, width))
    triangles = stacked[faces]
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
    light = np.array([-0.35, 0.55, 0.76])
    light /= np.linalg.norm(light)
    shade = 0.35 + 0.65 * np.abs(normals @ light)  # two-sided: an inward face still reads as surface
    picture = np.full((height * width, 3), 255.0)
    seen = image.face.ravel()
    hit = seen >= 0
    picture[hit] = colors[owner[seen[hit]] % len(colors)] * shade[seen[hit], None]
    return np.clip(picture, 0, 255).astype(np.uint8).reshape(height, width, 3)
