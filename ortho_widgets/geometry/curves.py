"""Skeleton curves: the cubic Hermite (Catmull-Rom) curve through key points, arc-length sampling, frames."""

from __future__ import annotations

import numpy as np

from .vectors import cross

#: key points closer than this (world units, relative to the curve's extent) count as coincident
COINCIDENT = 1e-9


def remove_coincident(points: np.ndarray, tolerance: float) -> np.ndarray:
    """(n, d) points -> (m, d): consecutive duplicates (closer than ``tolerance``) dropped, order kept."""
    points = np.asarray(points, dtype=np.float64)
    if len(points) < 2:
        return points
    step = np.linalg.norm(np.diff(points, axis=0), axis=1)
    keep = np.concatenate(([True], step > tolerance))
    return points[keep]


def catmull_rom_tangents(points: np.ndarray, knots: np.ndarray) -> np.ndarray:
    """Tangents (n, d) of the Catmull-Rom spline through (n, d) ``points`` at chord-length ``knots`` (n,).

    Each tangent is the derivative of the parabola through the key point and its neighbours (Bessel
    tangents: the non-uniform Catmull-Rom rule); at the ends the parabola through the last three key
    points, so a skeleton clicked along an arc leaves its ends along the arc. Per unit of ``knots``.
    """
    h = np.diff(knots)[:, None]
    slope = np.diff(points, axis=0) / h
    if len(points) == 2:
        return np.concatenate((slope, slope))
    tangents = np.empty_like(points)
    tangents[1:-1] = (h[1:] * slope[:-1] + h[:-1] * slope[1:]) / (h[:-1] + h[1:])
    tangents[0] = slope[0] * (2 * h[0] + h[1]) / (h[0] + h[1]) - slope[1] * h[0] / (h[0] + h[1])
    tangents[-1] = slope[-1] * (2 * h[-1] + h[-2]) / (h[-2] + h[-1]) - slope[-2] * h[-1] / (h[-2] + h[-1])
    return tangents


def hermite(points: np.ndarray, tangents: np.ndarray, knots: np.ndarray, u: np.ndarray):
    """Evaluate the piecewise cubic Hermite curve and its derivative.

    Parameters
    ----------
    points, tangents : (n, d) float, key points and their tangents (per unit of ``knots``)
    knots : (n,) increasing float
    u : (m,) float in [knots[0], knots[-1]]

    Returns
    -------
    position, derivative : (m, d) float
    """
    segment = np.clip(np.searchsorted(knots, u, side="right") - 1, 0, len(knots) - 2)
    h = (knots[segment + 1] - knots[segment])[:, None]
    s = (u[:, None] - knots[segment][:, None]) / h
    s2, s3 = s * s, s * s * s
    p0, p1 = points[segment], points[segment + 1]
    m0, m1 = tangents[segment] * h, tangents[segment + 1] * h
    position = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * m1
    derivative = (
        (6 * s2 - 6 * s) * p0 + (3 * s2 - 4 * s + 1) * m0 + (-6 * s2 + 6 * s) * p1 + (3 * s2 - 2 * s) * m1
    ) / h
    return position, derivative


class SkeletonCurve:
    """The skeleton s(t), t in [0, 1] by arc length, of a part: a Catmull-Rom curve through its key points.

    Parameters
    ----------
    points : (n, 3) float, n >= 2 distinct consecutive key points (world units)
    """

    #: dense evaluations per key-point segment used to tabulate arc length
    DENSITY = 24

    def __init__(self, points) -> None:
        points = np.asarray(points, dtype=np.float64)
        if points.ndim != 2 or len(points) < 2:
            raise ValueError(f"a skeleton needs (n >= 2, d) key points, got shape {points.shape}")
        chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
        if np.any(chords <= 0):
            raise ValueError("consecutive key points coincide; drop them with remove_coincident() first")
        self.points = points
        self.knots = np.concatenate(([0.0], np.cumsum(chords)))
        self.tangents = catmull_rom_tangents(points, self.knots)
        u = np.linspace(0.0, self.knots[-1], self.DENSITY * (len(points) - 1) + 1)
        dense, _ = hermite(self.points, self.tangents, self.knots, u)
        arc = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))))
        self._u_table, self._arc_table = u, arc
        self.length = float(arc[-1])

    def parameter(self, t) -> np.ndarray:
        """(m,) arc-length fractions t in [0, 1] -> (m,) curve parameters u."""
        return np.interp(np.asarray(t, dtype=np.float64) * self.length, self._arc_table, self._u_table)

    def evaluate(self, t):
        """(m,) arc-length fractions -> ((m, 3) positions, (m, 3) unit tangents)."""
        position, derivative = hermite(self.points, self.tangents, self.knots, self.parameter(t))
        norm = np.linalg.norm(derivative, axis=1, keepdims=True)
        return position, derivative / np.maximum(norm, 1e-300)

    def key_point_fractions(self) -> np.ndarray:
        """(n,) the arc-length fraction t of each key point."""
        return np.interp(self.knots, self._u_table, self._arc_table) / self.length


def rotation_minimizing_frames(tangents: np.ndarray, first_normal: np.ndarray):
    """Rotation-minimising frames along sampled curves, by discrete parallel transport.

    Each step rotates the frame by the smallest rotation that takes one sample's tangent to the next
    (no spin about the tangent: the frame does not twist, and does not flip on curved skeletons). The
    step rotations are composed with a parallel prefix product, so the work is vectorised over curves
    and samples (log2(s) batched matrix products).

    Parameters
    ----------
    tangents : (c, s, 3) float, unit tangents of c curves with s samples
    first_normal : (c, 3) float, unit normals perpendicular to ``tangents[:, 0]``

    Returns
    -------
    normals, binormals : (c, s, 3) float, with ``binormal = tangent x normal``
    """
    c, s, _ = tangents.shape
    a, b = tangents[:, :-1], tangents[:, 1:]
    axis = cross(a, b)  # sin(angle) * unit axis
    cos = np.sum(a * b, axis=-1)
    zero = np.zeros_like(cos)
    skew = np.stack(
        (
            zero,
            -axis[..., 2],
            axis[..., 1],
            axis[..., 2],
            zero,
            -axis[..., 0],
            -axis[..., 1],
            axis[..., 0],
            zero,
        ),
        axis=-1,
    ).reshape(c, s - 1, 3, 3)
    # Rodrigues: R = I + K + K^2 / (1 + cos); antiparallel steps (cos ~ -1) do not occur on sampled curves
    steps = np.eye(3) + skew + (skew @ skew) / np.maximum(1.0 + cos, 1e-12)[..., None, None]
    transport = np.concatenate((np.broadcast_to(np.eye(3), (c, 1, 3, 3)), steps), axis=1)
    offset = 1
    while offset < s:  # inclusive scan: transport[j] = steps[j-1] @ ... @ steps[0]
        transport[:, offset:] = transport[:, offset:] @ transport[:, :-offset]
        offset *= 2
    normals = transport @ first_normal[:, None, :, None]
    normals = normals[..., 0]
    # re-orthonormalise against round-off
    normals -= np.sum(normals * tangents, axis=-1, keepdims=True) * tangents
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    return normals, cross(tangents, normals)
