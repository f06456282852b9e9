"""Edge and background marks: a part's own copy of a view's edges.

The spec (``document-v1.md``, "Parts and annotations"): ``"edge"`` marks are strokes that count as drawn
lines for their part; ``"background"`` marks erase the image's edges under them, within ``width``
pixels, for their part. Both feed the region-based boundary extraction
(:mod:`~ortho_widgets.refinement.regions`): an edge mark can close a gap in an outline or make an
interior line count, a background mark can remove a line or cut it off the outline so that it becomes
a stray line. Pixel ``(x, y)``: x right, y down, pixel centres at half-integers.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..base_mesh.boundaries import EdgeField
from ..recent import Recent

#: (px) thickness an edge mark is drawn with: a line, whose centre the boundary search finds
EDGE_MARK_THICKNESS = 2
#: sub-pixel bits of the rasteriser (OpenCV ``shift``)
_SHIFT = 4


def rasterize_polylines(shape, polylines, thickness: int) -> np.ndarray:
    """(H, W) bool: the pixels covered by open polylines drawn ``thickness`` pixels wide.

    Parameters
    ----------
    shape : (H, W)
    polylines : iterable of (n, 2) float pixel points (x right, y down), n >= 2
    thickness : int >= 1, the drawn width in pixels
    """
    canvas = np.zeros(tuple(int(v) for v in shape), np.uint8)
    scaled = [
        np.round((np.asarray(points, dtype=np.float64) - 0.5) * (1 << _SHIFT)).astype(np.int32) for points in polylines
    ]
    if scaled:
        cv2.polylines(canvas, scaled, False, 1, int(max(thickness, 1)), cv2.LINE_8, _SHIFT)
    return canvas.astype(bool)


@dataclass(frozen=True)
class PartEdges:
    """One part's edges in one view, after its marks.

    Attributes
    ----------
    field : the :class:`EdgeField` of the part's mask: the view's edges minus the background marks,
        plus the edge marks
    marked : (H, W) bool, pixels within one pixel of an edge mark: a ray that stops there stopped on
        a line the user drew, which is never ignored
    """

    field: EdgeField
    marked: np.ndarray


_CACHE = Recent(32)


def _key(field: EdgeField, marks) -> tuple:
    return (id(field.mask),) + tuple(
        (mark.kind, float(mark.width), np.asarray(mark.points, dtype=np.float64).tobytes()) for mark in marks
    )


def part_edges(field: EdgeField, marks) -> PartEdges:
    """A part's edges in a view from the view's field and the part's marks in that view.

    Parameters
    ----------
    field : the view's :class:`EdgeField`
    marks : the part's marks in this view (objects with ``kind``, ``points`` (n, 2) and ``width``)

    Returns
    -------
    :class:`PartEdges`, cached per (view edges, marks) so an unchanged document costs nothing
    """
    marks = list(marks)
    return _CACHE.get(_key(field, marks), lambda: _marked_edges(field, marks), keep=(field.mask,))


def _marked_edges(field: EdgeField, marks: list) -> PartEdges:
    edge_lines = [m.points for m in marks if m.kind == "edge"]
    mask = field.mask.copy()
    for mark in marks:
        if mark.kind == "background":
            mask &= ~rasterize_polylines(field.shape, [mark.points], int(round(2.0 * float(mark.width))) + 1)
        elif mark.kind != "edge":
            raise ValueError(f"mark kind must be 'edge' or 'background', got {mark.kind!r}")
    drawn = rasterize_polylines(field.shape, edge_lines, EDGE_MARK_THICKNESS)
    mask |= drawn
    marked = cv2.dilate(drawn.view(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    mask.flags.writeable = False
    return PartEdges(EdgeField.from_mask(mask), marked)
