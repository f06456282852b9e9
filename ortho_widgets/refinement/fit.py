"""The paper's Eq. 5: each part's section semi-axes refined so its reprojected contours lie on its boundaries.

Eq. 5 chooses the boundaries B that minimise the distance ``D(E, b(t)_k)`` of every boundary point to
the edges and annotations (Eq. 3's distance). The refined search (:mod:`.search`) has put each boundary
sample on its edge, mark or addition stroke; what is left is to make the mesh's contour pass through
them. For skeleton sample i, view v and side k, the contour of the section ellipse seen by v lies at
the ellipse's support along ±m_v:

* front: ``a+`` or ``a-`` (the front view measures the section axis e1 = m_front directly);
* side: ``sqrt(a^2 cos^2 + b^2 sin^2)`` with ``cos = m_side . e1``, ``sin = m_side . e2`` and the a and b
  of the quadrant that faces the ray (as in :func:`~ortho_widgets.base_mesh.cross_sections.quadrant_radii`).

The objective, in pixels squared, is

    sum_{v,i,k} w_{v,i,k} (k_v (support_{v,i,k}(r) - d_{v,i,k}))^2 + smoothing * |D2 c|^2 + prior * |r - r0|^2

over the semi-axes r = B c, cubic B-splines along the skeleton (:mod:`.sections`); w weighs edges and
marks by ``weight_edge``, addition strokes by ``weight_addition``, and samples with no boundary (hidden,
interpolated, fallback) by 0, so that the spline interpolates them; r0 are the base mesh's semi-axes.
A sample hidden behind nearer parts is free only beyond the first occluder its ray met (the paper
before it showed no line): where the fitted contour comes nearer, the occluder becomes its target.
It is solved by Gauss-Newton sweeps: the side support is linearised about the current semi-axes, and
the four semi-axes of every part are then one batch of independent linear P-spline fits (one sweep
when every side ray is perpendicular to e1, as for a part in the image plane of the front view).
"""

from __future__ import annotations

import numpy as np

from ..base_mesh.boundaries import Source, ViewBoundaries
from ..geometry.cameras import VIEW_NAMES
from ..geometry.vectors import dot
from .sections import spline_basis
from .settings import RefinementSettings

#: a linearised side support whose derivative is below this gives no information on that semi-axis
_FLAT = 1e-6
#: |m_side . e1| above which a part's a and b semi-axes are fitted together (a^2 cos^2 > 0.04 % of the support)
_COUPLED = 0.02


def sample_weights(vb: ViewBoundaries, settings: RefinementSettings) -> np.ndarray:
    """(c, s, 2) least-squares weights of one view's boundary samples (pixel units: times pixels_per_unit^2)."""
    weight = np.where(vb.source == Source.ADDITION, settings.weight_addition, settings.weight_edge)
    weight = np.where(np.isfinite(vb.distance), weight, 0.0)
    return weight * vb.pixels_per_unit[..., None] ** 2


def _quadrant_indices(cos, sin):
    """(c, s, 2) indices into (a+, a-, b+, b-) of the a and the b each side ray of the side view faces."""
    a_index = np.stack((np.where(cos >= 0, 0, 1), np.where(cos >= 0, 1, 0)), axis=-1)
    b_index = np.stack((np.where(sin >= 0, 2, 3), np.where(sin >= 0, 3, 2)), axis=-1)
    return a_index, b_index


def _hidden_floor(vb: ViewBoundaries) -> np.ndarray:
    """(c, s, 2) world-unit lower bounds on the boundary samples of a view hidden behind nearer parts.

    Between a visible skeleton sample and the first occluder its ray meets, the ray crossed the part's
    own paper without a line: the hidden boundary lies at least that far (:attr:`ViewBoundaries.hidden`).
    NaN where no bound applies (a boundary was found, or the skeleton itself is covered).
    """
    c, s = vb.distance.shape[:2]
    if vb.hidden is None:
        return np.full((c, s, 2), np.nan)
    return np.where(np.isfinite(vb.distance), np.nan, vb.hidden[..., 0]) / vb.pixels_per_unit[..., None]


def fit_radii(
    skeletons, boundaries: dict, radii, *, scale: float, floor: float, settings: RefinementSettings
) -> np.ndarray:
    """Refine the sections' semi-axes by Eq. 5 (see the module).

    Parameters
    ----------
    skeletons : :class:`~ortho_widgets.base_mesh.skeletons.Skeletons` (c parts, s samples)
    boundaries : view name -> :class:`ViewBoundaries`, the chosen boundary samples
    radii : (c, s, 4) float, the base mesh's semi-axes a+, a-, b+, b- (world units): the prior
    scale : pixels per world unit, for the penalty and the prior
    floor : the smallest semi-axis (world units)

    Returns
    -------
    radii : (c, s, 4) float, refined
    """
    radii = np.asarray(radii, dtype=np.float64)
    c, s, _ = radii.shape
    if c == 0:
        return radii.copy()
    basis = spline_basis(s)
    e1, e2 = skeletons.axes
    cos, sin = dot(skeletons.m_side, e1), dot(skeletons.m_side, e2)
    a_index, b_index = _quadrant_indices(cos, sin)
    front, side = boundaries["front"], boundaries["side"]
    target = {"front": np.nan_to_num(front.world()), "side": np.nan_to_num(side.world())}
    weight = {"front": sample_weights(front, settings), "side": sample_weights(side, settings)}
    floors = {"front": _hidden_floor(front), "side": _hidden_floor(side)}
    floor_weight = {view: settings.weight_edge * boundaries[view].pixels_per_unit[..., None] ** 2 for view in floors}
    prior_w = settings.prior_weight * scale**2
    hold_w = settings.end_hold * scale**2
    smoothing = settings.smoothing * scale**2
    take = np.take_along_axis

    def contours(current):
        """(c, s, 2) per view: where the section's contour lies along ±m_v (world units)."""
        a, b = take(current, a_index, axis=-1), take(current, b_index, axis=-1)
        return {"front": current[..., :2], "side": np.hypot(a * cos[..., None], b * sin[..., None])}

    def sweep(current, parts):
        """One Gauss-Newton sweep: the side support linearised, then a batch of P-spline fits."""
        front_w, front_d = weight["front"][parts], target["front"][parts]
        weights = np.concatenate((front_w, np.zeros_like(front_w)), axis=-1) + prior_w  # (p, s, 4)
        values = np.concatenate((front_w * front_d, np.zeros_like(front_w)), axis=-1) + prior_w * radii[parts]
        a, b = take(current[parts], a_index[parts], axis=-1), take(current[parts], b_index[parts], axis=-1)
        cos_p, sin_p = cos[parts][..., None], sin[parts][..., None]
        support = np.maximum(np.hypot(a * cos_p, b * sin_p), 1e-12)
        side_w, side_d = weight["side"][parts], target["side"][parts]
        # each side sample informs the a and the b of the quadrant it faces (the two sides of a sample face
        # different quadrants: a+ and a-, b+ and b-)
        gain_w, gain_v = np.zeros_like(weights), np.zeros_like(values)
        for own, factor, index in ((a, cos_p, a_index[parts]), (b, sin_p, b_index[parts])):
            slope = own * factor**2 / support
            informative = np.abs(slope) > _FLAT
            w = np.where(informative, side_w * slope**2, 0.0)
            z = own + (side_d - support) / np.where(informative, slope, 1.0)
            np.put_along_axis(gain_w, index, w, axis=-1)
            np.put_along_axis(gain_v, index, w * z, axis=-1)
        weights += gain_w
        values += gain_v
        # past a profile's first and last measured sample (a tip whose ray starts on the outline, a cap)
        # the section holds on to the base mesh's value instead of following the spline's trend
        measured = weights > 2.0 * prior_w
        index = np.arange(s)[None, :, None]
        first = np.where(measured.any(axis=1), np.argmax(measured, axis=1), 0)[:, None, :]
        last = np.where(measured.any(axis=1), s - 1 - np.argmax(measured[:, ::-1], axis=1), s - 1)[:, None, :]
        hold = ((index < first) | (index > last)) * hold_w
        values = values + hold * radii[parts]
        weights = weights + hold
        profiles = (values / weights).transpose(0, 2, 1).reshape(-1, s)
        fitted = basis.evaluate(basis.fit(profiles, weights.transpose(0, 2, 1).reshape(-1, s), smoothing))
        current[parts] = np.maximum(fitted.reshape(len(parts), 4, s).transpose(0, 2, 1), floor)

    current = radii.copy()
    # where every side ray is (nearly) perpendicular to e1 the a and b problems are independent and one
    # sweep solves them; later sweeps refit the parts where they are coupled, or where a hidden sample's
    # contour came nearer than its first occluder (that sample then gets the occluder as its target)
    coupled = np.abs(cos).max(axis=1) > _COUPLED
    parts = np.arange(c)
    for _ in range(settings.fit_sweeps):
        sweep(current, parts)
        active = np.zeros(c, bool)
        for view, contour in contours(current).items():
            violated = contour < floors[view] - 0.5 / scale
            target[view] = np.where(violated, floors[view], target[view])
            weight[view] = np.where(violated, floor_weight[view], weight[view])
            active |= violated.any(axis=(1, 2))
        parts = np.flatnonzero(coupled | active)
        if not parts.size:
            break
    return current


def contour_residuals(skeletons, boundaries: dict, meshes, ring: int) -> dict:
    """Eq. 5's residual after meshing: how far each part's contours lie from its boundary samples.

    For each skeleton sample the mesh's ring of vertices is projected on ±m_v, the directions each view
    measures; its extreme is where the contour passes in that view. Compared with the boundary samples
    that have a boundary (edges, marks, additions), in pixels.

    Parameters
    ----------
    skeletons : the c parts' skeletons (s samples); boundaries : view name -> :class:`ViewBoundaries`
    meshes : c meshes whose first ``s * ring`` vertices are the swept rings (sample-major)
    ring : vertices per ring

    Returns
    -------
    fit : part name -> {view: root-mean-square distance in pixels (NaN where the view has no boundary)}
    """
    c, s = skeletons.positions.shape[:2]
    if c == 0:
        return {}
    offsets = np.stack([np.asarray(m.vertices[: s * ring]).reshape(s, ring, 3) for m in meshes])
    offsets = offsets - skeletons.positions[:, :, None, :]
    rms = {}
    for view in VIEW_NAMES:
        vb = boundaries[view]
        along = np.einsum("csrj,csj->csr", offsets, getattr(skeletons, f"m_{view}"))
        contour = np.stack((along.max(axis=-1), -along.min(axis=-1)), axis=-1) * vb.pixels_per_unit[..., None]
        error = (contour - vb.distance) ** 2
        found = np.isfinite(error)
        count = found.sum(axis=(1, 2))
        total = np.where(found, error, 0.0).sum(axis=(1, 2))
        rms[view] = np.sqrt(np.divide(total, count, out=np.full(c, np.nan), where=count > 0))
    return {name: {view: float(rms[view][i]) for view in VIEW_NAMES} for i, name in enumerate(skeletons.names)}
