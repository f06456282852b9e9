"""Cross-sections of a generalized cylinder: pole directions, asymmetric ellipses, rings of vertices.

A cross-section at skeleton sample s(t) lies in the plane perpendicular to the tangent T. Each view
measures the cross-section's extent along the one in-plane direction it sees edge-on,
``m_view = T x (the view's axis: front Z, side X)``: the image perpendicular of the projected skeleton. The two pairs of
measurements are the (up to) four poles of the paper's cross-section ellipse (Section "Cross-section
modeling"); each quadrant gets its own semi-axes, so a part need not be centred on its skeleton.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..geometry.vectors import cross, dot, stack_last, unit

#: below this |T x view axis| a view sees the skeleton end-on and measures T x (the other axis)
END_ON = 0.25
#: below this |sin| between the two measured directions both views see the same axis: circular section
SAME_AXIS = 0.2
#: from SAME_AXIS up to this |sin| the solved semi-axis b blends into the circle's (:func:`quadrant_radii`)
SOLVED_AXIS = 0.3


def pole_directions(tangents: np.ndarray):
    """The in-plane directions each view measures: ``T x Z`` for the front view, ``T x X`` for the side.

    Parameters
    ----------
    tangents : (..., 3) unit skeleton tangents

    Returns
    -------
    m_front, m_side : (..., 3) unit vectors perpendicular to the tangents
    """
    tx, ty, tz = tangents[..., 0], tangents[..., 1], tangents[..., 2]
    end_on_front, end_on_side = end_on_samples(tangents)
    # unit(T x (0, 0, 1)) = unit((ty, -tx, 0)) and unit(T x (1, 0, 0)) = unit((0, tz, -ty)), per coordinate
    # (the same arithmetic: the zero coordinate adds nothing to the squared length)
    zero = np.zeros(tx.shape)  # (np.zeros_like's Python wrapper costs more)
    front_length, side_length = _length(ty, tx), _length(tz, ty)
    m_front = stack_last((ty / front_length, -tx / front_length, zero))
    m_side = stack_last((zero, tz / side_length, -ty / side_length))
    # a view that looks along the skeleton sees the whole section: it measures the direction
    # perpendicular to the other view's, in the section plane
    if end_on_front.any():
        m_front = np.where(end_on_front[..., None], unit(cross(tangents, m_side)), m_front)
    if end_on_side.any():
        m_side = np.where(end_on_side[..., None], unit(cross(tangents, m_front)), m_side)
    return m_front, m_side


def end_on_samples(tangents: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(...) bool each: the samples the front and the side view see end-on (their projected unit tangent is
    shorter than :data:`END_ON`), from (..., 3) unit ``tangents``."""
    ty = tangents[..., 1]
    return np.hypot(tangents[..., 0], ty) < END_ON, np.hypot(ty, tangents[..., 2]) < END_ON


def _length(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The length :func:`~ortho_widgets.geometry.vectors.unit` divides a vector of coordinates (u, v, 0) or
    (0, u, v) by: its norm, or 1 where it is 0."""
    length = np.sqrt(u * u + v * v)
    return np.where(length > 0, length, 1.0)


def quadrant_radii(front: np.ndarray, side: np.ndarray, e1: np.ndarray, e2: np.ndarray, m_side: np.ndarray):
    """Semi-axes of the asymmetric ellipse through the four poles.

    The front view measures along ``e1 = m_front`` directly. The side view measures the section's
    support (its silhouette distance) along ``m_side``, which need not be perpendicular to ``e1``; for a
    quarter ellipse with semi-axes (a, b) the support along a unit direction u is
    ``sqrt(a^2 (u.e1)^2 + b^2 (u.e2)^2)``, solved here for b. Where the two views measure nearly the same
    direction (``|sin| = |m_side . e2|`` below :data:`SAME_AXIS`) nobody sees e2 and the section is a circle
    (b = the mean a); up to :data:`SOLVED_AXIS` the solved b blends into it, so the section changes
    continuously as a skeleton turns.

    Parameters
    ----------
    front : (..., 2) float, measured distances along +m_front and -m_front (world units)
    side : (..., 2) float, measured distances along +m_side and -m_side
    e1, e2 : (..., 3) unit, the section's axes (e1 = m_front, e2 = tangent x e1)
    m_side : (..., 3) unit

    Returns
    -------
    radii : (..., 4) float: a+ (along +e1), a- (along -e1), b+ (along +e2), b- (along -e2)
    """
    cos = dot(m_side, e1)
    sin = dot(m_side, e2)
    abs_cos, abs_sin = np.abs(cos), np.abs(sin)
    flip = (sin < 0)[..., None]
    # distances measured on the +e2 and -e2 sides of the section, (..., 2) as the pair (b+, b-) is solved
    toward = np.where(flip, side[..., ::-1], side)
    # the +e2-side direction's e1 component (cos, negated where flipped) picks the a it pairs with
    along_plus = (np.where(flip[..., 0], -cos, cos) >= 0)[..., None]
    a_for = np.where(along_plus, front, front[..., ::-1]) * abs_cos[..., None]
    s = np.maximum(abs_sin, 1e-12)[..., None]
    b = np.sqrt(np.maximum(toward**2 - a_for**2, (0.05 * toward) ** 2)) / s
    mean_a = 0.5 * (front[..., 0:1] + front[..., 1:2])
    # the solved b carries the side view's error times 1 / |sin|: between SAME_AXIS and SOLVED_AXIS it blends
    # into the circle's (smoothstep weight), so that a section does not jump when a skeleton turns past SAME_AXIS
    x = np.clip((abs_sin - SAME_AXIS) / (SOLVED_AXIS - SAME_AXIS), 0.0, 1.0)[..., None]
    solved = x * x * (3.0 - 2.0 * x)
    # (where the weight is 0 the solved b is left out whole: it may not be finite there)
    return np.concatenate((front, np.where(solved > 0.0, mean_a + solved * (b - mean_a), mean_a)), axis=-1)


@lru_cache(maxsize=16)
def _ring_directions(ring: int) -> tuple[np.ndarray, np.ndarray]:
    """(ring,) cosines and sines of a ring's vertex angles (read-only: shared between calls)."""
    angles = np.linspace(0.0, 2.0 * np.pi, ring, endpoint=False)
    cos, sin = np.cos(angles), np.sin(angles)
    for array in (cos, sin):
        array.setflags(write=False)
    return cos, sin


def area_scale(ring: int) -> float:
    """How far out of its ellipse a ring's vertices sit, so that the ring encloses the ellipse's area.

    ``ring`` vertices at equal angles of an ellipse's parameter (an affine image of a regular polygon in a
    circle) enclose ``ring sin(2 pi / ring) / (2 pi)`` of its area (0.9936 for 32 vertices), whatever its
    eccentricity; at ``sqrt(2 pi / (ring sin(2 pi / ring)))`` times the ellipse (1.0032 for 32) they enclose
    all of it, outside the curve at the vertices and inside it between them.
    """
    return float(np.sqrt(2.0 * np.pi / (ring * np.sin(2.0 * np.pi / ring))))


def ring_offsets(normals, binormals, e1, e2, radii, ring: int) -> np.ndarray:
    """Vertex offsets of each cross-section ring from its skeleton sample.

    Vertex k sits at parameter ``t = theta_k - phi`` of the asymmetric ellipse (quarter ellipses with the
    semi-axes of their quadrant, joined with matching tangents at the poles), ``a cos t e1 + b sin t e2``,
    where ``theta_k`` are equal angles of the rotation-minimising frame and ``phi`` is e1's angle in it: on a
    circle vertex k stays at frame angle ``theta_k``, so the tube does not twist, and on any ellipse the
    vertices are an affine image of a regular polygon, dense where the curve bends most (equal angles of
    the frame itself cut a flat section's ends off: at b/a = 0.25 turned 0.3 rad from the frame, 6 % of its
    width). Each vertex is then :func:`area_scale` out, so that every ring encloses its ellipse's area.

    Parameters
    ----------
    normals, binormals : (..., 3) unit, the rotation-minimising frame (binormal = tangent x normal)
    e1, e2 : (..., 3) unit, the ellipse axes in the section plane (e2 = tangent x e1)
    radii : (..., 4) float, a+, a-, b+, b-
    ring : number of vertices per cross-section

    Returns
    -------
    offsets : (..., ring, 3) float
    """
    cos, sin = _ring_directions(ring)
    cos_phi, sin_phi = dot(e1, normals), dot(e1, binormals)
    length = np.hypot(cos_phi, sin_phi)
    cos_phi, sin_phi = (cos_phi / length)[..., None], (sin_phi / length)[..., None]
    cos_t = cos_phi * cos + sin_phi * sin  # (..., ring): cos(theta_k - phi)
    sin_t = cos_phi * sin - sin_phi * cos
    radii = radii * area_scale(ring)
    coefficients = np.empty(cos_t.shape + (2,))  # (..., ring, 2): each vertex along e1 and e2
    np.multiply(cos_t, np.where(cos_t >= 0, radii[..., 0:1], radii[..., 1:2]), out=coefficients[..., 0])
    np.multiply(sin_t, np.where(sin_t >= 0, radii[..., 2:3], radii[..., 3:4]), out=coefficients[..., 1])
    return coefficients @ np.stack((e1, e2), axis=-2)
