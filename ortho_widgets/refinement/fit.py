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
It is solved by alternating sweeps over the front-measured (a) and the side-measured (b) semi-axes,
each a batch of linear P-spline fits with the side support linearised (Gauss-Newton).
"""

from __future__ import annotations

import numpy as np

from ..base_mesh.boundaries import Source, ViewBoundaries
from ..geometry.cameras import VIEW_NAMES
from ..geometry.vectors import cross, dot
from .sections import spline_basis
from .settings import RefinementSettings

#: a linearised side support whose derivative is below this gives no information on that semi-axis
_FLAT = 1e-6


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


def fit_radii(skeletons, boundaries: dict, radii, *, scale: float, floor: float,
              settings: RefinementSettings) -> np.ndarray:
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
    e1 = skeletons.m_front
    e2 = cross(skeletons.tangents, e1)
    cos, sin = dot(skeletons.m_side, e1), dot(skeletons.m_side, e2)
    a_index, b_index = _quadrant_indices(cos, sin)
    front, side = boundaries["front"], boundaries["side"]
    front_d = np.nan_to_num(front.world())
    side_d = np.nan_to_num(side.world())
    front_w = sample_weights(front, settings)
    side_w = sample_weights(side, settings)
    prior_w = settings.prior_weight * scale**2
    smoothing = settings.smoothing * scale**2
    current = radii.copy()
    take = np.take_along_axis
    # with every side ray perpendicular to e1 (cos = 0) the a and b problems are independent: one sweep
    coupled = np.abs(cos * sin).max() > 1e-6
    for _ in range(settings.fit_sweeps if coupled else 1):
        steps = (((0, 1), a_index, cos, b_index, sin), ((2, 3), b_index, sin, a_index, cos))
        for columns, index, factor, other_index, other_factor in steps:
            own = take(current, index, axis=-1)
            other = take(current, other_index, axis=-1)
            support = np.hypot(own * factor[..., None], other * other_factor[..., None])
            slope = own * factor[..., None] ** 2 / np.maximum(support, 1e-12)
            informative = np.abs(slope) > _FLAT
            weight = np.where(informative, side_w * slope**2, 0.0)
            target = own + np.where(informative, (side_d - support) / np.where(informative, slope, 1.0), 0.0)
            values, weights = [], []
            for q in columns:
                w = prior_w + np.sum(np.where(index == q, weight, 0.0), axis=-1)
                z = prior_w * radii[..., q] + np.sum(np.where(index == q, weight * target, 0.0), axis=-1)
                if q < 2:  # the front view measures a+ and a- directly
                    w = w + front_w[..., q]
                    z = z + front_w[..., q] * front_d[..., q]
                values.append(z / w)
                weights.append(w)
            fitted = basis.evaluate(basis.fit(np.concatenate(values), np.concatenate(weights), smoothing))
            for j, q in enumerate(columns):
                current[..., q] = np.maximum(fitted[j * c : (j + 1) * c], floor)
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
