"""Boundary search along the skeleton's perpendicular (the paper's Eq. 3), vectorised over rays.

For a skeleton sample s(t) and the perpendicular of the projected skeleton, Eq. 3 asks for the nearest
edge pixel e on that line on each side: ``b(t) = argmin ||b(t) + s(t) - e|| + ||b(t)||``. We march every
ray at once over the drawing's edge mask, stepping by the distance transform (sphere tracing: a step
never jumps over an edge pixel), then take the centre of the ink line the ray crosses.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from functools import cached_property
from types import SimpleNamespace

import cv2
import numpy as np

from ..geometry.vectors import stack_last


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

    def on_line(self, points) -> np.ndarray:
        """(n,) bool: which of (n, 2) pixel ``points`` lie on a drawn line (off the image: not on one)."""
        values, inside = _lookup(self.mask, np.asarray(points, dtype=np.float64).T)
        return values & inside

    @classmethod
    def side_by_side(cls, fields) -> tuple[EdgeField, np.ndarray]:
        """Several fields in one, left to right (padded to the tallest), so that one march serves them all.

        Returns the joined field and (k, 3) windows: each field's columns ``[x0, x1)`` and height in it.
        """
        height = max(f.shape[0] for f in fields)
        widths = np.array([f.shape[1] for f in fields])
        x0 = np.concatenate(([0], np.cumsum(widths)[:-1]))

        def pad(image, value):
            return np.pad(image, ((0, height - image.shape[0]), (0, 0)), constant_values=value)

        joined = cls(
            np.ascontiguousarray(np.hstack([pad(f.mask, False) for f in fields])),
            np.ascontiguousarray(np.hstack([pad(f.distance, 0.0) for f in fields])),
        )
        windows = np.column_stack((x0, x0 + widths, [f.shape[0] for f in fields])).astype(np.float64)
        return joined, windows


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
# The points read along (or across) r rays are (k, r) arrays, the rays last: numpy broadcasts a ray's values
# over k points slowly when the rays are not the last (contiguous) axis.
#: (_LOOKAHEAD, 1) the march's probes along a ray in one pass, in pixels past the pass's start
_AHEAD = np.arange(_LOOKAHEAD, dtype=np.float64)[:, None]
#: (k, 1) where a line's run is read around a ray's arrival near it (pixels from there)
_CENTRE_OFFSETS = np.arange(-_NEAR - 1.0, _MAX_LINE + _NEAR, _FINE)[:, None]
#: (2k, 1) pixels across a ray read on either side of its start (k on the left, then k on the right) to tell a
#: filled area from a line, and (128, 1) the steps of a filled run's march along a ray
_ACROSS = np.vstack([sign * (_FINE * np.arange(1, int(_MAX_LINE / _FINE) + 1))[:, None] for sign in (1.0, -1.0)])
_RUN_STEPS = _FINE * np.arange(1, 129)[:, None]
#: (k, 1) where :func:`line_exits` reads a line's ink past a point on it (pixels from there)
_EXIT_OFFSETS = np.arange(0.0, _MAX_LINE + 1.0 + _FINE, _FINE)[:, None]

#: the rows of the march's (11, r) ray table: one row per quantity, x before y, so that the (2, ...) pixel
#: coordinates of a ray's points come in one operation each and one take compacts the whole table
_ORIGIN, _DIRECTION = slice(0, 2), slice(2, 4)
#: the pixel box [lo, hi) of the ray's own view: its first column and row, and the column and row past its
#: last (whole numbers)
_X0, _Y0, _X1, _Y1 = 4, 5, 6, 7
_BOX_LO, _BOX_HI = slice(_X0, _Y0 + 1), slice(_X1, _Y1 + 1)
#: the farthest distance searched, the ray's position in the call, the distance marched so far
_REACH, _INDEX, _ALONG = 8, 9, 10
_TABLE_ROWS = 11


def ray_points(origins, directions, along) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) pixel coordinates, each shaped like ``along`` ((r,) or (r, k) float), of the points ``along``
    pixels down r rays ((r, 2) origins and unit directions).

    The two coordinates are computed apart: numpy loops over a trailing axis of length 2 slowly.
    """
    if np.ndim(along) == 1:
        return origins[:, 0] + along * directions[:, 0], origins[:, 1] + along * directions[:, 1]
    return origins[:, :1] + along * directions[:, :1], origins[:, 1:] + along * directions[:, 1:]


def _read_along(image: np.ndarray, rays, along):
    """Values of ``image`` at the points ``along`` ((r,) or (k, r) float) pixels down the rays of an (11, r) ray
    table (see :func:`march_to_edges`), and whether each point is inside its ray's view.

    The points are :func:`ray_points`' arithmetic, on both coordinates at once.
    """
    # origin, direction and box rows as (2, r) or (2, 1, r) views, in one step
    origins, directions, lo, hi = rays[: _BOX_HI.stop].reshape((4, 2) + (1,) * (along.ndim - 1) + (-1,))
    return _lookup(image, origins + along * directions, (lo, hi))


def _lookup(image: np.ndarray, xy, box=None):
    """Values of ``image`` at the pixels under points ``xy`` ((2, ...) float: x, then y), and whether each
    point is inside.

    ``box`` (lo, hi), each (2, ...) float broadcasting against ``xy``: the pixel columns and rows ``[lo, hi)``
    each point may read (whole numbers: several views side by side, :meth:`EdgeField.side_by_side`); None:
    the whole image.
    """
    h, w = image.shape
    pixel = np.floor(xy)
    # bounds tested on the pixel's column and row at once (for whole-number bounds the same test as on the
    # coordinates) and one integer conversion, of the flat index: fewer, cheaper passes
    if box is None:
        box = 0.0, np.array([w, h], dtype=np.float64).reshape((2,) + (1,) * (pixel.ndim - 1))
    inside = pixel >= box[0]
    inside &= pixel < box[1]
    inside = inside[0] & inside[1]
    flat = pixel[1] * w
    flat += pixel[0]
    return image.ravel().take(np.where(inside, flat, 0).astype(np.intp)), inside


def march_to_edges(field: EdgeField, origins, directions, reach, start=0.0, *, window=None) -> np.ndarray:
    """Distance along each ray to the centre of the first line it crosses (Eq. 3).

    Parameters
    ----------
    field : the view's edges
    origins : (r, 2) float, pixel positions the rays start from (skeleton samples)
    directions : (r, 2) float, unit pixel directions
    reach : float or (r,) float, the farthest distance searched (pixels)
    start : float or (r,) float, distance along the ray where the search starts
    window : (r, 3) float or None, each ray's own view inside ``field``: its columns ``[x0, x1)`` and its
        height (several views side by side, :meth:`EdgeField.side_by_side`; whole numbers); None: the whole
        field

    Returns
    -------
    distance : (r,) float, pixels from the origin to the line's centre; NaN where no line lies within
        reach or where the ray leaves the image first. A ray that starts on ink reaches the end of that
        ink if it is wider than a line (a filled area); on a thin line (a flat end seen edge-on, a crossing
        line) it gives NaN: such a skeleton sample says nothing about the part's width there
    """
    n = len(origins)
    rays = np.empty((_TABLE_ROWS, n))
    rays[_ORIGIN], rays[_DIRECTION] = np.asarray(origins).T, np.asarray(directions).T
    x0, x1, height = (0.0, *field.shape[::-1]) if window is None else np.asarray(window).T
    rays[_X0], rays[_Y0], rays[_X1], rays[_Y1] = x0, 0.0, x1, height
    rays[_REACH], rays[_INDEX], rays[_ALONG] = reach, np.arange(n), start
    on_line, _ = _read_along(field.mask, rays, rays[_ALONG])
    in_reach = rays[_ALONG] <= rays[_REACH]
    near = _per_ray(np.nan, n)
    # the unfinished rays, compacted each pass so that it touches only them (one take for the whole table)
    active = rays.take((~on_line & in_reach).nonzero()[0], axis=1)
    columns = np.arange(active.shape[1])
    while active.shape[1]:
        # each pass probes a few points one pixel apart (a ray grazing a line still moves fast),
        # then jumps by the clearance at the last one (sphere tracing: never over a line)
        positions = _AHEAD + active[_ALONG]  # (_LOOKAHEAD, a)
        clearance, inside = _read_along(field.distance, active, positions)
        inside &= positions <= active[_REACH]  # (the reach of an unfinished ray is never NaN)
        free = clearance > _NEAR
        free &= inside
        # each ray's first stop, its first probe not free (0 if none), by its flat index (fewer steps than
        # indexing rows and columns)
        columns = columns[: active.shape[1]]
        first = free.argmin(axis=0) * len(columns) + columns
        # a ray that stopped inside its view and reach stopped near a line (one still marching writes here
        # until it stops)
        arrived = np.where(inside.ravel().take(first), positions.ravel().take(first), np.nan)
        near[active[_INDEX].astype(np.intp)] = arrived
        active[_ALONG] = positions[-1] + np.maximum(clearance[-1] - (_NEAR - 0.5), _MIN_STEP)
        active = active.take(free.ravel().take(first).nonzero()[0], axis=1)
    result = _line_centres(field, rays, near)
    inked = (on_line & in_reach).nonzero()[0]
    if inked.size:
        result[inked] = _filled_runs(field, rays.take(inked, axis=1))
    return result


def _per_ray(value, n: int) -> np.ndarray:
    """(n,) float, a new array of ``value`` (a float or (n,) float): np.broadcast_to and a copy in fewer
    steps."""
    values = np.empty(n)
    values[:] = value
    return values


def _filled_runs(field: EdgeField, rays) -> np.ndarray:
    """For rays that start on ink (an (11, r) ray table, see :func:`march_to_edges`): the end of the ink if it
    is a filled area, else NaN.

    A skeleton sample inside a filled (scribbled, inked) area reaches the area's outline. One on a thin
    line (a flat end seen edge-on, a crossing line) learns nothing there and is interpolated: the ink
    across the ray, on either side, is then no wider than a line.
    """
    start = rays[_ALONG]
    # the points across each ray at its start, along (-dy, dx), both sides in one read
    across = rays[_DIRECTION][::-1, None, :] * np.array([-1.0, 1.0])[:, None, None]
    start_xy = rays[_ORIGIN] + start * rays[_DIRECTION]
    inked, inside = _lookup(
        field.mask, start_xy[:, None, :] + _ACROSS * across, (rays[_BOX_LO, None, :], rays[_BOX_HI, None, :])
    )
    inked &= inside
    filled = inked.all(axis=0)
    run_end = start.copy()
    active = filled.nonzero()[0]
    while active.size:  # 64 pixels of every unfinished ray per pass
        along = _RUN_STEPS + run_end[active]
        some = rays.take(active, axis=1)
        inked, inside = _read_along(field.mask, some, along)
        left = ~(inked & inside & (along <= some[_REACH]))
        ended = left.any(axis=0)
        run_end[active] = np.where(ended, along[np.argmax(left, axis=0), np.arange(len(active))], along[-1])
        active = active[~ended]
    return np.where(filled, run_end, np.nan)


def _line_centres(field: EdgeField, rays, near) -> np.ndarray:
    """Refine rays that arrived ``near`` ((r,) float, NaN: not) a line to the centre of that line's run of mask
    pixels (``rays``: the (11, r) ray table of :func:`march_to_edges`)."""
    found = np.isfinite(near).nonzero()[0]
    result = _per_ray(np.nan, len(near))
    if not found.size:
        return result
    along = np.maximum(_CENTRE_OFFSETS + near.take(found), 0.0)  # (k, f)
    k, f = along.shape
    inked, inside = _read_along(field.mask, rays.take(found, axis=1), along)
    # a point off the ink after the last, so that every run has an end: its last point, where ink is
    # followed by none
    on_line = np.zeros((k + 1, f), bool)
    np.logical_and(inked, inside, out=on_line[:k])
    run_ends = on_line[:k] > on_line[1:]
    # each ray's first run, by flat indices (fewer steps than indexing rows and columns)
    first, last = on_line.argmax(axis=0), run_ends.argmax(axis=0)
    ended = last < k - 1  # a run reaching the last point is a filled area: its start is taken
    columns = np.arange(f)
    first *= f
    first += columns
    last *= f
    last += columns
    hit = run_ends.ravel().take(last)
    start_d, end_d = along.ravel().take(first), along.ravel().take(last)
    centre = np.where(ended, 0.5 * (start_d + end_d), start_d)
    result[found] = np.where(hit, centre, np.nan)
    return result


def pixel_values(image: np.ndarray, points) -> tuple[np.ndarray, np.ndarray]:
    """Values of an (H, W) ``image`` at the pixels under (..., 2) pixel points, and whether each is inside.

    Points outside the image read ``image[0, 0]``; use the returned ``inside`` to mask them.
    """
    return _lookup(image, np.moveaxis(np.asarray(points, dtype=np.float64), -1, 0))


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
    distance = _EXIT_OFFSETS + np.asarray(along, dtype=np.float64)  # (k, r)
    # ray_points' arithmetic, both coordinates at once
    origins, directions = (np.asarray(a, dtype=np.float64).T[:, None, :] for a in (origins, directions))
    inked, inside = _lookup(field.mask, origins + distance * directions)
    off = ~(inked & inside)
    off[-1] = True  # ink to the last offset ends there
    # (flat indices: fewer steps than indexing rows and columns)
    first = off.argmax(axis=0) * distance.shape[1]
    first += np.arange(distance.shape[1])
    return distance.ravel().take(first)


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
    CAPPED = 6  #: inside an end cap that an erosion stroke redraws: left to the cap (interpolated)


#: the :class:`Source` codes as plain ints (``CODE.OCCLUDED``), for numpy expressions: an IntEnum member
#: there costs several times as much as an int
CODE = SimpleNamespace(**{source.name: int(source) for source in Source})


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
    end_on : (c, s) bool, the samples this view sees end-on (their rays run along the projected skeleton,
        :meth:`section_extents_px`)
    hidden : (c, s, 2, 2) float or None, for samples hidden behind nearer parts (``Source.OCCLUDED``):
        pixels along the ray to the first and the last occluder line it met (NaN elsewhere, and where
        the skeleton sample itself is covered); set by the refinement
    first : (c, s, 2) float or None, the first hits the refinement started from (Eq. 3 on each part's
        own edges, its marks applied); set by the refinement
    contacts : list of c ``refinement.contacts.Contacts`` or None: what other parts' refinement reads of
        each part and where it reads them; set by the refinement
    """

    origins: np.ndarray
    directions: np.ndarray
    pixels_per_unit: np.ndarray
    distance: np.ndarray
    source: np.ndarray
    end_on: np.ndarray
    hidden: np.ndarray | None = None
    first: np.ndarray | None = None
    contacts: list | None = None

    def points(self, distance=None) -> np.ndarray:
        """(c, s, 2, 2) pixel positions of the boundary samples (+m side, -m side), or of the (c, s, 2)
        ``distance`` along the same rays."""
        distance = self.distance if distance is None else distance
        return self.origins[:, :, None, :] + _SIDES * distance[..., None] * self.directions[:, :, None, :]

    def world(self) -> np.ndarray:
        """(c, s, 2) float, the distances in world units."""
        return self.distance / self.pixels_per_unit[..., None]

    def section_extents(self, across: np.ndarray) -> np.ndarray:
        """(c, s, 2) float, world units: how far each sample's own section reaches along +m and -m
        (:meth:`section_extents_px` of the boundary distances; ``across`` as there)."""
        return self.section_extents_px(self.distance, across) / self.pixels_per_unit[..., None]

    def section_extents_px(self, distance: np.ndarray, across: np.ndarray) -> np.ndarray:
        """(c, s, 2) float pixels: how far each sample's own section reaches along +m and -m, for boundary
        ``distance`` (c, s, 2) pixels along the same rays (NaN stays NaN).

        Where the view sees a part end-on, its ray runs along the short projected skeleton and meets the
        outline of the whole part, the envelope of its sections. Taken as equal ellipses round the projected
        samples, r along the ray and q across it, a sample j at ``along`` the ray and ``off`` it (pixels)
        reaches the ray out to ``along + r sqrt(1 - (off / q)^2)`` when ``off < q``; the outline met at
        ``distance`` D is the farthest of these, so r is the least ``(D - along) / sqrt(1 - (off / q)^2)``
        over those samples not past D (D itself for the sample's own ellipse). A sample off the ray's line
        by more than q (a part that bends away) does not count. Elsewhere the extent is the distance.

        ``across`` : (c, s) float, world units: each section's extent across the ray, the other view's
        measurement (a view that sees a part end-on does not see the part's length, and the other view
        sees the section's other axis); where it is not finite, D is taken.
        """
        parts, along, off = self._envelope
        if not parts.size:
            return distance
        extents = distance.copy()
        # both sides at once, laid out (p, 2, s_i, s_j): the +m ray sees the offsets along it, -m their negatives
        reach = distance[parts].transpose(0, 2, 1)  # (p, 2, s)
        q = (across[parts] * self.pixels_per_unit[parts])[:, None, :]  # (p, 1, s) pixels
        width = np.where(np.isfinite(q), q, reach)[..., None]
        ahead = along[:, None] * SIDE_SIGNS[None, :, None, None]
        with np.errstate(invalid="ignore", divide="ignore"):
            lean = 1.0 - off[:, None] / (width * width)  # (1 - (off / q)^2), > 0 where sample j reaches the ray
            counted = (ahead <= reach[..., None]) & (lean > 0.0)
            radius = np.where(counted, (reach[..., None] - ahead) / np.sqrt(lean), np.inf).min(axis=3)
        # (the sample's own term is D: the least is never above it; NaN distances stay NaN)
        radius = np.where(np.isnan(reach), np.nan, np.minimum(radius, reach))
        extents[parts] = np.where(self.end_on[parts][:, :, None], radius.transpose(0, 2, 1), distance[parts])
        return extents

    @cached_property
    def _envelope(self) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
        """For :meth:`section_extents_px`, of the parts with an end-on sample (their indices, (p,)): every
        sample j's offset from sample i along i's ray, ``(o_j - o_i) . d_i``, and its squared distance off the
        ray's line, (p, s_i, s_j) each (the rays do not change: made once per object)."""
        parts = self.end_on.any(axis=1).nonzero()[0]
        if parts.size:
            # a part drawn exactly end-on projects to one point: its sections' extents are its distances
            spread = self.origins[parts].max(axis=1) - self.origins[parts].min(axis=1)  # (p, 2)
            parts = parts[(spread > 0.0).any(axis=1)]
        if not parts.size:  # (most updates: no part seen end-on, or only drawn exactly so)
            return parts, None, None
        o, d = self.origins[parts], self.directions[parts]  # (p, s, 2)
        own = o[..., 0] * d[..., 0] + o[..., 1] * d[..., 1]  # (p, s): o_i . d_i
        along = d @ o.transpose(0, 2, 1) - own[..., None]
        squared = (o * o).sum(axis=-1)
        apart = squared[:, :, None] + squared[:, None, :] - 2.0 * (o @ o.transpose(0, 2, 1))  # |o_j - o_i|^2
        return parts, along, np.maximum(apart - along * along, 0.0)

    def take(self, index) -> ViewBoundaries:
        """The rows of the parts at positions ``index`` (a sequence of ints), in that order."""
        index = list(index)
        # (take: numpy's fancy indexing copies rows several times slower)
        hidden, first = (None if a is None else a.take(index, axis=0) for a in (self.hidden, self.first))
        contacts = None if self.contacts is None else [self.contacts[i] for i in index]
        return ViewBoundaries(*(getattr(self, name).take(index, axis=0) for name in _ROWS), hidden, first, contacts)

    @classmethod
    def concatenate(cls, pieces) -> ViewBoundaries:
        """One view's boundaries of several runs of parts, one after the other: ``pieces`` are (boundaries,
        rows) pairs, ``rows`` a slice of those boundaries' parts (what the refinement sets is dropped)."""
        return cls(*(np.concatenate([getattr(vb, name)[rows] for vb, rows in pieces]) for name in _ROWS))


#: the ViewBoundaries fields with one row per part, in constructor order
_ROWS = ("origins", "directions", "pixels_per_unit", "distance", "source", "end_on")


#: ray origins (pixels) and directions are rounded to this many decimals (see :func:`view_rays`)
_RAY_DECIMALS = 6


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
    x, y = camera.pixel_coordinates(positions)
    dx, dy = camera.pixel_direction_coordinates(measured)
    scale = np.sqrt(dx * dx + dy * dy)  # np.linalg.norm's arithmetic, without its wrapper
    length = np.maximum(scale, 1e-12)
    origins, directions = stack_last((x, y)), stack_last((dx / length, dy / length))
    # the march reads pixels: a skeleton on a pixel corner (a part seen end-on at a whole pixel) must give
    # the same hits however its batch rounded it, so rays start on a grid far finer than a pixel
    return origins.round(_RAY_DECIMALS, out=origins), directions.round(_RAY_DECIMALS, out=directions), scale


#: the signs of the two rays of a sample, along +m and -m (read-only: shared with the refined search), and
#: as (2, 1) factors of its direction (made once: the search and ViewBoundaries.points use it on every update)
SIDE_SIGNS = np.array([1.0, -1.0])
SIDE_SIGNS.flags.writeable = False
_SIDES = SIDE_SIGNS[:, None]


def search_views(fields: dict, cameras, positions, measured: dict, end_on: dict, *, joined=None) -> dict:
    """Eq. 3 in every view for every skeleton sample of every part, on both sides of the skeleton, in one
    march (the views' fields side by side). Each ray's reach is its image's diagonal.

    Parameters
    ----------
    fields : view name -> :class:`EdgeField`
    cameras : view name -> camera (a :class:`~ortho_widgets.geometry.cameras.StereoPair`)
    positions : (c, s, 3) float, skeleton samples
    measured : view name -> (c, s, 3) unit section directions that view measures
    end_on : view name -> (c, s) bool, the samples that view sees end-on
        (:func:`~ortho_widgets.base_mesh.cross_sections.end_on_samples`)
    joined : ``EdgeField.side_by_side`` of the fields in ``fields``' order, if already made

    Returns
    -------
    view name -> :class:`ViewBoundaries`
    """
    names = list(fields)
    joined, windows = EdgeField.side_by_side([fields[n] for n in names]) if joined is None else joined
    c, s = positions.shape[:2]
    rays, origins_all, directions_all = {}, [], []
    for k, name in enumerate(names):
        origins, directions, scale = view_rays(cameras[name], positions, measured[name])
        rays[name] = (origins, directions, scale)
        # two rays per sample, +m then -m
        origins_all.append(origins.reshape(-1, 2).repeat(2, axis=0) + [windows[k, 0], 0.0])
        directions_all.append((directions.reshape(-1, 1, 2) * _SIDES).reshape(-1, 2))
    rays_per_view = [2 * c * s] * len(names)
    distance = march_to_edges(
        joined,
        np.concatenate(origins_all),
        np.concatenate(directions_all),
        np.array([float(np.hypot(*fields[name].shape)) for name in names]).repeat(rays_per_view),
        window=windows.repeat(rays_per_view, axis=0),
    )
    result, offset = {}, 0
    for name in names:
        origins, directions, scale = rays[name]
        d = distance[offset : offset + 2 * c * s].reshape(c, s, 2)
        offset += 2 * c * s
        result[name] = ViewBoundaries(origins, directions, scale, d, searched_sources(d), end_on[name])
    return result


def searched_sources(distance: np.ndarray) -> np.ndarray:
    """int8 :class:`Source` codes of Eq. 3's hits ``distance``: EDGE where one was found, else INTERPOLATED."""
    # plain ints: IntEnum members in a numpy expression cost several times the operation
    return np.where(np.isnan(distance), CODE.INTERPOLATED, CODE.EDGE).astype(np.int8)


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
    missing = np.isnan(distance)
    # the (part, side) profiles with some samples found and some not, found in one pass over all of them
    gapped = missing.any(axis=1) & ~missing.all(axis=1)  # (c, 2)
    for part, side in zip(*gapped.nonzero(), strict=True):
        column, gaps = filled[part, :, side], missing[part, :, side]
        found = ~gaps
        column[gaps] = np.interp(t[gaps], t[found], column[found])
    return filled
