"""Scenes with known shape for the refinement tests: analytic silhouettes and z-buffered figures.

World coordinates as in ``ortho_widgets.geometry.cameras``: X right, Y up, Z toward the front camera; the
front view's horizontal is X, the side view's is -Z. A silhouette is given as a polygon in a view's
plane, ``(h, Y)`` world units, and drawn as the outline of its filled pixels (``shapes.line_drawing``).
"""

from __future__ import annotations

import cv2
import numpy as np
from shapes import ORIGIN, PIXELS_PER_UNIT, SIZE, cameras, line_drawing

from ortho_widgets.document import Document, Mark, Part, Stroke
from ortho_widgets.geometry.raster import iou, mesh_silhouette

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
    return np.array([[-half_width, y0], [half_width, y0], [half_width, y_mid + slope * half_width],
                     [-half_width, y_mid - slope * half_width]])


def bevelled_side(half_depth: float, half_width: float, y0: float, y_mid: float, slope: float, n: int = 400):
    """Outline (h, Y) of the same bevelled elliptic tube seen from the side: its top is the highest point of
    the cut at each depth, ``y_mid + slope * half_width * sqrt(1 - (z / half_depth)^2)``."""
    z = np.linspace(half_depth, -half_depth, n)
    top = y_mid + slope * half_width * np.sqrt(np.clip(1.0 - (z / half_depth) ** 2, 0.0, None))
    return np.concatenate((np.column_stack((z, top)), [[-half_depth, y0], [half_depth, y0]]))


def document(masks: dict, parts) -> Document:
    """A document whose two drawings are the outlines of ``masks`` (view -> (H, W) bool), with ``parts``."""
    doc = Document.from_images(line_drawing(masks["front"]), line_drawing(masks["side"]), origin=ORIGIN,
                               pixels_per_unit=PIXELS_PER_UNIT)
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


__all__ = [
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
