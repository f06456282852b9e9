"""Scenes with known shape for the refinement tests: analytic silhouettes and z-buffered figures.

World coordinates as in ``ortho_widgets.geometry.cameras``: X right, Y up, Z toward the front camera; the
front view's horizontal is X, the side view's is -Z. A silhouette is given as a polygon in a view's
plane, ``(h, Y)`` world units, and drawn as the outline of its filled pixels (``shapes.line_drawing``).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import trimesh
from shapes import ORIGIN, PIXELS_PER_UNIT, SIZE, cameras, elliptic_tube, line_drawing

from ortho_widgets.document import Document, Mark, Part, Stroke
from ortho_widgets.geometry.raster import iou, mesh_silhouette
from ortho_widgets.synth import draw_views

VIEWS = ("front", "side")


def polygon_mask(polygon, camera, size=SIZE) -> np.ndarray:
    """(H, W) bool: the pixels whose centre lies inside a polygon given in the view's plane (h, Y)."""
    pixels = camera.plane_to_pixels(np.asarray(polygon, dtype=np.float64)) - 0.5  # OpenCV: centres at integers
    mask = np.zeros(size, np.uint8)
    cv2.fillPoly(mask, [np.round(pixels * 16).astype(np.int32)], 1, cv2.LINE_8, 4)
    return mask.astype(bool)


def capped_tube(half_width: float, y0: float, y1: float, dome: float, n: int = 400) -> np.ndarray:
    """(m, 2) outline (h, Y) of a tube ``|h| <= half_width`` from ``y0`` up to ``y1`` capped by a half ellipse
    ``dome`` high (0: a flat end)."""
    angle = np.linspace(0.0, np.pi, n)
    top = np.column_stack((half_width * np.cos(angle), y1 + dome * np.sin(angle)))
    return np.concatenate((top, [[-half_width, y0], [half_width, y0]]))


def dome_outline(half_width: float, y1: float, dome: float, n: int = 24, *, below: float = 0.0) -> np.ndarray:
    """(n, 2) points (h, Y) of the dome's outline from the left rim over the top to the right rim,
    starting ``below`` under the rim on both sides (what a user draws as an erosion stroke)."""
    angle = np.linspace(np.pi, 0.0, n)
    points = np.column_stack((half_width * np.cos(angle), y1 + dome * np.sin(angle)))
    if below:
        points = np.concatenate(([[-half_width, y1 - below]], points, [[half_width, y1 - below]]))
    return points


def bevelled_front(half_width: float, y0: float, y_mid: float, slope: float) -> np.ndarray:
    """Outline (h, Y) of a tube cut at the top by the plane ``Y = y_mid + slope * X``, seen from the front."""
    return np.array(
        [
            [-half_width, y0],
            [half_width, y0],
            [half_width, y_mid + slope * half_width],
            [-half_width, y_mid - slope * half_width],
        ]
    )


def bevelled_side(half_depth: float, half_width: float, y0: float, y_mid: float, slope: float, n: int = 400):
    """Outline (h, Y) of the same bevelled elliptic tube seen from the side: its top is the highest point of
    the cut at each depth, ``y_mid + slope * half_width * sqrt(1 - (z / half_depth)^2)``."""
    z = np.linspace(half_depth, -half_depth, n)
    top = y_mid + slope * half_width * np.sqrt(np.clip(1.0 - (z / half_depth) ** 2, 0.0, None))
    return np.concatenate((np.column_stack((z, top)), [[-half_depth, y0], [half_depth, y0]]))


def document(masks: dict, parts) -> Document:
    """A document whose two drawings are the outlines of ``masks`` (view -> (H, W) bool), with ``parts``."""
    doc = Document.from_images(
        line_drawing(masks["front"]), line_drawing(masks["side"]), origin=ORIGIN, pixels_per_unit=PIXELS_PER_UNIT
    )
    doc.parts.extend(parts)
    return doc


def part(name: str, key_points, *, additions=(), erosions=(), marks=()) -> Part:
    """A part from world key points; strokes are (view, (n, 2) world points in that view's plane (h, Y))."""
    pair = cameras()
    key_points = np.asarray(key_points, dtype=np.float64)
    return Part(
        name,
        {view: pair[view].project(key_points) for view in VIEWS},
        additions=[Stroke(view, pair[view].plane_to_pixels(points)) for view, points in additions],
        erosions=[Stroke(view, pair[view].plane_to_pixels(points)) for view, points in erosions],
        marks=[Mark(view, pair[view].plane_to_pixels(points), kind, width) for view, points, kind, width in marks],
    )


def band_iou(mesh, truth: np.ndarray, view: str, y_low: float, y_high: float) -> float:
    """IoU of the mesh's silhouette and the truth in the pixel rows between world heights ``y_low`` and ``y_high``."""
    camera = cameras()[view]
    mask = mesh_silhouette(mesh, camera, SIZE)
    rows = np.arange(SIZE[0]) + 0.5
    y = (camera.origin[1] - rows) / camera.pixels_per_unit
    band = ((y >= y_low) & (y <= y_high))[:, None]
    return iou(mask & band, truth & band)


def face_problems(mesh, inside) -> tuple[int, int]:
    """(degenerate, inward) face counts of a closed mesh: zero-area faces, and faces whose normal points
    toward the ``inside`` point (3,) (a flipped or folded face on a star-shaped end)."""
    tri = mesh.vertices[mesh.faces]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    area = 0.5 * np.linalg.norm(normal, axis=1)
    inward = np.einsum("ij,ij->i", normal, tri.mean(axis=1) - np.asarray(inside)) <= 0
    return int(np.count_nonzero(area < 1e-12)), int(np.count_nonzero(inward))


@dataclass
class Figure:
    """A z-buffered drawing of several known tubes (an occluding contour is drawn where one passes over
    another) and a document with one part per tube, its alignment strokes on the tube's axis."""

    doc: Document
    cameras: object
    truth: dict


def figure(tubes: dict, size=SIZE) -> Figure:
    """``tubes``: name -> ((n, 3) axis points, half width in X-Y, half depth in Z) or (axis, mesh), drawn
    with :func:`ortho_widgets.synth.draw_views`; each part's alignment key points are 3 of its axis points."""
    meshes = {name: spec[1] if len(spec) == 2 else elliptic_tube(*spec) for name, spec in tubes.items()}
    drawings = draw_views(trimesh.util.concatenate(list(meshes.values())), size=size, pixels_per_unit=PIXELS_PER_UNIT)
    doc = Document.from_images(
        drawings.front, drawings.side, origin=drawings.origin, pixels_per_unit=drawings.pixels_per_unit
    )
    for name, spec in tubes.items():
        axis = np.asarray(spec[0], dtype=np.float64)
        keys = axis[[0, len(axis) // 2, -1]]
        doc.parts.append(Part(name, {view: drawings.cameras[view].project(keys) for view in VIEWS}))
    return Figure(doc, drawings.cameras, meshes)


def section_tube(y, half_width, depth_front, depth_back, ring: int = 256) -> trimesh.Trimesh:
    """A vertical tube along Y with flat ends whose sections are two half ellipses: half width
    ``half_width`` in X, ``depth_front`` toward +Z and ``depth_back`` toward -Z (arrays over ``y``)."""
    y = np.asarray(y, dtype=np.float64)
    n = len(y)
    angle = np.linspace(0.0, 2.0 * np.pi, ring, endpoint=False)
    depth = np.where(np.sin(angle)[None, :] >= 0, np.asarray(depth_front)[:, None], np.asarray(depth_back)[:, None])
    rings = np.stack(
        (
            np.broadcast_to(half_width * np.cos(angle), (n, ring)),
            np.repeat(y[:, None], ring, 1),
            depth * np.sin(angle)[None, :],
        ),
        axis=-1,
    )
    vertices = np.concatenate((rings.reshape(-1, 3), [[0.0, y[0], 0.0], [0.0, y[-1], 0.0]]))
    i, k = np.meshgrid(np.arange(n - 1), np.arange(ring), indexing="ij")
    a, b = (i * ring + k).ravel(), (i * ring + (k + 1) % ring).ravel()
    k = np.arange(ring)
    last = (n - 1) * ring
    faces = np.concatenate(
        (
            np.column_stack((a, b, a + ring)),
            np.column_stack((b, b + ring, a + ring)),
            np.column_stack((np.full(ring, n * ring), (k + 1) % ring, k)),
            np.column_stack((np.full(ring, n * ring + 1), last + k, last + (k + 1) % ring)),
        )
    )
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    if mesh.volume < 0:
        mesh.invert()
    return mesh


def vertical_axis(y0: float, y1: float, x: float = 0.0, z: float = 0.0, n: int = 80) -> np.ndarray:
    """(n, 3) points of a vertical axis from height ``y0`` to ``y1``."""
    y = np.linspace(y0, y1, n)
    return np.column_stack((np.full(n, x), y, np.full(n, z)))


def stroke(view: str, points, pair=None) -> Stroke:
    """A stroke in ``view`` from (n, 2) world points of that view's plane (h, Y)."""
    pair = cameras() if pair is None else pair
    return Stroke(view, pair[view].plane_to_pixels(np.asarray(points, dtype=np.float64)))


__all__ = [
    "Figure",
    "figure",
    "section_tube",
    "stroke",
    "vertical_axis",
    "ORIGIN",
    "PIXELS_PER_UNIT",
    "SIZE",
    "band_iou",
    "bevelled_front",
    "bevelled_side",
    "cameras",
    "capped_tube",
    "document",
    "dome_outline",
    "face_problems",
    "part",
    "polygon_mask",
]
