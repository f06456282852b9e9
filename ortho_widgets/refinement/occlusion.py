"""Occlusion-aware boundaries: a ray that stops on a nearer part's outline has not found its own part's.

Beyond the paper. In a side view an arm is drawn over the torso; the torso's boundary search (Eq. 3)
stops at the arm's outline and the torso comes out as thin as the arm. The document already knows
where every part is: its skeleton in 3D, hence its depth toward each camera, and its boundary in each
view. A hit that lies on the outline (the current boundary samples, joined into segments) of another
part whose skeleton is nearer to the camera there is treated as hidden: the refined search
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


@dataclass(frozen=True)
class Segments:
    """Pieces of the parts' outlines in one view.

    Attributes
    ----------
    start, end : (m, 2) float, pixel end points
    part : (m,) int, the part each segment outlines
    depth_start, depth_end : (m,) float, the depth of that part's skeleton at the two ends
    """

    start: np.ndarray
    end: np.ndarray
    part: np.ndarray
    depth_start: np.ndarray
    depth_end: np.ndarray

    @classmethod
    def empty(cls) -> Segments:
        z = np.zeros((0, 2))
        return cls(z, z, np.zeros(0, np.intp), np.zeros(0), np.zeros(0))

    @classmethod
    def concatenate(cls, pieces) -> Segments:
        pieces = list(pieces)
        if not pieces:
            return cls.empty()
        return cls(*(np.concatenate([getattr(p, f) for p in pieces]) for f in cls.__dataclass_fields__))

    def __len__(self) -> int:
        return len(self.part)


def part_segments(part: int, points, depth, *, max_step) -> Segments:
    """One part's outline in a view as segments between consecutive boundary samples.

    Parameters
    ----------
    part : the part's index
    points : (s, 2, 2) float, boundary pixels (+m side, -m side); NaN where none was found
    depth : (s,) float, the depth of the skeleton samples
    max_step : (s - 1,) float, pixels: consecutive samples further apart than this are not joined (the
        boundary jumped from one line to another)

    Returns
    -------
    :class:`Segments`: both sides, and the two ends (+m to -m at the first and last samples)
    """
    points = np.asarray(points, dtype=np.float64)
    a = points[:-1].transpose(1, 0, 2).reshape(-1, 2)  # (2 (s - 1), 2), side-major
    b = points[1:].transpose(1, 0, 2).reshape(-1, 2)
    da = np.tile(depth[:-1], 2)
    db = np.tile(depth[1:], 2)
    step = np.linalg.norm(b - a, axis=1)
    keep = np.isfinite(step) & (step <= np.tile(max_step, 2))
    ends = points[[0, -1]]  # (2, 2, 2): sample, side
    cap_a, cap_b = ends[:, 0], ends[:, 1]
    cap_keep = np.isfinite(cap_a).all(axis=1) & np.isfinite(cap_b).all(axis=1)
    start = np.concatenate((a[keep], cap_a[cap_keep]))
    end = np.concatenate((b[keep], cap_b[cap_keep]))
    d_cap = depth[[0, -1]][cap_keep]
    return Segments(
        start,
        end,
        np.full(len(start), part, np.intp),
        np.concatenate((da[keep], d_cap)),
        np.concatenate((db[keep], d_cap)),
    )


def nearer_owner(hits, depth, segments: Segments, *, tolerance: float, margin: float) -> np.ndarray:
    """Whether each hit lies on the outline of a part nearer to the camera.

    Parameters
    ----------
    hits : (r, 2) float, pixels where rays stopped
    depth : (r,) float, the depth of the skeleton samples the rays start from
    segments : the outlines of the parts that may hide the rays' part (not the part itself, nor its twins)
    tolerance : pixels: a hit this close to a segment lies on it
    margin : world units: nearer means nearer by more than this

    Returns
    -------
    hidden : (r,) bool
    """
    hits = np.asarray(hits, dtype=np.float64)
    hidden = np.zeros(len(hits), bool)
    if not len(hits) or not len(segments):
        return hidden
    lo, hi = hits.min(axis=0) - tolerance, hits.max(axis=0) + tolerance
    useful = (
        (np.maximum(segments.depth_start, segments.depth_end) > depth.min() + margin)
        & (np.maximum(segments.start, segments.end) >= lo).all(axis=1)
        & (np.minimum(segments.start, segments.end) <= hi).all(axis=1)
    )
    if not useful.any():
        return hidden
    a, b = segments.start[useful], segments.end[useful]
    da, db = segments.depth_start[useful], segments.depth_end[useful]
    edge = b - a
    length2 = np.maximum(np.einsum("ij,ij->i", edge, edge), 1e-12)
    rel = hits[:, None, :] - a[None, :, :]
    u = np.clip(np.einsum("rmj,mj->rm", rel, edge) / length2, 0.0, 1.0)
    gap = rel - u[..., None] * edge[None, :, :]
    close = np.einsum("rmj,rmj->rm", gap, gap) <= tolerance**2
    nearer = da[None, :] + u * (db - da)[None, :] > depth[:, None] + margin
    return (close & nearer).any(axis=1)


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
