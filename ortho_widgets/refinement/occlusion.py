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
view agree; a part keeps the hits it makes on or inside its twin's silhouette, even where another
nearer part would hide them.

Pixel ``(x, y)``: x right, y down. Depths are world units toward the camera
(:meth:`~ortho_widgets.geometry.cameras.Camera.depth`, larger is nearer).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..recent import Recent, ids

#: samples in the running median that steadies a silhouette before it hides other parts
_MEDIAN = 5
#: a silhouette is at most this many times as wide as its median width
_WIDEST = 2.0


@dataclass(frozen=True)
class Silhouettes:
    """The parts' silhouettes in one view, as convex quadrilaterals between consecutive skeleton samples.

    The quadrilaterals run along the last axis of every attribute: numpy is slow over a short trailing
    axis (the four edges, the two coordinates).

    Attributes
    ----------
    normal_x, normal_y : (4, m) float, the x and y components of the unit inward normals of each
        quadrilateral's four edges (pixels)
    offsets : (4, m) float, ``normal . corner`` of each edge's first corner: a point p is inside by
        ``normal . p - offsets`` pixels from that edge (negative outside)
    lo, hi : (2, m) float, each quadrilateral's bounding box (x, y)
    part : (m,) int, the part each quadrilateral belongs to
    depth : (m,) float, the depth of that part's skeleton there (world units, larger is nearer)
    """

    normal_x: np.ndarray
    normal_y: np.ndarray
    offsets: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    part: np.ndarray
    depth: np.ndarray

    @classmethod
    def from_corners(cls, corners, part, depth) -> Silhouettes:
        """From (m, 4, 2) corners in order around each quadrilateral; flat ones (no area) are dropped."""
        corners = np.asarray(corners, dtype=np.float64)
        return cls.from_corner_coordinates(corners.transpose(2, 1, 0), part, depth)

    @classmethod
    def from_corner_coordinates(cls, corners, part, depth) -> Silhouettes:
        """From (2, 4, m) corners (coordinates, then corners in order around each quadrilateral: the
        layout of the attributes); flat ones (no area) are dropped."""
        following = np.concatenate((corners[:, 1:], corners[:, :1]), axis=1)  # (np.roll: slower)
        (x, y), (next_x, next_y) = corners, following
        # (ufunc reductions: the ndarray methods' wrappers cost more than the small arrays' work)
        area = 0.5 * np.add.reduce(x * next_y - next_x * y, axis=0)
        solid = np.abs(area) > 1e-6  # an end seen edge-on covers nothing
        corners = corners.compress(solid, axis=2)
        (x, y), (edge_x, edge_y) = corners, following.compress(solid, axis=2) - corners
        sign = np.sign(area.compress(solid))
        normal_x, normal_y = -edge_y * sign, edge_x * sign
        # their lengths as np.linalg.norm computes them, in fewer steps
        length = np.maximum(np.sqrt(normal_x**2 + normal_y**2), 1e-12)
        normal_x /= length
        normal_y /= length
        return cls(
            normal_x,
            normal_y,
            normal_x * x + normal_y * y,
            np.minimum.reduce(corners, axis=1),
            np.maximum.reduce(corners, axis=1),
            np.asarray(part).compress(solid),
            np.asarray(depth, dtype=np.float64).compress(solid),
        )

    @classmethod
    def concatenate(cls, pieces) -> Silhouettes:
        """The pieces' quadrilaterals, one after the other; the same object for the same pieces as in a
        recent call (a frozen part's silhouette stays one object between edits), and for none."""
        pieces = list(pieces)
        if not pieces:
            return _NONE
        if len(pieces) == 1:
            return pieces[0]
        fields = cls.__dataclass_fields__
        return _JOINED.get(
            ids(pieces),
            lambda: cls(*(np.concatenate([getattr(p, f) for p in pieces], axis=-1) for f in fields)),
            keep=tuple(pieces),
        )

    def __len__(self) -> int:
        return len(self.part)


#: no silhouette at all (shared: its arrays are empty)
_NONE = Silhouettes(
    np.zeros((4, 0)),
    np.zeros((4, 0)),
    np.zeros((4, 0)),
    np.zeros((2, 0)),
    np.zeros((2, 0)),
    np.zeros(0, np.intp),
    np.zeros(0),
)
#: recent concatenations, by the pieces' ids
_JOINED = Recent(64)


def medians(values) -> np.ndarray:
    """(c,) the median of each row of (c, s) ``values`` (as ``np.median(values, axis=1)``, in fewer steps)."""
    s = values.shape[1]
    middle = np.partition(values, [(s - 1) // 2, s // 2], axis=1)
    return 0.5 * (middle[:, (s - 1) // 2] + middle[:, s // 2])


def robust_widths(distance) -> np.ndarray:
    """(2, s) the +m and -m sides' boundary distances of (s, 2) ``distance``, with gaps filled along the
    skeleton, a running median of ``_MEDIAN``, and at most ``_WIDEST`` times each side's median.

    A sample that stopped on a line inside its part (the ellipse of an end seen obliquely, a detail) or
    found nothing does not dent the silhouette, and one that ran along a line does not stretch it; at the
    ends the median is over the nearest samples.
    """
    sides = np.array(distance, dtype=np.float64).T.copy()  # (2, s): numpy is slow over a last axis of 2
    s = sides.shape[1]
    found = np.isfinite(sides)
    for side, known, count in zip(sides, found, np.add.reduce(found, axis=1), strict=True):
        if 0 < count < s:
            index, missing = np.arange(s), ~known
            side[missing] = np.interp(index[missing], index[known], side[known])
    if s >= _MEDIAN:
        # each sample's window, the first and last full ones at the ends (partitioned in place)
        windows = sides.take(_windows(s), axis=1)
        windows.partition(_MEDIAN // 2, axis=-1)
        sides = windows[..., _MEDIAN // 2]
    # a ray that ran along a line (an arm leaving the torso parallel to the rays) measured no width: a
    # silhouette hides at most ``_WIDEST`` times its typical width
    return np.minimum(sides, _WIDEST * medians(sides)[:, None])


@lru_cache(maxsize=16)
def _windows(s: int) -> np.ndarray:
    """(s, _MEDIAN) the sample indices of each sample's running-median window of s samples, the nearest
    full window at either end (read-only: shared; gathering by them costs less than np.lib.stride_tricks'
    views)."""
    start = np.clip(np.arange(s) - _MEDIAN // 2, 0, s - _MEDIAN)
    windows = start[:, None] + np.arange(_MEDIAN)
    windows.setflags(write=False)
    return windows


#: by content: the same document reconstructed again (the widgets do) costs nothing here
_CACHE = Recent(256)


def part_silhouette(part: int, origins, directions, distance, depth, *, end_height) -> Silhouettes:
    """One part's silhouette in a view from its boundary samples.

    Parameters
    ----------
    part : the part's index
    origins : (s, 2) float, skeleton pixels; directions : (s, 2) float, unit pixel directions of +m
    distance : (s, 2) float, pixels to the boundary along +m and -m; NaN where none was found
    depth : (s,) float, the depth of the skeleton samples
    end_height : (2,) float, pixels: how far the first and last end sections reach along the skeleton's
        image direction on either side of their samples (an end disc seen obliquely is an ellipse)

    Returns
    -------
    :class:`Silhouettes`: s - 1 quadrilaterals between samples and one around each end (none for a side
    with no boundary at all)
    """
    inputs = [np.asarray(a, dtype=np.float64) for a in (origins, directions, distance, depth, end_height)]
    return _CACHE.get((b"".join(a.tobytes() for a in inputs), part), lambda: _silhouette(part, *inputs))


def _silhouette(part, origins, directions, distance, depth, end_height) -> Silhouettes:
    width = robust_widths(distance)
    if not np.isfinite(width).all() or len(origins) < 2:
        return Silhouettes.concatenate([])
    # per coordinate: numpy is slow over a last axis of length 2
    (origin_x, origin_y), (direction_x, direction_y) = origins.T, directions.T
    plus_x, plus_y = origin_x + width[0] * direction_x, origin_y + width[0] * direction_y
    minus_x, minus_y = origin_x - width[1] * direction_x, origin_y - width[1] * direction_y
    # at each end the section's projection: a box across the skeleton's image direction (the image
    # perpendicular of +m), also for a part seen end-on, whose samples all project to one point
    across_x, across_y = -direction_y.take(_ENDS) * end_height, direction_x.take(_ENDS) * end_height
    corners = np.empty((2, 4, len(origins) + 1))
    _fill_corners(corners[0], plus_x, minus_x, across_x)
    _fill_corners(corners[1], plus_y, minus_y, across_y)
    d = np.concatenate((0.5 * (depth[:-1] + depth[1:]), depth.take(_ENDS)))
    return Silhouettes.from_corner_coordinates(corners, np.full(len(d), part, np.intp), d)


#: the end samples of a skeleton
_ENDS = [0, -1]


def _fill_corners(corners, plus, minus, across) -> None:
    """Fill (4, s + 1) ``corners``, one coordinate of a silhouette's corners, from that of the (s,) boundary
    points on the +m and -m sides and of the (2,) end sections' half extents across the skeleton: the
    s - 1 quadrilaterals between samples, then one around each end."""
    corners[0, :-2], corners[1, :-2], corners[2, :-2], corners[3, :-2] = plus[:-1], plus[1:], minus[1:], minus[:-1]
    plus_end, minus_end = plus.take(_ENDS), minus.take(_ENDS)
    corners[0, -2:], corners[1, -2:] = plus_end - across, plus_end + across
    corners[2, -2:], corners[3, -2:] = minus_end + across, minus_end - across


def hidden_hits(hits, depth, silhouettes: Silhouettes, *, tolerance: float, margin: float) -> np.ndarray:
    """Whether each hit lies on or inside the silhouette of a part nearer to the camera.

    A nearer part is opaque: no line of a part behind it can show inside its silhouette, so a ray that
    stopped there (on the nearer part's outline or on a line drawn on it) has not found its own boundary.

    Parameters
    ----------
    hits : (r, 2) float, pixels where rays stopped (or a pair (x, y) of (r,) arrays)
    depth : (r,) float, the depth of the skeleton samples the rays start from
    silhouettes : of the parts that may hide the rays' part (not the part itself, nor its twins)
    tolerance : pixels: a hit this close outside a silhouette is on its outline
    margin : world units: nearer means nearer by more than this

    Returns
    -------
    hidden : (r,) bool
    """
    return covered(hits, silhouettes, tolerance=tolerance, nearer_than=np.asarray(depth) + margin)


def covered(hits, silhouettes: Silhouettes, *, tolerance: float, nearer_than=None) -> np.ndarray:
    """(r,) bool: the (r, 2) hits (or (x, y)) on or inside (within ``tolerance`` pixels) any of the silhouettes whose
    depth there exceeds ``nearer_than`` (r,) (any silhouette when None)."""
    inside, nearer = coverage(hits, silhouettes, tolerance=tolerance, nearer_than=nearer_than)
    return inside if nearer_than is None else nearer


def coverage(hits, silhouettes: Silhouettes, *, tolerance: float, nearer_than=None, groups=None):
    """((r,) bool, (r,) bool): the (r, 2) hits (or a pair (x, y) of (r,) arrays) on or inside any
    silhouette, and those where one is nearer than ``nearer_than`` (r,) (all False when None).

    On or inside a quadrilateral: within ``tolerance`` of the inner side of each of its edges, and within
    ``tolerance`` of its bounding box (without the box a thin quadrilateral's widened corners would reach
    far beyond it). Each hit's answer depends on that hit alone, whatever else is asked with it.
    ``groups``: None, or ((r,) int, (g + 1,) int) the group of each hit (below g) and where each group's
    quadrilaterals start (group i: ``starts[i]:starts[i + 1]``, ascending): a hit is then tested against
    its group's quadrilaterals only (several questions in one call).
    """
    if isinstance(hits, tuple):
        x, y = hits
    else:
        hits = np.asarray(hits, dtype=np.float64)
        x, y = hits[:, 0], hits[:, 1]
    inside = np.zeros(len(x), bool)
    nearer = inside.copy()
    if not len(x) or not len(silhouettes):
        return inside, nearer
    lo, hi = silhouettes.lo - tolerance, silhouettes.hi + tolerance
    if groups is None:
        pair_hit, pair_quad = _box_pairs(x, y, lo, hi)
    else:
        pair_hit, pair_quad = _group_pairs(x, y, lo, hi, *groups)
    if not pair_hit.size:
        return inside, nearer
    # (4, k): each pair's distances inside its quadrilateral's four edges, element by element (the same
    # for a hit however many others are asked with it); take, as numpy's fancy indexing of a 2-D array is
    # several times slower
    at_x, at_y = x[pair_hit], y[pair_hit]
    margins = (
        at_x * silhouettes.normal_x.take(pair_quad, axis=1)
        + at_y * silhouettes.normal_y.take(pair_quad, axis=1)
        - silhouettes.offsets.take(pair_quad, axis=1)
    )
    within = margins.min(axis=0) >= -tolerance
    inside[pair_hit[within]] = True
    if nearer_than is not None:
        nearer_pair = within & (silhouettes.depth[pair_quad] > np.asarray(nearer_than)[pair_hit])
        nearer[pair_hit[nearer_pair]] = True
    return inside, nearer


def _group_pairs(x, y, lo, hi, hit_group, starts) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_box_pairs` of hits and boxes of the same group: ``hit_group`` (r,) int, below g; the boxes
    of group i are ``starts[i]:starts[i + 1]`` ((g + 1,) int, ascending).

    Only the hits inside the box around their group's boxes go into the pair test: a part's rays probe
    the whole drawing, another part's silhouette covers a corner of it. Each hit is then paired with its
    group's boxes alone, as an (r, w) matrix of box indices (w: the largest group).
    """
    filled = (starts[1:] > starts[:-1]).nonzero()[0]
    group_lo, group_hi = np.full((2, len(starts) - 1), np.inf), np.full((2, len(starts) - 1), -np.inf)
    # (reduceat over each group's run of boxes: ufunc.at costs several times more)
    group_lo[:, filled] = np.minimum.reduceat(lo, starts.take(filled), axis=1)
    group_hi[:, filled] = np.maximum.reduceat(hi, starts.take(filled), axis=1)
    near_lo, near_hi = group_lo.take(hit_group, axis=1), group_hi.take(hit_group, axis=1)
    near = ((x >= near_lo[0]) & (x <= near_hi[0]) & (y >= near_lo[1]) & (y <= near_hi[1])).nonzero()[0]
    if not near.size:
        return near, near
    group = hit_group.take(near)
    first = starts.take(group)
    count = starts.take(group + 1) - first
    offset = np.arange(count.max())
    box = first[:, None] + offset  # (r, w); past a group's last box only where masked off by ``count``
    column = y.take(near)[:, None]
    # (take with clip: the masked indices past the last box stay in range)
    pair = (
        (
            (offset < count[:, None])
            & (column >= lo[1].take(box, mode="clip"))
            & (column <= hi[1].take(box, mode="clip"))
        )
        .ravel()
        .nonzero()[0]
    )
    pair_hit, pair_box = near.take(pair // len(offset)), box.ravel().take(pair)
    at = x.take(pair_hit)
    keep = (at >= lo[0].take(pair_box)) & (at <= hi[0].take(pair_box))
    return pair_hit[keep], pair_box[keep]


def _box_pairs(x, y, lo, hi) -> tuple[np.ndarray, np.ndarray]:
    """The (hit, box) index pairs, each (k,) int in flat order, of the (r,) points ``x``, ``y`` inside the
    m boxes ``lo`` to ``hi`` ((2, m) corners).

    y is tested first on the whole (r, m) matrix and x on the pairs that pass: a part's
    quadrilaterals are mostly short in y (limbs and trunks run down the drawing), so few pass. Where more
    than a quarter do (a part lying across), x is tested on the whole matrix as well.
    """
    column = y[:, None]
    near = (column >= lo[1]) & (column <= hi[1])
    # (flat indices: nonzero of a 2-D mask costs several times as much)
    pair = near.ravel().nonzero()[0]
    if 4 * len(pair) > near.size:
        column = x[:, None]
        near &= (column >= lo[0]) & (column <= hi[0])
        return np.divmod(near.ravel().nonzero()[0], lo.shape[1])
    pair_hit, pair_quad = np.divmod(pair, lo.shape[1])
    at = x[pair_hit]
    keep = (at >= lo[0][pair_quad]) & (at <= hi[0][pair_quad])
    return pair_hit[keep], pair_quad[keep]


def twins(origins, widths, *, distance_px: float, width_ratio: float, among=None) -> np.ndarray:
    """Which parts are twins in a view (see the module).

    Parameters
    ----------
    origins : (c, s, 2) float, projected skeleton samples in this view
    widths : (c,) float, each part's width in the other view (NaN if unknown)
    distance_px : every sample of each part lies this close to the other's projected skeleton
    width_ratio : the larger width is at most this times the smaller
    among : (c,) bool or None, only pairs with at least one of these parts are tested (others: False)

    Returns
    -------
    twin : (c, c) bool, symmetric, False on the diagonal
    """
    origins = np.asarray(origins, dtype=np.float64)
    c, s = origins.shape[:2]
    twin = np.zeros((c, c), bool)
    if c < 2 or s < 2:
        return twin
    p, q = _pairs(c)
    if among is not None:
        among = np.asarray(among, bool)
        tested = among[p] | among[q]
        p, q = p[tested], q[tested]
    w = np.asarray(widths, dtype=np.float64)
    # (take: numpy's fancy indexing copies rows several times slower)
    found = twin_pairs(
        origins.take(p, axis=0), w[p], origins.take(q, axis=0), w[q], distance_px=distance_px, width_ratio=width_ratio
    )
    twin[p[found], q[found]] = True
    return twin | twin.T


def twin_pairs(origins_a, widths_a, origins_b, widths_b, *, distance_px: float, width_ratio: float) -> np.ndarray:
    """(k,) bool: whether the parts of k pairs are twins (:func:`twins`); origins (k, s, 2), widths (k,)."""
    ratio = np.maximum(widths_a, widths_b) / np.maximum(np.minimum(widths_a, widths_b), 1e-12)
    limit = distance_px * distance_px
    # cheap test first: the two skeletons' ends coincide (in either order)
    ends_a, ends_b = origins_a.take([0, -1], axis=1), origins_b.take([0, -1], axis=1)
    ends = np.minimum(_squared(ends_a - ends_b).max(axis=-1), _squared(ends_a - ends_b[:, ::-1]).max(axis=-1))
    twin = (ends <= limit) & (ratio <= width_ratio)
    # a sample's distance to the other polyline is at most its distance to the other's sample of the same
    # index (or, for skeletons drawn the other way round, of the mirrored index): skeletons that run
    # together sample by sample (a symmetric pair seen from the side) are twins without the polyline test
    tested = twin.nonzero()[0]
    if not tested.size:  # (most pairs: their ends lie apart)
        return twin
    a, b = origins_a.take(tested, axis=0), origins_b.take(tested, axis=0)
    close = np.minimum(_squared(a - b).max(axis=-1), _squared(a - b[:, ::-1]).max(axis=-1)) <= limit
    for k in tested[~close]:
        a, b = origins_a[k], origins_b[k]
        twin[k] = max(_farthest(a, b), _farthest(b, a)) <= distance_px
    return twin


@lru_cache(maxsize=64)
def _pairs(c: int) -> tuple[np.ndarray, np.ndarray]:
    """The (p, q) index pairs p < q of c items, each (c (c - 1) / 2,) int (read-only, shared)."""
    p, q = np.triu_indices(c, 1)
    p.flags.writeable = q.flags.writeable = False
    return p, q


def _squared(vectors: np.ndarray) -> np.ndarray:
    """(...) squared lengths of (..., 2) vectors."""
    return vectors[..., 0] ** 2 + vectors[..., 1] ** 2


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
