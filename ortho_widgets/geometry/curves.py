"""Skeleton curves: the cubic Hermite (Catmull-Rom) curve through key points, arc-length sampling, frames."""

from __future__ import annotations

import numpy as np

from .vectors import cross, norm

#: key points closer than this (world units, relative to the curve's extent) count as coincident
COINCIDENT = 1e-9


def remove_coincident(points: np.ndarray, tolerance: float) -> np.ndarray:
    """(n, d) points -> (m, d): consecutive duplicates (closer than ``tolerance``) dropped, order kept."""
    points = np.asarray(points, dtype=np.float64)
    if len(points) < 2:
        return points
    step = norm(points[1:] - points[:-1], axis=1)  # (np.diff's arithmetic, without its wrapper)
    keep = np.concatenate(([True], step > tolerance))
    return points[keep]


def catmull_rom_tangents(points: np.ndarray, knots: np.ndarray) -> np.ndarray:
    """Tangents (n, d) of the Catmull-Rom spline through (n, d) ``points`` at chord-length ``knots`` (n,).

    Each tangent is the derivative of the parabola through the key point and its neighbours (Bessel
    tangents: the non-uniform Catmull-Rom rule); at the ends the parabola through the last three key
    points, so a skeleton clicked along an arc leaves its ends along the arc. Per unit of ``knots``.
    """
    h = (knots[1:] - knots[:-1])[:, None]  # (np.diff's arithmetic, without its wrapper)
    slope = (points[1:] - points[:-1]) / h
    if len(points) == 2:
        return np.concatenate((slope, slope))
    tangents = np.empty_like(points)
    tangents[1:-1] = (h[1:] * slope[:-1] + h[:-1] * slope[1:]) / (h[:-1] + h[1:])
    # both ends at once: the end segment (first, last) and its neighbour (second, second to last)
    end, inner = h.take(_ENDS, axis=0), h.take(_INNER, axis=0)
    end_slope, inner_slope = slope.take(_ENDS, axis=0), slope.take(_INNER, axis=0)
    tangents[_ENDS] = end_slope * (2 * end + inner) / (end + inner) - inner_slope * end / (end + inner)
    return tangents


#: the end segments' rows and their neighbours' (for :func:`catmull_rom_tangents`)
_ENDS, _INNER = np.array([0, -1]), np.array([1, -2])


def hermite_weights(s: np.ndarray):
    """The cubic Hermite basis at (m,) local parameters ``s``: the weights of p0, m0, p1, m1 in the position,
    then in the derivative (per unit of ``s``); eight (m, 1) float arrays."""
    s = s[:, None]
    s2, s3 = s * s, s * s * s
    position = (2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, -2 * s3 + 3 * s2, s3 - s2)
    derivative = (6 * s2 - 6 * s, 3 * s2 - 4 * s + 1, -6 * s2 + 6 * s, 3 * s2 - 2 * s)
    return position + derivative


def _combine(weights, p0, p1, m0, m1):
    """``w0 p0 + w1 m0 + w2 p1 + w3 m1`` for the four ``weights`` (broadcasting)."""
    return weights[0] * p0 + weights[1] * m0 + weights[2] * p1 + weights[3] * m1


def hermite_segments(p0, p1, m0, m1, h, s):
    """The cubic Hermite basis on segments: positions and derivatives at local parameters ``s``.

    Parameters
    ----------
    p0, p1 : (m, d) float, each sample's segment ends
    m0, m1 : (m, d) float, the end tangents scaled to the segment (tangent per knot unit times ``h``)
    h : (m,) float, the segments' knot spans
    s : (m,) float in [0, 1]

    Returns
    -------
    position, derivative : (m, d) float (the derivative per knot unit)
    """
    weights = hermite_weights(s)
    return _combine(weights[:4], p0, p1, m0, m1), _combine(weights[4:], p0, p1, m0, m1) / h[:, None]


class SkeletonCurves:
    """The skeletons s(t), t in [0, 1] by arc length, of several parts: Catmull-Rom curves through their key
    points, tabulated and evaluated together (one vectorised pass for all parts).

    Parameters
    ----------
    point_sets : c arrays of (n_i, d) float, n_i >= 2 distinct consecutive key points each (world units)
    """

    #: dense evaluations per key-point segment used to tabulate arc length
    DENSITY = 24

    def __init__(self, point_sets) -> None:
        sets = [np.asarray(points, dtype=np.float64) for points in point_sets]
        starts, ends, out, into, spans = [], [], [], [], []
        for points in sets:
            if points.ndim != 2 or len(points) < 2:
                raise ValueError(f"a skeleton needs (n >= 2, d) key points, got shape {points.shape}")
            # (np.diff's arithmetic and methods: numpy's Python wrappers cost more than the work here)
            chords = norm(points[1:] - points[:-1], axis=1)
            if (chords <= 0).any():
                raise ValueError("consecutive key points coincide; drop them with remove_coincident() first")
            tangents = catmull_rom_tangents(points, np.concatenate(([0.0], chords.cumsum())))
            starts.append(points[:-1])
            ends.append(points[1:])
            out.append(tangents[:-1] * chords[:, None])
            into.append(tangents[1:] * chords[:, None])
            spans.append(chords)
        self.segments = np.array([len(points) - 1 for points in sets])  # (c,) per curve
        self._first = np.concatenate(([0], self.segments.cumsum()[:-1]))
        n_seg = int(self.segments.sum())
        # (4, segments, d): every segment's p0, p1, m0, m1, for one take of a sample's rows
        self._control = np.empty((4, n_seg, sets[0].shape[1]))
        for row, pieces in enumerate((starts, ends, out, into)):
            np.concatenate(pieces, out=self._control[row])
        self._h = np.concatenate(spans)
        # arc length, tabulated DENSITY times per segment (the basis there made once: _DENSE_WEIGHTS)
        dense = _combine(_DENSE_WEIGHTS, *self._control[:, :, None])  # (segments, D + 1, d)
        steps = norm(dense[:, 1:] - dense[:, :-1], axis=-1)  # (segments, D)
        within = np.zeros((n_seg, len(_DENSE_LOCAL)))
        steps.cumsum(axis=1, out=within[:, 1:])
        curve = np.arange(len(sets)).repeat(self.segments)
        order = np.arange(n_seg) - self._first.repeat(self.segments)  # each segment's place in its curve
        # each curve's arc length summed from its own start, alone: a sum over the batch would round a curve's
        # by the curves before it, and a part would sample differently as other parts are added or removed
        totals = np.zeros((len(sets), int(self.segments.max())))  # (c, most segments) segment lengths, 0-padded
        totals[curve, order] = within[:, -1]
        before = np.zeros_like(totals)
        totals[:, :-1].cumsum(axis=1, out=before[:, 1:])
        arc = before[curve, order][:, None] + within  # (segments, D + 1), from each curve's start
        self.lengths = arc[self._first + self.segments - 1, -1]
        # one sorted table for every curve, (curve index, arc fraction) pairs as complex numbers, which numpy
        # orders lexicographically: exact, where curve index + fraction rounds the fraction to the index's
        # precision (the same part sampled differently at another place in the batch)
        self._fraction = (arc / self.lengths[curve][:, None]).ravel()  # (segments * (D + 1),)
        self._key = np.empty(arc.size, np.complex128)
        self._key.real, self._key.imag = curve.repeat(arc.shape[1]), self._fraction
        #: (c,) each curve's last table entry but one: the start of the interval a fraction of 1 falls in
        self._last = (self._first + self.segments) * arc.shape[1] - 2
        self._arc = arc

    def __len__(self) -> int:
        return len(self.segments)

    def evaluate(self, t):
        """(m,) arc-length fractions -> ((c, m, d) positions, (c, m, d) unit tangents) of every curve."""
        # (np.minimum/np.maximum: ndarray.clip's Python wrapper costs more)
        t = np.minimum(np.maximum(np.asarray(t, dtype=np.float64), 0.0), 1.0)
        c, m = len(self), len(t)
        query = np.empty((c, m), np.complex128)
        query.real, query.imag = np.arange(c)[:, None], t
        # each query's table interval [entry, entry + 1] among its curve's rows (side="right": past the shared
        # entry of two segments' common end, so an interval never spans two segments), in which the arc
        # fraction maps linearly to the segment's local parameter
        entry = np.minimum(self._key.searchsorted(query.ravel(), side="right") - 1, self._last.repeat(m))
        low, high = self._fraction.take(entry), self._fraction.take(entry + 1)
        segment, step = np.divmod(entry, self.DENSITY + 1)
        local = (step + (query.imag.ravel() - low) / (high - low)) / self.DENSITY
        # (rows by take: numpy's fancy indexing of rows is several times slower)
        control = self._control.take(segment, axis=1)
        position, derivative = hermite_segments(*control, self._h.take(segment), local)
        speed = norm(derivative, axis=1, keepdims=True)
        shape = (c, len(t), position.shape[1])
        return position.reshape(shape), (derivative / np.maximum(speed, 1e-300)).reshape(shape)

    def key_point_fractions(self, index: int) -> np.ndarray:
        """(n,) the arc-length fraction t of each key point of curve ``index``."""
        rows = self._arc[self._first[index] : self._first[index] + self.segments[index]]
        return np.concatenate(([0.0], rows[:, -1])) / self.lengths[index]


#: the (D + 1,) local parameters of a segment's arc-length tabulation and their four (D + 1, 1) position weights
#: (made once: np.linspace and the basis cost more than using them)
_DENSE_LOCAL = np.linspace(0.0, 1.0, SkeletonCurves.DENSITY + 1)
_DENSE_WEIGHTS = hermite_weights(_DENSE_LOCAL)[:4]
for _array in (_DENSE_LOCAL, *_DENSE_WEIGHTS):
    _array.setflags(write=False)


class SkeletonCurve:
    """One skeleton s(t), t in [0, 1] by arc length: a Catmull-Rom curve through key points.

    Parameters
    ----------
    points : (n, 3) float, n >= 2 distinct consecutive key points (world units)
    """

    def __init__(self, points) -> None:
        self._curves = SkeletonCurves([points])
        self.length = float(self._curves.lengths[0])

    def evaluate(self, t):
        """(m,) arc-length fractions -> ((m, 3) positions, (m, 3) unit tangents)."""
        position, tangent = self._curves.evaluate(t)
        return position[0], tangent[0]

    def key_point_fractions(self) -> np.ndarray:
        """(n,) the arc-length fraction t of each key point."""
        return self._curves.key_point_fractions(0)


_IDENTITY = np.eye(3)
_IDENTITY.setflags(write=False)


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
    cos = np.add.reduce(a * b, axis=-1)  # (np.sum's work without its wrapper)
    # the skew matrix of a x b (sin(angle) * unit axis): K[i, j] = a_j b_i - a_i b_j, the products' matrix minus
    # its transpose (fewer steps than a cross product and nine components put in place)
    products = a[..., None, :] * b[..., :, None]
    skew = products - products.swapaxes(-1, -2)
    # Rodrigues: R = I + K + K^2 / (1 + cos); antiparallel steps (cos ~ -1) do not occur on sampled curves
    transport = np.empty((c, s, 3, 3))
    transport[:, 0] = _IDENTITY
    np.add(_IDENTITY + skew, (skew @ skew) / np.maximum(1.0 + cos, 1e-12)[..., None, None], out=transport[:, 1:])
    offset = 1
    while offset < s:  # inclusive scan: transport[j] = steps[j-1] @ ... @ steps[0]
        transport[:, offset:] = transport[:, offset:] @ transport[:, :-offset]
        offset *= 2
    normals = transport @ first_normal[:, None, :, None]
    normals = normals[..., 0]
    # re-orthonormalise against round-off
    normals -= np.add.reduce(normals * tangents, axis=-1, keepdims=True) * tangents
    normals /= norm(normals, axis=-1, keepdims=True)
    return normals, cross(tangents, normals)
