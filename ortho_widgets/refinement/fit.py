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
Where a view sees a part end-on, the boundary it meets is the outline of the whole part, and d is the
sample's own section's extent within it (:meth:`~ortho_widgets.base_mesh.boundaries.ViewBoundaries.section_extents_px`).
A sample hidden behind nearer parts is free only beyond the first occluder its ray met (the paper
before it showed no line): where the fitted contour comes nearer, the occluder becomes its target.
It is solved by Gauss-Newton sweeps: the side support is linearised about the current semi-axes, each
side sample's residual is shared between its a and its b by their squared slopes (the least-norm step:
fitting them apart, each would otherwise take all of it; the slopes read where neither is shorter than the
target), and the four semi-axes of every part are then
one batch of independent linear P-spline fits (one sweep when every side ray is perpendicular to e1, as
for a part in the image plane of the front view).
"""

from __future__ import annotations

import numpy as np

from ..base_mesh.boundaries import CODE, ViewBoundaries
from ..geometry.cameras import VIEW_NAMES
from ..geometry.vectors import dot
from .sections import spline_basis
from .settings import RefinementSettings

#: a linearised side support whose derivative is below this gives no information on that semi-axis
_FLAT = 1e-6
#: |m_side . e1| above which a part's a and b semi-axes are fitted together (a^2 cos^2 > 0.04 % of the support)
_COUPLED = 0.02


def _view_terms(vb: ViewBoundaries, across: np.ndarray, settings: RefinementSettings):
    """One view's terms of the objective, laid out (c, 2, s) (see :func:`_across`); ``across`` (c, s) world
    units, the sections' extent across this view's rays (:meth:`ViewBoundaries.section_extents_px`).

    Returns ``(target, weight, floor, floor_weight)``: the boundary samples in world units (0 where none),
    their least-squares weights (pixel units: times pixels_per_unit^2), and for samples hidden behind nearer
    parts the world-unit lower bound on the boundary and its weight, or ``(None, None)`` without hidden
    samples. Between a visible skeleton sample and the first occluder its ray meets, the ray crossed the
    part's own paper without a line: the hidden boundary lies at least that far (:attr:`ViewBoundaries.hidden`;
    the floor is NaN where no bound applies: a boundary was found, or the skeleton itself is covered).
    """
    # the section's own extent in each boundary distance (less than it where the part is seen end-on)
    distance = _across(vb.section_extents_px(vb.distance, across))
    pixels_per_unit = vb.pixels_per_unit[:, None, :]
    scale_squared = pixels_per_unit**2
    # a plain int: an IntEnum member in a numpy expression costs several times the comparison
    weight = np.where(_across(vb.source) == CODE.ADDITION, settings.weight_addition, settings.weight_edge)
    weight = np.where(np.isfinite(distance), weight, 0.0) * scale_squared
    target = _nan_to_num(distance / pixels_per_unit)
    if vb.hidden is None:
        return target, weight, None, None
    hidden = _across(vb.section_extents_px(vb.hidden[..., 0], across))
    floor = np.where(np.isfinite(distance), np.nan, hidden) / pixels_per_unit
    return target, weight, floor, settings.weight_edge * scale_squared


def _nan_to_num(values: np.ndarray) -> np.ndarray:
    """``np.nan_to_num(values)`` for float64 (NaN -> 0, ±inf -> ± the largest float), without its wrapper's cost."""
    largest = np.finfo(np.float64).max
    return np.maximum(np.minimum(np.where(np.isnan(values), 0.0, values), largest), -largest)


def _across(values: np.ndarray) -> np.ndarray:
    """(c, s, k) -> contiguous (c, k, s): the fit works on profiles along the skeleton, so that its many small
    operations run along s (numpy loops over a trailing axis of length 2 or 4 slowly)."""
    return np.ascontiguousarray(values.transpose(0, 2, 1))


def _facing(pairs: np.ndarray, up: np.ndarray) -> np.ndarray:
    """(p, 2, 2, s) semi-axes, the pairs (a+, a-) and (b+, b-), -> the (p, 2, 2, s) ones each side ray of the
    side view faces (a and b toward side +m_side, then toward -m_side), given (p, 2, 1, s) whether the ray's
    +m_side leans to each pair's + half (cos >= 0 for a, sin >= 0 for b). The same swap maps the sides'
    values back to the pairs'."""
    return np.where(up, pairs, pairs[:, :, ::-1])


def _side_support(facing: np.ndarray, leans: np.ndarray) -> np.ndarray:
    """(p, 2, s) the section's support along each side ray of the side view (never below 1e-12), from the
    (p, 2, 2, s) semi-axes each ray faces (:func:`_facing`) and the (p, 2, 1, s) factors a and b take (the
    rays' cos to e1 and sin to e2)."""
    along = facing * leans
    return np.maximum(np.hypot(along[:, 0], along[:, 1]), 1e-12)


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
    # every array below is laid out (c, k, s): one profile along the skeleton per semi-axis or side, and the
    # side view's terms (c, 2, 2, s): a then b, each toward +m_side then -m_side (one operation serves both)
    cos, sin = dot(skeletons.m_side, e1)[:, None, :], dot(skeletons.m_side, e2)[:, None, :]  # (c, 1, s)
    leans = np.concatenate((cos, sin), axis=1)[:, :, None]  # (c, 2, 1, s): a's factor cos, b's sin
    leans_up, leans_sq = leans >= 0, leans**2
    target, weight, floors, floor_weight = {}, {}, {}, {}
    # across each view's rays a section is as wide as the other view measures it: the side view's a, the
    # front view's b (where a view sees the part end-on, the other view's axis is the section's other one)
    across = {"front": radii[..., 2:].mean(axis=-1), "side": radii[..., :2].mean(axis=-1)}
    for view in VIEW_NAMES:
        target[view], weight[view], bound, bound_weight = _view_terms(boundaries[view], across[view], settings)
        if bound is not None:  # without hidden samples nothing is bounded
            floors[view], floor_weight[view] = bound, bound_weight
    prior_w = settings.prior_weight * scale**2
    hold_w = settings.end_hold * scale**2
    smoothing = settings.smoothing * scale**2
    prior = _across(radii)  # (c, 4, s)
    prior_values = prior_w * prior

    def contours(current):
        """(c, 2, s) per view: where the section's contour lies along ±m_v (world units)."""
        along = _facing(current.reshape(c, 2, 2, s), leans_up) * leans  # a cos, b sin
        return {"front": current[:, :2], "side": np.hypot(along[:, 0], along[:, 1])}

    def sweep(current, parts):
        """One Gauss-Newton sweep: the side support linearised, then a batch of P-spline fits of ``parts`` (a
        slice or indices)."""
        front_w, front_d = weight["front"][parts], target["front"][parts]
        p = len(front_w)
        side_w, side_d = weight["side"][parts], target["side"][parts]
        up = leans_up[parts]
        # each side sample informs the a and the b of the quadrant it faces (the two sides of a sample face
        # different quadrants: a+ and a-, b+ and b-)
        own = _facing(current[parts].reshape(p, 2, 2, s), up)
        support = _side_support(own, leans[parts])  # (p, 2, s)
        # the slopes are read where neither semi-axis is shorter than the support asked for: at a semi-axis near
        # zero the support's slope along it vanishes, and the whole residual would go to the other one, however
        # obliquely the view sees it (a side ray at cos 0.13 to e1 asked a for 7.7 times the target)
        evaluated = np.maximum(own, side_d[:, None])  # (p, 2, 2, s)
        slopes = evaluated * leans_sq[parts] / _side_support(evaluated, leans[parts])[:, None]
        slopes_sq = slopes**2
        # the residual is shared between a and b by their slopes (the least-norm step): each taking all of it
        # would, where both inform the support, overshoot it twice over
        total = slopes_sq[:, 0] + slopes_sq[:, 1]
        total = np.where(total > 0, total, 1.0)  # (the shares' divisor: 0 only where neither slope informs)
        informative = np.abs(slopes) > _FLAT
        share = np.where(informative, slopes_sq / total[:, None], 0.0)
        w = np.where(informative, side_w[:, None] * slopes_sq, 0.0)
        z = own + share * (side_d - support)[:, None] / np.where(informative, slopes, 1.0)
        # (p, 4, s) the gains of a+, a-, b+, b- plus the front view's and the prior's terms
        weights = _facing(w, up).reshape(p, 4, s)
        values = _facing(w * z, up).reshape(p, 4, s)
        weights[:, :2] += front_w + prior_w
        weights[:, 2:] += prior_w
        values[:, :2] += front_w * front_d + prior_values[parts, :2]
        values[:, 2:] += prior_values[parts, 2:]
        # past a profile's first and last measured sample (a tip whose ray starts on the outline, a cap)
        # the section holds on to the base mesh's value instead of following the spline's trend
        measured = weights > 2.0 * prior_w
        from_start = np.logical_or.accumulate(measured, axis=-1)  # a measured sample at or before each one
        to_end = np.logical_or.accumulate(measured[..., ::-1], axis=-1)[..., ::-1]  # ... at or after it
        hold = (~(from_start & to_end) & from_start[..., -1:]) * hold_w
        values += hold * prior[parts]
        weights += hold
        fitted = basis.evaluate(basis.fit((values / weights).reshape(-1, s), weights.reshape(-1, s), smoothing))
        current[parts] = np.maximum(fitted.reshape(p, 4, s), floor)

    current = prior.copy()
    # where every side ray is (nearly) perpendicular to e1 the a and b problems are independent and one
    # sweep solves them; later sweeps refit the parts where they are coupled, or where a hidden sample's
    # contour came nearer than its first occluder (that sample then gets the occluder as its target)
    coupled = np.abs(cos[:, 0]).max(axis=1) > _COUPLED
    parts = slice(None)  # all of them (a slice: their rows are views, not copies)
    for done in range(1, settings.fit_sweeps + 1):
        sweep(current, parts)
        if done == settings.fit_sweeps:  # no sweep is left to use the floors' verdict
            break
        active = coupled.copy()
        if floors:
            for view, contour in contours(current).items():
                if view not in floors:
                    continue
                violated = contour < floors[view] - 0.5 / scale
                target[view] = np.where(violated, floors[view], target[view])
                weight[view] = np.where(violated, floor_weight[view], weight[view])
                active |= violated.any(axis=(1, 2))
        if not active.any():
            break
        parts = slice(None) if active.all() else np.flatnonzero(active)
    return _across(current)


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
    rms, contour = {}, {}
    for view in VIEW_NAMES:
        along = np.einsum("csrj,csj->csr", offsets, getattr(skeletons, f"m_{view}"))
        contour[view] = np.stack((along.max(axis=-1), -along.min(axis=-1)), axis=-1)  # world units
    for view, other in zip(VIEW_NAMES, VIEW_NAMES[::-1], strict=True):
        vb = boundaries[view]
        # an end-on view's boundary is the envelope's: compared with the section's own extent in it
        extent = vb.section_extents_px(vb.distance, contour[other].mean(axis=-1))
        error = (contour[view] * vb.pixels_per_unit[..., None] - extent) ** 2
        found = np.isfinite(error)
        count = found.sum(axis=(1, 2))
        total = np.where(found, error, 0.0).sum(axis=(1, 2))
        rms[view] = np.sqrt(np.divide(total, count, out=np.full(c, np.nan), where=count > 0))
    return {name: {view: float(rms[view][i]) for view in VIEW_NAMES} for i, name in enumerate(skeletons.names)}
