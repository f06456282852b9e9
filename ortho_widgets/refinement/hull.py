"""The outline bound: no part of the mesh reaches past the drawing's outline in either view (beyond the paper).

Each view shows the whole character, so every point of it projects inside the outline drawn there: the
model lies in the intersection of the two views' extruded outlines (the *visual hull*). The sections of
Eq. 5 are ellipses through four poles, and an ellipse can stick out where the drawn shape is not
elliptic: the bottom of a dog's chest, read off the side view where the front legs cover it, bulges
between the legs in the front view. So every ring vertex that projects onto the drawing's outside (the
paper the image border reaches, :attr:`~.regions.RegionMap.classes`) is pulled toward its section's centre
until it lies on the outline it crossed, at the middle of that line (where the boundary search puts the
boundary). A vertex whose centre already lies outside (a skeleton drawn off the drawing, an outline with
a gap) is left alone. The bound reads only the part's own mesh and edges, so it changes nothing of what
other parts read of it.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..geometry.cameras import VIEW_NAMES
from .regions import OUTSIDE, PAPER

#: pixel coordinates are rounded to this many decimals before they are read (see :func:`bound_rings`)
_PIXEL_DECIMALS = 6


def bound_rings(cameras, maps: dict, held: dict, rays: dict, centres: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """Ring offsets shortened so that no vertex projects outside the drawing in either view.

    Parameters
    ----------
    cameras : :class:`~ortho_widgets.geometry.cameras.StereoPair`
    maps : view -> c :class:`~.regions.RegionMap` of the edges each part was searched on (parts sharing
        the view's edges share one object)
    held : view -> (c, s, 2) bool, the sides (+m, -m) of each section the drawing bounds in that view
        (not where an addition stroke or an erosion cap sets the outline: the user's strokes win)
    rays : view -> (c, s, 2) float, the pixel direction of each section's +m side
    centres : (c, s, 3) float, skeleton samples (the sections' centres)
    offsets : (c, s, r, 3) float, ring vertices relative to their centre

    Returns
    -------
    (c, s, r, 3) float, ``offsets`` scaled by a factor in [0, 1] per vertex (the same array when no vertex
    is outside)
    """
    c, s, r = offsets.shape[:3]
    projection, origins = _projection(cameras)
    # every vertex's pixels in both views in one product, as (4, n) rows (numpy is slow over a trailing axis
    # of 4); one non-zero per column of the projection: exact in any batch and layout
    centre_pixels = projection.T @ centres.reshape(-1, 3).T
    centre_pixels += origins[:, None]
    vertex_pixels = (projection.T @ offsets.reshape(-1, 3).T).reshape(4, c * s, r) + centre_pixels[:, :, None]
    vertex_pixels = vertex_pixels.reshape(4, -1)
    # rounded, as the search's rays are: a vertex on a pixel's edge (whole-pixel key points make many) reads
    # the same pixel in any batch, whose sections agree only to round-off
    centre_pixels.round(_PIXEL_DECIMALS, out=centre_pixels)
    vertex_pixels.round(_PIXEL_DECIMALS, out=vertex_pixels)
    high = np.array([w - 2 for view in VIEW_NAMES for w in maps[view][0].classes.shape[::-1]])[:, None]
    cells, centre_cells = _cells(vertex_pixels, high), _cells(centre_pixels, high)
    scale = None
    for v, view in enumerate(VIEW_NAMES):
        x, y = 2 * v, 2 * v + 1
        width = high[x, 0] + 2
        index = cells[y] * width + cells[x]
        centre_index = centre_cells[y] * width + centre_cells[x]
        for regions, members in _groups(maps[view], c):
            rows = None if members is None else _vertex_rows(members, s * r)  # None: every vertex, no gather
            classes = regions.classes.ravel()
            outside = (classes.take(index if rows is None else index.take(rows)) == OUTSIDE).nonzero()[0]
            if not outside.size:
                continue
            flat = outside if rows is None else rows.take(outside)  # vertex indices into (c * s * r)
            sample = flat // r  # into (c * s)
            ox, oy = centre_pixels[x].take(sample), centre_pixels[y].take(sample)
            dx, dy = vertex_pixels[x].take(flat) - ox, vertex_pixels[y].take(flat) - oy
            ray = rays[view].reshape(-1, 2).take(sample, axis=0)
            # the side of its section a vertex faces, and whether the drawing bounds it there
            side = (dx * ray[:, 0] + dy * ray[:, 1] < 0.0).view(np.int8)
            bounded = held[view].reshape(-1).take(2 * sample + side)
            bounded &= classes.take(centre_index.take(sample)) != OUTSIDE
            if not bounded.any():
                continue
            flat, ox, oy, dx, dy = flat[bounded], ox[bounded], oy[bounded], dx[bounded], dy[bounded]
            if scale is None:
                scale = np.ones(c * s * r)
            # (each vertex once per view)
            scale[flat] = np.minimum(scale.take(flat), _inside_fraction(regions, ox, oy, dx, dy))
    return offsets if scale is None else offsets * scale.reshape(c, s, r, 1)


def _cells(pixels: np.ndarray, high: np.ndarray) -> np.ndarray:
    """(4, n) int: the padded-image column and row (:class:`~.regions.RegionMap`) of (4, n) pixels, front x,
    y then side x, y; off the image (past -1 or ``high`` (4, 1), the image's width or height), the padding strip."""
    cells = np.floor(pixels).astype(np.intp)
    np.maximum(cells, -1, out=cells)
    np.minimum(cells, high, out=cells)
    cells += 1
    return cells


@lru_cache(maxsize=16)
def _projection(cameras) -> tuple[np.ndarray, np.ndarray]:
    """(3, 4) world -> (front x, front y, side x, side y) pixels, and (4,) the pixel of the world origin
    in each."""
    matrix = np.zeros((3, 4))
    for v, view in enumerate(VIEW_NAMES):
        camera = cameras[view]
        matrix[:, 2 * v] = camera.horizontal_axis * camera.pixels_per_unit
        matrix[1, 2 * v + 1] = -camera.pixels_per_unit
    origins = np.concatenate([cameras[view].origin for view in VIEW_NAMES])
    for array in (matrix, origins):
        array.flags.writeable = False
    return matrix, origins


def _groups(maps: list, c: int):
    """(map, member indices, or None for all ``c`` parts) for each distinct map object in ``maps``."""
    if all(regions is maps[0] for regions in maps):
        return [(maps[0], None)]
    members: dict[int, list] = {}
    for index, regions in enumerate(maps):
        members.setdefault(id(regions), [regions, []])[1].append(index)
    return [(regions, np.array(indices)) for regions, indices in members.values()]


def _vertex_rows(members: np.ndarray, per_part: int) -> np.ndarray:
    """Flat vertex indices of the parts ``members``, of ``per_part`` vertices each."""
    return (members[:, None] * per_part + np.arange(per_part)).ravel()


def _inside_fraction(regions, ox, oy, dx, dy) -> np.ndarray:
    """(f,) share of each offset (``dx, dy`` (f,) pixels from the centre ``ox, oy``) that stays inside the outline.

    From the centre toward the vertex, in steps of at most one pixel, the first sample outside the
    drawing ends the offset at the middle of the ink run just before it.
    """
    # (ufuncs: the ndarray methods' clip and max wrappers cost more than these small arrays' work)
    steps = np.maximum(np.ceil(np.hypot(dx, dy)), 1.0)  # (f,)
    j = np.arange(int(np.maximum.reduce(steps)) + 1)
    t = np.minimum(j / steps[:, None], 1.0)  # (f, n): the vertex itself, outside, comes last
    classes = regions.classes_at((ox[:, None] + t * dx[:, None], oy[:, None] + t * dy[:, None]))
    first_out = (classes == OUTSIDE).argmax(axis=1)
    # the last paper sample before it (-1 when the centre itself lies on the ink)
    paper_before = np.maximum.reduce(np.where((classes == PAPER) & (j < first_out[:, None]), j, -1), axis=1)
    return np.minimum(0.5 * (paper_before + first_out) / steps, 1.0)
