"""The paper's local refinement: addition and erosion strokes, marks, regions, occlusion, Eq. 5.

:func:`~ortho_widgets.reconstruct.reconstruct` calls four hooks, in this order:

* :func:`refine_boundaries` after the base search (Eq. 3): marks, dips, region-based extraction,
  occlusion, addition strokes, per view (:mod:`.search`); it records what each part's search read of the
  others (:mod:`.contacts`), which incremental updates use to re-run exactly the parts that need it;
* :func:`refine_sections` after the base mesh's semi-axes: Eq. 5 with cubic B-spline sections
  (:mod:`.fit`, :mod:`.sections`), then the ends of parts seen end-on (:mod:`.end_on`);
* :func:`bound_rings_to_outlines` while meshing: no ring vertex reaches past the drawing's outline in
  either view (:mod:`.hull`);
* :func:`refine_meshes` after meshing: erosion strokes deform end caps by Laplacian editing
  (:mod:`.erosion`), then those parts' tubes are bounded by the outlines too, and Eq. 5's residuals go
  into ``result.fit``.

Method notes: ``docs/method.md``.
"""

from __future__ import annotations

from functools import partial

import numpy as np
import trimesh

from ..base_mesh.boundaries import CODE
from ..base_mesh.sweep import outward
from ..geometry.cameras import VIEW_NAMES
from .end_on import round_end_on_ends
from .erosion import cap_samples, erode_caps, redrawn_samples
from .fit import contour_residuals, fit_radii
from .hull import bound_rings
from .marks import part_edges
from .regions import region_map
from .search import first_hits, in_view, part_rays, refine_view
from .settings import SETTINGS, RefinementSettings

__all__ = [
    "SETTINGS",
    "RefinementSettings",
    "bound_rings_to_outlines",
    "refine_boundaries",
    "refine_meshes",
    "refine_sections",
]


def _widths(vb) -> np.ndarray:
    """(c,) each part's typical full width in a view (world units): the median over its samples, NaN where
    nothing was found."""
    # the two sides' world distances added per side (a sum over a trailing axis of length 2 is slow)
    distance, scale = vb.distance, vb.pixels_per_unit
    both = distance[..., 0] / scale + distance[..., 1] / scale
    both.sort(axis=1)  # NaN sorts last
    found = np.isfinite(both).sum(axis=1)
    # the middle values by flat index (fewer steps than indexing rows and columns)
    row_starts = np.arange(0, both.size, both.shape[1])
    low = both.ravel().take(row_starts + np.maximum((found - 1) // 2, 0))
    high = both.ravel().take(row_starts + found // 2)
    return np.where(found > 0, 0.5 * (low + high), np.nan)


def refine_boundaries(
    doc,
    parts,
    cameras,
    fields,
    positions,
    tangents,
    boundaries,
    *,
    frozen=None,
    settled=None,
    settings: RefinementSettings = SETTINGS,
) -> list:
    """Refine every part's boundary samples in both views, in place; returns warnings naming the parts.

    ``positions`` and ``tangents`` (c, s, 3) are the parts' skeleton samples and unit tangents.
    ``boundaries[view].distance`` and ``.source`` are updated (see :mod:`.search`), and ``.first`` keeps
    the first hits the refinement started from. ``frozen`` (c,) bool marks parts refined already (by an
    earlier reconstruction): their ``boundaries`` hold those first hits, ``settled[view]`` their final
    (distance, source) (c, s, 2) arrays; they hide and twin the others as in a run that refines them,
    and are not searched again.
    """
    frozen = np.zeros(len(parts), bool) if frozen is None else np.asarray(frozen, bool)
    rays = {view: part_rays(boundaries[view]) for view in VIEW_NAMES}
    edges = {
        view: first_hits(view, fields[view], parts, boundaries[view], settings, frozen=frozen, rays=rays[view])
        for view in VIEW_NAMES
    }
    for view in VIEW_NAMES:
        boundaries[view].first = boundaries[view].distance.copy()
    widths = {view: _widths(boundaries[view]) for view in VIEW_NAMES}
    capped = np.zeros(positions.shape[:2], bool)
    for index, part in enumerate(parts):
        if getattr(part, "erosions", None) and not frozen[index]:
            capped[index] = cap_samples(part, {view: boundaries[view].origins[index] for view in VIEW_NAMES})
    warnings = []
    for view in VIEW_NAMES:
        other = "side" if view == "front" else "front"
        warnings += refine_view(
            view,
            cameras[view],
            fields[view],
            parts,
            boundaries[view],
            positions,
            tangents,
            widths[other],
            capped,
            settings,
            edges=edges[view],
            frozen=frozen,
            settled=None if settled is None else settled[view],
            rays=rays[view],
        )
    return warnings


def refine_sections(
    skeletons, boundaries, cameras, radii, *, floor: float, settings: RefinementSettings = SETTINGS
) -> np.ndarray:
    """(c, s, 4) semi-axes refined by Eq. 5 from the base mesh's ``radii`` (see :mod:`.fit`), the unseen width
    of parts seen end-on then rounded off toward their ends (:mod:`.end_on`)."""
    scale = cameras.front.pixels_per_unit
    fitted = fit_radii(skeletons, boundaries, radii, scale=scale, floor=floor, settings=settings)
    return round_end_on_ends(fitted, skeletons.tangents, cameras, floor=floor)


def bound_rings_to_outlines(doc, cameras, fields, skeletons, boundaries, offsets) -> np.ndarray:
    """(c, s, r, 3) ring ``offsets`` shortened where they reach past the drawing's outline (:mod:`.hull`),
    each part bounded by the edges it was searched on (its marks applied), except where its addition
    strokes set the boundary. A part with erosion strokes is bounded once its caps are redrawn
    (:func:`refine_meshes`): the Laplacian editing starts from its unbounded rings."""
    parts = [doc.part(name) for name in skeletons.names]
    later = np.array([bool(getattr(part, "erosions", None)) for part in parts])[:, None]
    free = dict.fromkeys(VIEW_NAMES, later)
    return bound_rings(cameras, *_outline_terms(parts, fields, boundaries, free), skeletons.positions, offsets)


def _outline_terms(parts, fields, boundaries, free) -> tuple[dict, dict, dict]:
    """:func:`.hull.bound_rings`' ``maps``, ``held`` and ``rays`` for c ``parts`` with ``boundaries``: each part
    bounded by the edges it is searched on (its marks applied) except on a side an addition stroke sets and at
    the samples ``free`` (view -> (c, s) or (c, 1) bool) leaves to the user's strokes."""
    maps, held, rays = {}, {}, {}
    for view in VIEW_NAMES:
        maps[view] = [_outline_map(fields[view], part, view) for part in parts]
        held[view] = (boundaries[view].source != CODE.ADDITION) & ~free[view][..., None]
        rays[view] = boundaries[view].directions
    return maps, held, rays


def _outline_map(field, part, view: str):
    """The :class:`~.regions.RegionMap` of the edges a part is searched on in a view (its marks applied)."""
    marks = in_view(getattr(part, "marks", None), view)
    return region_map(part_edges(field, marks).field.mask if marks else field.mask)


def _bound_capped_tube(part, index, cameras, fields, skeletons, boundaries, mesh, ring: int, settings):
    """A part's mesh after its erosion strokes redrew its caps, its tube bounded by the outlines
    (:mod:`.hull`). The caps stay the strokes' (a hat drawn above the head in one view is the user's, in
    both views); so does, in each stroke's own view, the tube next to the cap it draws (the rings the
    editing re-spaced), and a side an addition stroke sets."""
    vertices = np.asarray(mesh.vertices)
    positions = skeletons.positions[index]
    s = len(positions)
    own = {view: boundaries[view].take([index]) for view in VIEW_NAMES}
    origins = {view: own[view].origins[0] for view in VIEW_NAMES}
    margin = settings.cap_margin_rings + 1
    free = {view: redrawn_samples(part, origins, margin=margin, view=view)[None] for view in VIEW_NAMES}
    offsets = vertices[: s * ring].reshape(1, s, ring, 3) - positions[None, :, None]
    bounded = bound_rings(cameras, *_outline_terms([part], fields, own, free), positions[None], offsets)
    if bounded is offsets:
        return mesh
    vertices = vertices.copy()
    vertices[: s * ring] = (positions[None, :, None] + bounded).reshape(-1, 3)
    return trimesh.Trimesh(vertices, mesh.faces, process=False, validate=False)


def refine_meshes(
    doc, parts, cameras, fields, skeletons, boundaries, result, *, ring: int, settings: RefinementSettings = SETTINGS
) -> None:
    """Deform the end caps of parts with erosion strokes, bound their tubes by the outlines
    (:func:`_bound_capped_tube`) and record Eq. 5's residuals, in place.

    ``result.parts`` gets the edited meshes, ``result.warnings`` any problem, and ``result.fit`` the
    contour residual of every part in each view (pixels, :func:`.fit.contour_residuals`, of the meshes
    before erosion; computed when first read: the model never reads it).
    """
    meshes = [result.parts[name] for name in skeletons.names]
    result.residuals = partial(contour_residuals, skeletons, boundaries, meshes, ring)
    for index, part in enumerate(parts):
        if getattr(part, "erosions", None):
            mesh, warnings = erode_caps(
                part, index, cameras, skeletons, result.geometry[part.name], result.parts[part.name], ring, settings
            )
            bounded = _bound_capped_tube(part, index, cameras, fields, skeletons, boundaries, mesh, ring, settings)
            result.parts[part.name] = outward(bounded)  # its own cap faces: the tube may have been turned outward
            result.warnings.extend(warnings)
