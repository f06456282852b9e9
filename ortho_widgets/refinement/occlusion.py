"""Occlusion-aware boundaries: a ray that stops on a nearer part's outline has not found its own part's.

Beyond the paper. In a side view an arm is drawn over the torso; the torso's boundary search (Eq. 3)
stops at the arm's outline and the torso comes out as thin as the arm. The document already knows
where every part is: its skeleton in 3D, hence its depth toward each camera, and its boundary in each
view. A hit that lies on or inside the silhouette (the current boundary samples, joined into
quadrilaterals) of another part whose skeleton is nearer to the camera there is treated as hidden:
the refined search
(:mod:`~ortho_widgets.refinement.search`) marches on past it, and where nothing plausible lies beyond,
the sample is left to the interpolation from the visible samples around it
(:class:`~ortho_widgets.base_mesh.boundaries.Source` ``OCCLUDED``).

One exception: *twins*. Seen from the side, the far arm of a symmetric character lies exactly behind
the near one; its own outline is hidden, and the near arm's outline is the best estimate of it. Two
parts are twins in a view when their projected skeletons run together and their widths in the other
view agree; a part keeps the hits it makes on its twin's outline.

Pixel ``(x, y)``: x right, y down. Depths are world units toward the camera
(:meth:`~ortho_widgets.geometry.cameras.Camera.depth`, larger is nearer).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: samples in the running median that steadies a silhouette before it hides other parts
_MEDIAN = 5


@dataclass(frozen=True)
class Silhouettes:
    """The parts' silhouettes in one view, as quadrilaterals between consecutive skeleton samples.

    Attributes
    ----------
    corners : (m, 4, 2) float, pixels, in order around each quadrilateral
    part : (m,) int, the part each quadrilateral belongs to
    depth : (m,) float, the depth of that part's skeleton there (world units, larger is nearer)
    """

    corners: np.ndarray
    part: np.ndarray
    depth: np.ndarray

    @classmethod
    def concatenate(cls, pieces) -> Silhouettes:
        pieces = list(pieces)
        if not pieces:
            return cls(np.zeros((0, 4, 2)), np.zeros(0, np.intp), np.zeros(0))
        return cls(*(np.concatenate([getattr(p, f) for p in pieces]) for f in cls.__dataclass_fields__))

    def __len__(self) -> int:
        return len(self.part)


def robust_widths(distance) -> np.ndarray:
    """(s, 2) boundary distances with gaps filled along the skeleton, then a running median of ``_MEDIAN``.

    A sample that stopped on a line inside its part (the ellipse of an end seen obliquely, a detail) or
    found nothing does not dent the silhouette; at the ends the median is over the nearest samples.
    """
    distance = np.array(distance, dtype=np.float64)
    index = np.arange(len(distance))
    for side in (0, 1):
        found = np.isfinite(distance[:, side])
        if found.any() and not found.all():
            distance[~found, side] = np.interp(index[~found], index[found], distance[found, side])
    if len(distance) < _MEDIAN:
        return distance
    windows = np.median(np.lib.stride_tricks.sliding_window_view(distance, _MEDIAN, axis=0), axis=-1)
    half = _MEDIAN // 2
    return np.concatenate((np.repeat(windows[:1], half, axis=0), windows, np.repeat(windows[-1:], half, axis=0)))


def part_silhouette(part: int, origins, directions, distance, depth, *, end_height) -> Silhouettes:
    """One part's silhouette in a view from its boundary samples.

    Parameters
    ----------
    part : the part's index
    origins : (s, 2) float, skeleton pixels; directions : (s, 2) float, unit pixel directions of +m
    distance : (s, 2) float, pixels to the boundary along +m and -m; NaN where none was found
    depth : (s,) float, the depth of the skeleton samples
    end_height : (2,) float, pixels: how far the first and last end sections reach past their samples
        along the skeleton (an end disc seen obliquely is an ellipse)

    Returns
    -------
    :class:`Silhouettes`: s - 1 quadrilaterals between samples and one past each end (none for a side
    with no boundary at all)
    """
    width = robust_widths(distance)
    if not np.isfinite(width).all() or len(origins) < 2:
        return Silhouettes.concatenate([])
    plus = origins + width[:, :1] * directions
    minus = origins - width[:, 1:] * directions
    along = np.stack((plus[:-1], plus[1:], minus[1:], minus[:-1]), axis=1)
    ends = []
    for index, step, height in ((0, origins[0] - origins[1], end_height[0]),
                                (-1, origins[-1] - origins[-2], end_height[1])):
        out = step / max(np.linalg.norm(step), 1e-12) * height
        ends.append([plus[index], plus[index] + out, minus[index] + out, minus[index]])
    corners = np.concatenate((along, np.asarray(ends)))
    d = np.concatenate((0.5 * (depth[:-1] + depth[1:]), depth[[0, -1]]))
    return Silhouettes(corners, np.full(len(corners), part, np.intp), d)


def hidden_hits(hits, depth, silhouettes: Silhouettes, *, tolerance: float, margin: float) -> np.ndarray:
    """Whether each hit lies on or inside the silhouette of a part nearer to the camera.

    A nearer part is opaque: no line of a part behind it can show inside its silhouette, so a ray that
    stopped there (on the nearer part's outline or on a line drawn on it) has not found its own boundary.

    Parameters
    ----------
    hits : (r, 2) float, pixels where rays stopped
    depth : (r,) float, the depth of the skeleton samples the rays start from
    silhouettes : of the parts that may hide the rays' part (not the part itself, nor its twins)
    tolerance : pixels: a hit this close outside a silhouette is on its outline
    margin : world units: nearer means nearer by more than this

    Returns
    -------
    hidden : (r,) bool
    """
    hits = np.asarray(hits, dtype=np.float64)
    hidden = np.zeros(len(hits), bool)
    if not len(hits) or not len(silhouettes):
        return hidden
    corners = silhouettes.corners
    lo, hi = corners.min(axis=1) - tolerance, corners.max(axis=1) + tolerance
    useful = (
        (silhouettes.depth > depth.min() + margin)
        & (hi >= hits.min(axis=0)).all(axis=1)
        & (lo <= hits.max(axis=0)).all(axis=1)
    )
    if not useful.any():
        return hidden
    quad = corners[useful]  # (m, 4, 2)
    following = np.roll(quad, -1, axis=1)
    area = 0.5 * np.sum(quad[..., 0] * following[..., 1] - following[..., 0] * quad[..., 1], axis=1)
    solid = np.abs(area) > 1e-6  # a flat quadrilateral (an end seen edge-on) covers nothing
    quad, following, area = quad[solid], following[solid], area[solid]
    edge = following - quad
    inward = np.stack((-edge[..., 1], edge[..., 0]), axis=-1) * np.sign(area)[:, None, None]
    inward /= np.maximum(np.linalg.norm(inward, axis=-1, keepdims=True), 1e-12)
    # signed distance of every hit to every edge's line, positive inside
    signed = np.einsum("mkj,rmkj->rmk", inward, hits[:, None, None, :] - quad[None])
    inside = signed.min(axis=-1) >= -tolerance
    nearer = silhouettes.depth[useful][solid][None, :] > depth[:, None] + margin
    return (inside & nearer).any(axis=1)


def twins(origins, widths, *, distance_px: float, width_ratio: float) -> np.ndarray:
    """Which parts are twins in a view (see the module).

    Parameters
    ----------
    origins : (c, s, 2) float, projected skeleton samples in this view
    widths : (c,) float, each part's width in the other view (NaN if unknown)
    distance_px : every sample of each part lies this close to the other's projected skeleton
    width_ratio : the larger width is at most this times the smaller

    Returns
    -------
    twin : (c, c) bool, symmetric, False on the diagonal
    """
    origins = np.asarray(origins, dtype=np.float64)
    c, s = origins.shape[:2]
    twin = np.zeros((c, c), bool)
    if c < 2 or s < 2:
        return twin
    w = np.asarray(widths, dtype=np.float64)
    ratio = np.maximum(w[:, None], w[None, :]) / np.maximum(np.minimum(w[:, None], w[None, :]), 1e-12)
    # cheap test first: the two skeletons' ends coincide (in either order)
    ends = origins[:, [0, -1]]
    same = np.linalg.norm(ends[:, None] - ends[None], axis=-1).max(axis=-1)
    swapped = np.linalg.norm(ends[:, None] - ends[None, :, ::-1], axis=-1).max(axis=-1)
    candidate = (np.minimum(same, swapped) <= distance_px) & (ratio <= width_ratio)
    np.fill_diagonal(candidate, False)
    for p, q in zip(*np.nonzero(np.triu(candidate))):
        twin[p, q] = twin[q, p] = (
            max(_farthest(origins[p], origins[q]), _farthest(origins[q], origins[p])) <= distance_px
        )
    return twin


def _farthest(points: np.ndarray, polyline: np.ndarray) -> float:
    """The largest distance from any of (n, 2) ``points`` to the (m, 2) ``polyline``."""
    return float(polyline_distance(points, polyline).max())


def polyline_distance(points, polyline) -> np.ndarray:
    """(n,) distance from each of (n, 2) ``points`` to the open (m, 2) ``polyline`` (m >= 1)."""
    points = np.asarray(points, dtype=np.float64)
    polyline = np.asarray(polyline, dtype=np.float64)
    if len(polyline) == 1:
        return np.linalg.norm(points - polyline[0], axis=1)
    a, edge = polyline[:-1], np.diff(polyline, axis=0)
    length2 = np.maximum(np.einsum("ij,ij->i", edge, edge), 1e-12)
    rel = points[:, None, :] - a[None]
    u = np.clip(np.einsum("nmj,mj->nm", rel, edge) / length2, 0.0, 1.0)
    gap = rel - u[..., None] * edge[None]
    return np.sqrt(np.einsum("nmj,nmj->nm", gap, gap).min(axis=1))
