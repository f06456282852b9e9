"""Part skeletons: 3D key points from the two alignment strokes, sampled curves and their frames."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from itertools import accumulate

import numpy as np

from ..config import TOLERANCES, Resolution, Tolerances
from ..geometry.cameras import StereoPair
from ..geometry.curves import SkeletonCurves, remove_coincident, rotation_minimizing_frames
from ..geometry.vectors import cross
from .cross_sections import pole_directions


@dataclass
class Skeletons:
    """The sampled skeletons of c parts, s samples each, stacked for vectorised work.

    Attributes
    ----------
    names : (c,) part names
    key_points : list of (n_i, 3) float, the 3D key points of each part
    t : (s,) float, arc-length fractions of the samples
    positions, tangents, normals, binormals : (c, s, 3) float, samples and rotation-minimising frames
    m_front, m_side : (c, s, 3) float, the section directions each view measures (see cross_sections)
    lengths : (c,) float, skeleton lengths (world units)
    warnings : messages naming the part, for skeletons that needed a fallback
    """

    names: list[str]
    key_points: list[np.ndarray]
    t: np.ndarray
    positions: np.ndarray
    tangents: np.ndarray
    normals: np.ndarray
    binormals: np.ndarray
    m_front: np.ndarray
    m_side: np.ndarray
    lengths: np.ndarray
    warnings: list[str] = field(default_factory=list)

    @cached_property
    def axes(self) -> tuple[np.ndarray, np.ndarray]:
        """The sections' ellipse axes: ``(e1, e2)``, (c, s, 3) unit each, ``e1 = m_front``, ``e2 = tangent x e1``
        (see :mod:`~ortho_widgets.base_mesh.cross_sections`)."""
        return self.m_front, cross(self.tangents, self.m_front)


def _through_stalls(tangents: np.ndarray) -> np.ndarray:
    """(c, s, 3) unit tangents with the zero ones (a skeleton that stops and turns back at a key point, whose
    neighbours coincide) replaced by the nearest sample's before them, else after them."""
    stalled = np.einsum("csk,csk->cs", tangents, tangents) < 0.25
    if not stalled.any():
        return tangents
    index = np.arange(tangents.shape[1])
    before = np.maximum.accumulate(np.where(stalled, -1, index), axis=1)
    after = np.minimum.accumulate(np.where(stalled, len(index), index)[:, ::-1], axis=1)[:, ::-1]
    source = np.where(before >= 0, before, after)
    return np.take_along_axis(tangents, source[:, :, None], axis=1)


def _all_key_points(parts, cameras: StereoPair) -> list:
    """Every part's (n_i, 3) world key points, triangulated in one call."""
    if not parts:
        return []
    counts = [len(part.alignment["front"]) for part in parts]
    front = np.concatenate([part.alignment["front"] for part in parts])
    side = np.concatenate([part.alignment["side"] for part in parts])
    points, _ = cameras.triangulate(front, side)
    ends = list(accumulate(counts))  # (slices: np.split costs several times as much)
    return [points[end - count : end] for count, end in zip(counts, ends, strict=True)]


def part_key_points(part, cameras: StereoPair) -> np.ndarray:
    """(n, 3) world key points of a part: X from the front view, Z from the side, Y their mean."""
    points, _ = cameras.triangulate(part.alignment["front"], part.alignment["side"])
    return points


@lru_cache(maxsize=16)
def sample_fractions(samples: int) -> np.ndarray:
    """(samples,) the arc-length fractions of the skeleton samples, ``np.linspace(0, 1, samples)`` (read-only:
    shared between calls)."""
    t = np.linspace(0.0, 1.0, samples)
    t.setflags(write=False)
    return t


def sample_skeletons(
    parts,
    cameras: StereoPair,
    resolution: Resolution = Resolution(),
    tolerances: Tolerances = TOLERANCES,
    *,
    box=None,
) -> Skeletons:
    """Sample every part's skeleton curve by arc length and give it a rotation-minimising frame.

    A part whose key points all coincide gets a short vertical skeleton through the point (the
    boundary search then sizes it from the drawing) and a warning naming it; ``box`` (low, high), the
    world box the images span (:meth:`~ortho_widgets.geometry.cameras.StereoPair.image_box`), keeps that
    skeleton inside the images when the point lies near their top or bottom edge.
    """
    t = sample_fractions(resolution.samples)
    tolerance = tolerances.coincident_px / cameras.front.pixels_per_unit
    names = [part.name for part in parts]
    key_points = _all_key_points(parts, cameras)
    point_sets, warnings = [], []
    for part, points in zip(parts, key_points, strict=True):
        distinct = remove_coincident(points, tolerance)
        if len(distinct) < 2:
            half = 10.0 / cameras.front.pixels_per_unit
            distinct = points[:1] + np.array([[0.0, -half, 0.0], [0.0, half, 0.0]])
            if box is not None and box[1][1] - box[0][1] > 2.0 * half:
                # moved along Y, whole, so that neither end passes the images' top or bottom
                ys = distinct[:, 1]
                distinct[:, 1] += max(box[0][1] - ys.min(), 0.0) + min(box[1][1] - ys.max(), 0.0)
            warnings.append(f"part {part.name!r}: its key points coincide; built around a short vertical skeleton")
        elif len(distinct) < len(points):
            warnings.append(f"part {part.name!r}: {len(points) - len(distinct)} coincident key point(s) ignored")
        point_sets.append(distinct)
    if point_sets:
        curves = SkeletonCurves(point_sets)
        positions, tangents = curves.evaluate(t)
        tangents = _through_stalls(tangents)
        lengths = curves.lengths
    else:
        positions = tangents = np.zeros((0, len(t), 3))
        lengths = np.zeros(0)
    m_front, m_side = pole_directions(tangents)
    if len(names):
        normals, binormals = rotation_minimizing_frames(tangents, m_front[:, 0])
    else:
        normals = binormals = np.zeros_like(positions)
    return Skeletons(
        names,
        key_points,
        t,
        positions,
        tangents,
        normals,
        binormals,
        m_front,
        m_side,
        np.asarray(lengths, dtype=np.float64),
        warnings,
    )
