"""Addition strokes: boundaries the user draws for a part, replacing the drawing's edges where they lie.

The paper's addition annotations "define boundaries for cross-sections along a skeleton curve"
(section "Local refinement"). The spec makes it precise: where an addition stroke lies on one side of
the skeleton, over the stretch of skeleton it spans, it replaces the image's edges on that side;
elsewhere the edges serve. So each stroke point is given to its nearest skeleton sample and to the
side of the skeleton it lies on; on each side the samples between the first and last such sample are
the stroke's stretch. There the boundary ray of each sample is intersected with the stroke; a crossing
counts when it lies beside its own sample (its nearest sample is within ``addition_window``), which
keeps a ray from picking up a far part of a curved stroke. A sample of the stretch whose ray misses the
stroke is left to the interpolation: the stroke said that the edges there are not the boundary. The
stroke may be drawn in either direction, cross the skeleton's ends (wrap around a tip: both sides then
get their stretch) and have any number of points from 2.

Pixel ``(x, y)``: x right, y down.
"""

from __future__ import annotations

import numpy as np

from ..base_mesh.boundaries import CODE, ray_polyline_hits


def _nearest_sample(points: np.ndarray, origins: np.ndarray) -> np.ndarray:
    """(n,) index of the nearest of (s, 2) ``origins`` for each of (n, 2) ``points``."""
    gap = points[:, None, :] - origins[None, :, :]
    return np.argmin(np.einsum("nsj,nsj->ns", gap, gap), axis=1)


def apply_additions(strokes, origins, directions, distance, source, *, window: int) -> int:
    """Replace one part's boundary in one view by its addition strokes, in place.

    Parameters
    ----------
    strokes : the part's addition strokes in this view: (n, 2) float pixel points each, n >= 2
    origins : (s, 2) float, pixels of the skeleton samples
    directions : (s, 2) float, unit pixel directions of +m (side 0; side 1 is -m)
    distance : (s, 2) float, pixels from the skeleton to the boundary; updated in place
    source : (s, 2) int8 :class:`~ortho_widgets.base_mesh.boundaries.Source` codes; updated in place
    window : samples: how far from its own sample a ray's crossing may project

    Returns
    -------
    count : the number of boundary samples now taken from a stroke
    """
    origins = np.asarray(origins, dtype=np.float64)
    directions = np.asarray(directions, dtype=np.float64)
    for stroke in strokes:
        points = np.asarray(stroke, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 2 or len(points) < 2:
            raise ValueError(f"an addition stroke must be (n >= 2, 2) pixel points, got shape {points.shape}")
        nearest = _nearest_sample(points, origins)
        lateral = np.einsum("nj,nj->n", points - origins[nearest], directions[nearest])
        for side, sign in ((0, 1.0), (1, -1.0)):
            on_side = nearest[(lateral >= 0) if side == 0 else (lateral < 0)]
            if not on_side.size:
                continue
            span = np.arange(on_side.min(), on_side.max() + 1)
            rays = sign * directions[span]
            along = ray_polyline_hits(origins[span], rays, points)
            crossing = origins[span] + np.nan_to_num(along)[:, None] * rays
            beside = np.abs(_nearest_sample(crossing, origins) - span) <= window
            found = np.isfinite(along) & beside
            earlier = source[span, side] == CODE.ADDITION
            # several strokes on one side: the nearest crossing wins
            take = found & (~earlier | (along < np.where(earlier, distance[span, side], np.inf)))
            distance[span[take], side] = along[take]
            source[span[take], side] = CODE.ADDITION
            missed = ~found & ~earlier
            distance[span[missed], side] = np.nan
            source[span[missed], side] = CODE.INTERPOLATED
    return int(np.count_nonzero(source == CODE.ADDITION))
