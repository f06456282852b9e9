"""Boundary search along the skeleton's perpendicular (the paper's Eq. 3), vectorised over rays.

For a skeleton sample s(t) and the perpendicular of the projected skeleton, Eq. 3 asks for the nearest
edge pixel e on that line on each side: ``b(t) = argmin ||b(t) + s(t) - e|| + ||b(t)||``. We march every
ray at once over the drawing's edge mask, stepping by the distance transform (sphere tracing: a step
never jumps over an edge pixel), then take the centre of the ink line the ray crosses.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import cv2
import numpy as np


@dataclass(frozen=True)
class EdgeField:
    """An edge mask and its distance transform, ready for ray marching.

    Attributes
    ----------
    mask : (H, W) bool, True on drawn lines
    distance : (H, W) float32, chessboard distance to the nearest line pixel: never more than the
        Euclidean one, so a step of that length cannot jump over a line
    """

    mask: np.ndarray
    distance: np.ndarray

    @classmethod
    def from_mask(cls, mask) -> EdgeField:
        mask = np.ascontiguousarray(mask, dtype=bool)
        if mask.ndim != 2:
            raise ValueError(f"an edge mask must be (H, W), got shape {mask.shape}")
        free = np.where(mask, 0, 255).astype(np.uint8)
        distance = cv2.distanceTransform(free, cv2.DIST_C, 3)
        # an image with no line at all: OpenCV reports FLT_MAX; any ray leaves the image sooner
        np.minimum(distance, float(sum(mask.shape)), out=distance)
        return cls(mask, distance)

    @property
    def shape(self) -> tuple[int, int]:
        return self.mask.shape


#: a ray stops marching once it is this close (pixels) to a line pixel
_NEAR = 1.5
#: the smallest sphere-tracing step (pixels)
_MIN_STEP = 0.75
#: the widest ink line whose centre is taken (pixels); a wider dark run is a filled area, its start is taken
_MAX_LINE = 12.0
#: points probed one pixel apart in each pass of the march
_LOOKAHEAD = 8
#: fine-search spacing (pixels)
_FINE = 0.5


def _lookup(image: np.ndarray, points: np.ndarray):
    """Values of ``image`` at the pixels under (..., 2) points, and whether each point is inside."""
    h, w = image.shape
    col = np.floor(points[..., 0]).astype(np.intp)
    row = np.floor(points[..., 1]).astype(np.intp)
    inside = (col >= 0) & (col < w) & (row >= 0) & (row < h)
    flat = np.where(inside, row * w + col, 0)
    return image.ravel()[flat], inside


def march_to_edges(field: EdgeField, origins, directions, reach, start=0.0) -> np.ndarray:
    """Distance along each ray to the centre of the first line it crosses (Eq. 3).

    Parameters
    ----------
    field : the view's edges
    origins : (r, 2) float, pixel positions the rays start from (skeleton samples)
    directions : (r, 2) float, unit pixel directions
    reach : float or (r,) float, the farthest distance searched (pixels)
    start : float or (r,) float, distance along the ray where the search starts

    Returns
    -------
    distance : (r,) float, pixels from the origin to the line's centre; NaN where no line lies within
        reach or where the ray leaves the image first. A ray that starts on ink reaches the end of that
        ink if it is wider than a line (a filled area); on a thin line (a flat end seen edge-on, a crossing
        line) it gives NaN: such a skeleton sample says nothing about the part's width there
    """
    origins = np.asarray(origins, dtype=np.float64)
    directions = np.asarray(directions, dtype=np.float64)
    n = len(origins)
    reach = np.broadcast_to(np.asarray(reach, dtype=np.float64), (n,))
    travelled = np.array(np.broadcast_to(np.asarray(start, dtype=np.float64), (n,)))
    near = np.full(n, np.nan)
    on_line, _ = _lookup(field.mask, origins + travelled[:, None] * directions)
    active = np.flatnonzero(~on_line & (travelled <= reach))
    # compacted copies of the unfinished rays, so each pass touches only them
    o, d, r, along = origins[active], directions[active], reach[active], travelled[active]
    ahead = np.arange(_LOOKAHEAD, dtype=np.float64)
    while active.size:
        # each pass probes a few points one pixel apart (a ray grazing a line still moves fast),
        # then jumps by the clearance at the last one (sphere tracing: never over a line)
        positions = along[:, None] + ahead[None, :]
        clearance, inside = _lookup(field.distance, o[:, None] + positions[..., None] * d[:, None])
        near_line = inside & (clearance <= _NEAR) & (positions <= r[:, None])
        stop = near_line | ~inside | (positions > r[:, None])
        stopped = stop.any(axis=1)
        first = np.argmax(stop, axis=1)
        rows = np.arange(len(active))
        arrived = stopped & near_line[rows, first]
        near[active[arrived]] = positions[rows[arrived], first[arrived]]
        along = positions[:, -1] + np.maximum(clearance[:, -1] - (_NEAR - 0.5), _MIN_STEP)
        keep = ~stopped
        active, o, d, r, along = active[keep], o[keep], d[keep], r[keep], along[keep]
    result = _line_centres(field, origins, directions, near)
    inked = np.flatnonzero(on_line & (travelled <= reach))
    if inked.size:
        result[inked] = _filled_runs(field, origins[inked], directions[inked], travelled[inked], reach[inked])
    return result


def _filled_runs(field: EdgeField, origins, directions, start, reach) -> np.ndarray:
    """For rays that start on ink: the end of the ink if it is a filled area, else NaN.

    A skeleton sample inside a filled (scribbled, inked) area reaches the area's outline. One on a thin
    line (a flat end seen edge-on, a crossing line) learns nothing there and is interpolated: the ink
    across the ray, on either side, is then no wider than a line.
    """
    start = np.asarray(start, dtype=np.float64)
    across = np.column_stack((-directions[:, 1], directions[:, 0]))
    offsets = _FINE * np.arange(1, int(_MAX_LINE / _FINE) + 1)
    filled = np.ones(len(origins), bool)
    for sign in (1.0, -1.0):
        points = (
            origins[:, None]
            + start[:, None, None] * directions[:, None]
            + sign * offsets[None, :, None] * across[:, None]
        )
        inked, inside = _lookup(field.mask, points)
        filled &= (inked & inside).all(axis=1)
    run_end = start.copy()
    steps = _FINE * np.arange(1, 129)
    active = np.flatnonzero(filled)
    while active.size:  # 64 pixels of every unfinished ray per pass
        along = run_end[active, None] + steps[None, :]
        inked, inside = _lookup(field.mask, origins[active, None] + along[..., None] * directions[active, None])
        left = ~(inked & inside & (along <= reach[active, None]))
        ended = left.any(axis=1)
        run_end[active] = np.where(ended, along[np.arange(len(active)), np.argmax(left, axis=1)], along[:, -1])
        active = active[~ended]
    return np.where(filled, run_end, np.nan)


def _line_centres(field: EdgeField, origins, directions, near) -> np.ndarray:
    """Refine rays that arrived near a line to the centre of that line's run of mask pixels."""
    found = np.flatnonzero(~np.isnan(near))
    result = np.full(len(origins), np.nan)
    if not found.size:
        return result
    offsets = np.arange(-_NEAR - 1.0, _MAX_LINE + _NEAR, _FINE)
    along = np.maximum(near[found, None] + offsets[None, :], 0.0)  # (f, k)
    points = origins[found, None, :] + along[..., None] * directions[found, None, :]
    on_line, inside = _lookup(field.mask, points)
    on_line &= inside
    hit = on_line.any(axis=1)
    first = np.argmax(on_line, axis=1)
    # the run ends at the first False after ``first``
    after = np.arange(on_line.shape[1])[None, :] > first[:, None]
    off_after = after & ~on_line
    has_end = off_after.any(axis=1)
    last = np.where(has_end, np.argmax(off_after, axis=1) - 1, first)
    rows = np.arange(len(found))
    start_d, end_d = along[rows, first], along[rows, last]
    centre = np.where(has_end, 0.5 * (start_d + end_d), start_d)
    result[found[hit]] = centre[hit]
    return result


def pixel_values(image: np.ndarray, points) -> tuple[np.ndarray, np.ndarray]:
    """Values of an (H, W) ``image`` at the pixels under (..., 2) pixel points, and whether each is inside.

    Points outside the image read ``image[0, 0]``; use the returned ``inside`` to mask them.
    """
    return _lookup(image, np.asarray(points, dtype=np.float64))


def line_exits(field: EdgeField, origins, directions, along) -> np.ndarray:
    """Where rays that stand on a line leave its ink: the distance past which a march may resume.

    Parameters
    ----------
    field : the view's edges
    origins, directions : (r, 2) float, pixel rays (unit directions)
    along : (r,) float, distances along the rays of points on (or just before) a line, e.g. the line
        centres :func:`march_to_edges` returns

    Returns
    -------
    exits : (r,) float, the first distance beyond ``along`` off the ink (at most ``_MAX_LINE`` plus a
        pixel beyond it, for ink wider than a line)
    """
    origins = np.asarray(origins, dtype=np.float64)
    directions = np.asarray(directions, dtype=np.float64)
    offsets = np.arange(0.0, _MAX_LINE + 1.0 + _FINE, _FINE)
    distance = np.asarray(along, dtype=np.float64)[:, None] + offsets[None, :]
    inked, inside = _lookup(field.mask, origins[:, None] + distance[..., None] * directions[:, None])
    off = ~(inked & inside)
    first = np.where(off.any(axis=1), np.argmax(off, axis=1), len(offsets) - 1)
    return distance[np.arange(len(distance)), first]


def ray_polyline_hits(origins, directions, polyline) -> np.ndarray:
    """Distance along each ray to its nearest crossing with a polyline, NaN where it misses.

    Parameters
    ----------
    origins, directions : (r, 2) float, pixel rays (unit directions)
    polyline : (m, 2) float, m >= 2 pixel points

    Returns
    -------
    distance : (r,) float, >= 0
    """
    polyline = np.asarray(polyline, dtype=np.float64)
    a = polyline[:-1][None, :, :]  # (1, m-1, 2)
    e = (polyline[1:] - polyline[:-1])[None, :, :]
    o = np.asarray(origins, dtype=np.float64)[:, None, :]
    d = np.asarray(directions, dtype=np.float64)[:, None, :]
    denom = d[..., 0] * e[..., 1] - d[..., 1] * e[..., 0]  # cross(d, e)
    diff = a - o
    with np.errstate(divide="ignore", invalid="ignore"):
        t_ray = (diff[..., 0] * e[..., 1] - diff[..., 1] * e[..., 0]) / denom
        t_seg = (diff[..., 0] * d[..., 1] - diff[..., 1] * d[..., 0]) / denom
    valid = (np.abs(denom) > 1e-12) & (t_seg >= 0) & (t_seg <= 1) & (t_ray >= 0)
    t_ray = np.where(valid, t_ray, np.inf)
    best = t_ray.min(axis=1)
    return np.where(np.isfinite(best), best, np.nan)


class Source(IntEnum):
    """Where a boundary sample came from (per part, view, sample and side)."""

    EDGE = 0  #: the drawing's edges (Eq. 3)
    ADDITION = 1  #: an addition stroke
    OCCLUDED = 2  #: hidden behind a nearer part: interpolated from the visible samples around it
    INTERPOLATED = 3  #: no edge within reach: interpolated from the samples around it
    FALLBACK = 4  #: nothing found on that side at all: taken from the other side or a default
    MARK = 5  #: an edge mark


@dataclass
class ViewBoundaries:
    """The boundary of c parts in one view.

    Attributes
    ----------
    origins : (c, s, 2) float, pixels of the skeleton samples
    directions : (c, s, 2) float, unit pixel directions of +m (the section direction this view measures)
    pixels_per_unit : (c, s) float, pixels per world unit along those directions
    distance : (c, s, 2) float, pixels from the skeleton to the boundary along +m and -m (NaN: none)
    source : (c, s, 2) int8, :class:`Source` codes
    hidden : (c, s, 2, 2) float or None, for samples hidden behind nearer parts (``Source.OCCLUDED``):
        pixels along the ray to the first and the last occluder line it met (NaN elsewhere, and where
        the skeleton sample itself is covered); set by the refinement
    """

    origins: np.ndarray
    directions: np.ndarray
    pixels_per_unit: np.ndarray
    distance: np.ndarray
    source: np.ndarray
    hidden: np.ndarray | None = None

    def points(self) -> np.ndarray:
        """(c, s, 2, 2) pixel positions of the boundary samples (+m side, -m side)."""
        sign = np.array([1.0, -1.0])[None, None, :, None]
        return self.origins[:, :, None, :] + sign * self.distance[..., None] * self.directions[:, :, None, :]

    def world(self) -> np.ndarray:
        """(c, s, 2) float, the distances in world units."""
        return self.distance / self.pixels_per_unit[..., None]

    def take(self, index) -> ViewBoundaries:
        """The rows of the parts at positions ``index`` (a sequence of ints), in that order."""
        index = list(index)
        hidden = None if self.hidden is None else self.hidden[index]
        return ViewBoundaries(*(getattr(self, name)[index] for name in _ROWS), hidden)

    @classmethod
    def concatenate(cls, pieces) -> ViewBoundaries:
        """One view's boundaries of several groups of parts, one after the other (``hidden`` is dropped)."""
        pieces = list(pieces)
        return cls(*(np.concatenate([getattr(p, name) for p in pieces]) for name in _ROWS))


#: the ViewBoundaries fields with one row per part, in constructor order
_ROWS = ("origins", "directions", "pixels_per_unit", "distance", "source")


def view_rays(camera, positions: np.ndarray, measured: np.ndarray):
    """Ray origins and unit directions in a view for skeleton samples.

    Parameters
    ----------
    camera : the view's :class:`~ortho_widgets.geometry.cameras.Camera`
    positions : (c, s, 3) float, skeleton samples
    measured : (c, s, 3) unit, the section direction the view measures

    Returns
    -------
    origins : (c, s, 2), directions : (c, s, 2) unit, pixels_per_unit : (c, s)
    """
    shape = positions.shape[:-1]
    origins = camera.project(positions.reshape(-1, 3)).reshape(*shape, 2)
    pixel_dirs = camera.directions_to_pixels(measured.reshape(-1, 3)).reshape(*shape, 2)
    scale = np.linalg.norm(pixel_dirs, axis=-1)
    return origins, pixel_dirs / np.maximum(scale, 1e-12)[..., None], scale


def search_view(field: EdgeField, camera, positions, measured, *, reach=None) -> ViewBoundaries:
    """Eq. 3 in one view for every skeleton sample of every part, on both sides of the skeleton.

    ``reach`` (pixels) defaults to the image diagonal.
    """
    origins, directions, scale = view_rays(camera, positions, measured)
    c, s = origins.shape[:2]
    if reach is None:
        reach = float(np.hypot(*field.shape))
    o = np.repeat(origins.reshape(-1, 1, 2), 2, axis=1).reshape(-1, 2)
    d = (directions.reshape(-1, 1, 2) * np.array([1.0, -1.0])[None, :, None]).reshape(-1, 2)
    distance = march_to_edges(field, o, d, reach).reshape(c, s, 2)
    source = np.where(np.isnan(distance), Source.INTERPOLATED, Source.EDGE).astype(np.int8)
    return ViewBoundaries(origins, directions, scale, distance, source)


def fill_missing(distance: np.ndarray, t: np.ndarray):
    """Fill NaN boundary distances along each skeleton from the found ones.

    Parameters
    ----------
    distance : (c, s, 2) float with NaN where nothing was found
    t : (s,) sample parameters

    Returns
    -------
    filled : (c, s, 2) float, NaN only where a whole (part, side) had nothing
    """
    filled = distance.copy()
    c = distance.shape[0]
    for part in range(c):
        for side in range(2):
            column = filled[part, :, side]
            found = ~np.isnan(column)
            if found.any() and not found.all():
                column[~found] = np.interp(t[~found], t[found], column[found])
    return filled
