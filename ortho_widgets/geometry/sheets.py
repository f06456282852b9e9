"""Reference sheets: one image holding the front view (left half) and the side view (right half).

This is Dust3D's convention: both views at the same height and scale, so a world height Y is the same
pixel row in both halves (the epipolar constraint of the two orthographic cameras, see ``cameras.py``).
Pixel ``(x, y)``: x right, y down, pixel ``i`` covering ``[i, i + 1)``. Choices: ``docs/method.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .edges import EdgeConfig, edges_for, to_rgb

#: (px) edge pixels this close are one structure when picking the drawing (joins broken pencil strokes)
JOIN_RADIUS = 6
#: a structure at least this fraction of the tallest one's height is part of the drawing
TALL_FRACTION = 0.2
#: ... and so is any structure within this fraction of the tallest one's height of its bounding box
NEAR_FRACTION = 0.05
#: a structure touching a side of a half and running along this fraction of it is a frame or a divider
FRAME_FRACTION = 0.9


@dataclass(frozen=True)
class SheetSplit:
    """The two views of a reference sheet and where their world origin sits.

    Parameters
    ----------
    front, side : (H, W2, 3) uint8 RGB, the left and right halves, full sheet height
    origin_front, origin_side : (x, y) float, the origin's pixel in each view; same y in both
    pixels_per_unit : float, the drawing's height in pixels (the character is about 1 unit tall)
    box_front, box_side : (x0, y0, x1, y1) int or None, the drawing's pixel bounds in each view
        (inclusive), None for a view with nothing drawn
    """

    front: np.ndarray
    side: np.ndarray
    origin_front: tuple[float, float]
    origin_side: tuple[float, float]
    pixels_per_unit: float
    box_front: tuple[int, int, int, int] | None
    box_side: tuple[int, int, int, int] | None


def drawing_box(mask) -> tuple[int, int, int, int] | None:
    """The bounds of the drawing in an edge mask, ignoring captions and stray marks.

    Edge pixels within ``JOIN_RADIUS`` of each other form structures. A structure that touches a side of
    the mask and runs along nearly all of it (``FRAME_FRACTION``) is a frame, a divider or a dark strip at the
    sheet's edge, not a drawing, and is left out. The tallest remaining structure is the drawing, with
    every structure at least ``TALL_FRACTION`` of its height or within ``NEAR_FRACTION`` of its height of
    its bounding box (a separate hat, feet). A line of caption text is short and lies apart, so it is
    left out.

    Parameters
    ----------
    mask : (H, W) bool edge mask

    Returns
    -------
    box : (x0, y0, x1, y1) int, inclusive pixel bounds, or None when the mask is empty
    """
    mask = np.asarray(mask, dtype=bool)
    if mask.ndim != 2:
        raise ValueError(f"mask must have shape (H, W), got {mask.shape}")
    if not mask.any():
        return None
    r = JOIN_RADIUS
    padded = cv2.copyMakeBorder(mask.view(np.uint8), r, r, r, r, cv2.BORDER_CONSTANT, value=0)
    joined = cv2.dilate(padded, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1)))
    _, _, stats, _ = cv2.connectedComponentsWithStats(joined, connectivity=8, ltype=cv2.CV_32S)
    # the disk widens each structure's bounds by exactly r on every side, and the padding by r
    left = stats[1:, cv2.CC_STAT_LEFT]
    top = stats[1:, cv2.CC_STAT_TOP]
    right = left + stats[1:, cv2.CC_STAT_WIDTH] - 1 - 2 * r
    bottom = top + stats[1:, cv2.CC_STAT_HEIGHT] - 1 - 2 * r
    rows, columns = mask.shape
    height, width = bottom - top + 1, right - left + 1
    frame = (((left <= 0) | (right >= columns - 1)) & (height >= FRAME_FRACTION * rows)) | (
        ((top <= 0) | (bottom >= rows - 1)) & (width >= FRAME_FRACTION * columns)
    )
    if frame.all():
        return None
    left, top, right, bottom, height = (v[~frame] for v in (left, top, right, bottom, height))
    main = int(np.argmax(height))
    margin = NEAR_FRACTION * height[main]
    near = (
        (left <= right[main] + margin)
        & (right >= left[main] - margin)
        & (top <= bottom[main] + margin)
        & (bottom >= top[main] - margin)
    )
    keep = (height >= TALL_FRACTION * height[main]) | near
    return (int(left[keep].min()), int(top[keep].min()), int(right[keep].max()), int(bottom[keep].max()))


def split_sheet(image, *, config: EdgeConfig = EdgeConfig()) -> SheetSplit:
    """Split a Dust3D-style reference sheet into its front and side views, with a shared origin.

    The sheet's width ``W`` is cut into two halves of ``W2 = W // 2`` columns (the middle column of an
    odd width is dropped). Each half's drawing is found with :func:`drawing_box` on the sheet's edges
    (:func:`~ortho_widgets.geometry.edges.edges_for`, cached). Then

    * origin row: the ground, the bottom of the lowest drawn row of both halves, shared by both views;
    * origin column: the centre of each drawing's horizontal extent (the half's centre if it is blank);
    * pixels per unit: from the top of the taller drawing to the ground, so the character is 1 unit tall
      (the sheet's height if both halves are blank).

    Parameters
    ----------
    image : (H, W) gray, (H, W, 3) RGB or (H, W, 4) RGBA uint8 sheet, W >= 2
    config : edge extraction parameters

    Returns
    -------
    split : :class:`SheetSplit`; ``front`` and ``side`` are (H, W // 2, 3) uint8 copies
    """
    rgb = to_rgb(image)
    height, width = rgb.shape[:2]
    if width < 2:
        raise ValueError(f"image must be at least 2 pixels wide to hold two views, got shape {rgb.shape}")
    half = width // 2
    edges = edges_for(image, config=config)
    starts = (0, width - half)
    boxes = [drawing_box(edges[:, start : start + half]) for start in starts]
    drawn = [box for box in boxes if box is not None]
    ground = max((box[3] + 1 for box in drawn), default=height)
    top = min((box[1] for box in drawn), default=0)
    columns = [half / 2 if box is None else (box[0] + box[2] + 1) / 2 for box in boxes]
    front, side = (np.ascontiguousarray(rgb[:, start : start + half]) for start in starts)
    return SheetSplit(
        front=front,
        side=side,
        origin_front=(float(columns[0]), float(ground)),
        origin_side=(float(columns[1]), float(ground)),
        pixels_per_unit=float(ground - top),
        box_front=boxes[0],
        box_side=boxes[1],
    )
