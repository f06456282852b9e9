"""From a document to meshes: the whole pipeline, one call.

``reconstruct(doc)`` runs the paper's global step (alignment strokes -> skeletons -> boundary search,
Eq. 3 -> cross-sections -> generalized cylinders) and then, with ``refine=True``, the local refinement
(addition and erosion strokes, marks, occlusion, Eq. 5).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property, partial
from itertools import accumulate

import numpy as np
import trimesh

from .base_mesh.boundaries import (
    CODE,
    EdgeField,
    ViewBoundaries,
    fill_missing,
    search_views,
    searched_sources,
    view_rays,
)
from .base_mesh.cross_sections import area_scale, end_on_samples, pole_directions, quadrant_radii, ring_offsets
from .base_mesh.skeletons import Skeletons, sample_skeletons
from .base_mesh.sweep import bound_to_box, signed_volumes, tube_faces, tube_vertices
from .config import TOLERANCES, Resolution, Tolerances, flag
from .document import Document, DocumentError
from .geometry.cameras import VIEW_NAMES, StereoPair, other_view
from .recent import Recent, ids
from .refinement import bound_rings_to_outlines, refine_boundaries, refine_meshes, refine_sections


@dataclass
class PartGeometry:
    """What the pipeline knows about one part, for the widgets and for tests.

    Attributes
    ----------
    positions : (s, 3) skeleton samples; tangents, normals, binormals : (s, 3) frames
    radii : (s, 4) float, the section's semi-axes a+, a-, b+, b- (world units)
    axes : (s, 2, 3) float, the section axes e1 and e2
    boundary_points : dict view -> (s, 2, 2) pixel boundary samples (+m side, -m side)
    sources : dict view -> (s, 2) int8 :class:`~ortho_widgets.base_mesh.boundaries.Source` codes
    distances : dict view -> (s, 2) float, pixels from the skeleton to the boundary along +m and -m (NaN:
        none found; interpolated)
    first_hits : dict view -> (s, 2) float, the first lines the rays met (Eq. 3 on the part's own edges,
        its marks applied; NaN: none): what the refinement starts from, and all that other parts'
        refinement reads of this part before its own turn
    first_points : dict view -> (s, 2, 2) pixel positions of those first hits
    contacts : dict view -> what other parts' refinement reads of this part and where this part reads
        them (:class:`~ortho_widgets.refinement.contacts.Contacts`; None without refinement)
    """

    positions: np.ndarray
    tangents: np.ndarray
    normals: np.ndarray
    binormals: np.ndarray
    radii: np.ndarray
    axes: np.ndarray
    boundary_points: dict
    sources: dict
    distances: dict
    first_hits: dict
    first_points: dict
    contacts: dict


@dataclass
class Reconstruction:
    """The result of :func:`reconstruct`.

    Attributes
    ----------
    parts : dict part name -> closed, outward-oriented ``trimesh.Trimesh``, in document order
    geometry : dict part name -> :class:`PartGeometry`
    warnings : messages, each naming its part
    timings : dict step -> milliseconds
    fit : dict part name -> {view: residual in pixels} (refinement only; computed when first read)
    """

    parts: dict
    geometry: dict
    warnings: list = field(default_factory=list)
    timings: dict = field(default_factory=dict)
    #: what :attr:`fit` is computed from: a function returning it (set by the refinement), or None
    residuals: Callable[[], dict] | None = field(default=None, repr=False)

    @cached_property
    def fit(self) -> dict:
        """part name -> {view: Eq. 5's contour residual in pixels} (empty without refinement)."""
        return {} if self.residuals is None else self.residuals()

    @cached_property
    def mesh(self) -> trimesh.Trimesh:
        """All parts in one ``trimesh.Trimesh`` (parts overlap; each stays a closed shell)."""
        return concatenate(list(self.parts.values()))


def concatenate(meshes) -> trimesh.Trimesh:
    """Stack meshes into one (vertices and faces only, no merging).

    The faces array is read-only: successive merges of meshes with the same faces share it (an edit
    moves vertices; allocating the faces anew costs more than the rest of the merge).
    """
    if not meshes:
        return trimesh.Trimesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64), process=False)
    # plain arrays: numpy operations on trimesh's tracked arrays cost several times as much
    vertices = [np.asarray(m.vertices) for m in meshes]
    offsets = list(accumulate((len(v) for v in vertices[:-1]), initial=0))  # (np.cumsum of a list: slower)
    return trimesh.Trimesh(np.concatenate(vertices), _merged_faces(meshes, offsets), process=False, validate=False)


#: the last merge's (meshes, offsets, read-only merged faces)
_MERGED: list = [None]


def _merged_faces(meshes, offsets) -> np.ndarray:
    """(f, 3) int the meshes' faces shifted by their vertex ``offsets``, one after the other: the last
    merge's array when every mesh is the same object or has the same faces as there."""
    last = _MERGED[0]
    if (
        last is not None
        and last[1] == offsets
        and all(m is old or _same_faces(m, old) for m, old in zip(meshes, last[0], strict=True))
    ):
        return last[2]
    merged = np.concatenate([np.asarray(m.faces) + offset for m, offset in zip(meshes, offsets, strict=True)])
    merged.flags.writeable = False
    _MERGED[0] = (list(meshes), offsets, merged)
    return merged


def _same_faces(mesh, other) -> bool:
    """Whether two meshes have the same faces: views of the same memory alike (the swept meshes share
    :func:`~ortho_widgets.base_mesh.sweep.tube_faces`: no need to read them) or equal values."""
    faces, others = np.asarray(mesh.faces), np.asarray(other.faces)
    return (
        faces.__array_interface__["data"][0] == others.__array_interface__["data"][0]
        and faces.shape == others.shape
        and faces.strides == others.strides
    ) or np.array_equal(faces, others)


_FIELDS = Recent(32)


def edge_field(pixels: np.ndarray) -> EdgeField:
    """The ray-marching field of a drawing's edges, computed once per image array.

    Keyed by the array object (a document view keeps its decoded pixels), so a repeated
    reconstruction does not even hash the image; a new array goes through the content-hashed
    :data:`~ortho_widgets.geometry.edges.edge_cache`.
    """
    from .geometry.edges import edge_cache

    return _FIELDS.get(id(pixels), lambda: EdgeField.from_mask(edge_cache.get(pixels)), keep=(pixels,))


_JOINED = Recent(16)


def joined_fields(fields: dict):
    """``EdgeField.side_by_side`` of a document's view fields, made once per pair of fields."""
    views = tuple(fields.values())
    return _JOINED.get(ids(views), lambda: EdgeField.side_by_side(list(views)), keep=views)


def view_fields(doc) -> dict:
    """view name -> :class:`EdgeField` of its drawing."""
    return {name: edge_field(doc.views[name].pixels) for name in VIEW_NAMES}


def reconstruct(
    doc,
    *,
    samples: int = Resolution.samples,
    ring: int = Resolution.ring,
    refine: bool = True,
    parts=None,
    context: Reconstruction | None = None,
    tolerances: Tolerances = TOLERANCES,
    check: bool = True,
) -> Reconstruction:
    """Reconstruct every part of a document as a generalized cylinder.

    Parameters
    ----------
    doc : :class:`~ortho_widgets.document.Document`
    samples : cross-sections along each skeleton
    ring : vertices per cross-section
    refine : run the local refinement (additions, erosions, marks, occlusion, Eq. 5)
    parts : iterable of part names to reconstruct (default: all, in document order)
    context : an earlier reconstruction of this document at the same resolution; with ``parts``, the parts
        it holds that are not reconstructed again still hide and twin the reconstructed ones as they did
        there (occlusion-aware boundaries), so one part can be redone alone and come out as in a full run
    check : validate the document first, its images and that every point lies inside them (about 1 ms);
        the reactive model, which checks every edit itself, passes False

    Returns
    -------
    :class:`Reconstruction` (no meshes for a document without parts)

    Raises :class:`~ortho_widgets.document.DocumentError` listing every problem of an invalid document.
    """
    if not isinstance(doc, Document):
        raise TypeError(f"reconstruct needs a Document (Document.load(path) reads a file), got {type(doc).__name__}")
    resolution = Resolution(samples, ring)
    refine = flag(refine, "refine")
    names = None if parts is None else _part_names(parts)
    if check:
        problems = doc.validate(allow_outside=True) or doc.image_problems(names)
        if problems:
            raise DocumentError(problems)
    timings = {}
    start = time.perf_counter()
    selected = doc.parts if names is None else [doc.part(name) for name in names]
    if not selected:
        return Reconstruction({}, {}, [], {"total": (time.perf_counter() - start) * 1e3})
    cameras = doc.cameras
    fields = view_fields(doc)
    clock = time.perf_counter()
    timings["edges"] = (clock - start) * 1e3

    box = cameras.image_box({view: fields[view].shape for view in VIEW_NAMES})
    skeletons = sample_skeletons(selected, cameras, resolution, tolerances, box=box)
    warnings = list(skeletons.warnings)
    now = time.perf_counter()
    timings["skeletons"], clock = (now - clock) * 1e3, now

    boundaries = search_views(
        fields,
        cameras,
        skeletons.positions,
        {view: getattr(skeletons, f"m_{view}") for view in VIEW_NAMES},
        dict(zip(VIEW_NAMES, end_on_samples(skeletons.tangents), strict=True)),
        joined=joined_fields(fields),
    )
    if refine:
        (batch, positions, tangents, merged), frozen, settled = _with_context(
            doc, selected, context, cameras, skeletons, boundaries
        )
        warnings += refine_boundaries(
            doc, batch, cameras, fields, positions, tangents, merged, frozen=frozen, settled=settled
        )
        if frozen.any():  # the selected parts' rows (their skeletons are those of the batch)
            own = (~frozen).nonzero()[0]
            boundaries = {view: merged[view].take(own) for view in VIEW_NAMES}
    now = time.perf_counter()
    timings["boundaries"], clock = (now - clock) * 1e3, now

    radii, more = section_radii(skeletons, boundaries, cameras, tolerances, fields)
    warnings += more
    if refine:
        floor = tolerances.min_radius_px / cameras.front.pixels_per_unit
        radii = refine_sections(skeletons, boundaries, cameras, radii, floor=floor)
        now = time.perf_counter()
        timings["sections"], clock = (now - clock) * 1e3, now
    bound = partial(bound_rings_to_outlines, doc, cameras, fields, skeletons, boundaries) if refine else None
    meshes, geometry, more = build_meshes(skeletons, boundaries, radii, resolution, box, bound=bound)
    warnings += more
    now = time.perf_counter()
    timings["mesh"], clock = (now - clock) * 1e3, now

    result = Reconstruction(meshes, geometry, warnings, timings)
    if refine:
        refine_meshes(doc, selected, cameras, fields, skeletons, boundaries, result, ring=resolution.ring)
        now = time.perf_counter()
        timings["refine"], clock = (now - clock) * 1e3, now
    timings["total"] = (time.perf_counter() - start) * 1e3
    return result


def _part_names(parts) -> list:
    """``reconstruct``'s ``parts`` argument as a list of names (one name alone is a list of one), each once."""
    names = [parts] if isinstance(parts, str) else list(parts)
    twice = sorted({name for name in names if names.count(name) > 1})
    if twice:
        raise ValueError(f"parts: {', '.join(map(repr, twice))} named more than once")
    return names


def _with_context(doc, selected, context, cameras, skeletons, boundaries):
    """The batch the boundary refinement sees: the selected parts and, from ``context``, every other part.

    Returns ``((parts, positions, tangents, boundaries), frozen, settled)`` in document order: positions
    and tangents (c, s, 3); ``frozen`` (c,) bool marks the parts taken from ``context``, whose boundaries
    hold their first hits, and ``settled`` maps each view to their final (distance, source) (c, s, 2)
    arrays (zeros for the selected parts).
    """
    names = set(skeletons.names)
    others = [
        part
        for part in doc.parts
        if context is not None
        and part.name not in names
        and part.name in context.geometry
        and context.geometry[part.name].positions.shape[0] == len(skeletons.t)
    ]
    if not others:
        batch = (selected, skeletons.positions, skeletons.tangents, boundaries)
        return batch, np.zeros(len(selected), bool), None
    kept = _context_rows([context.geometry[p.name] for p in others], cameras)
    position = {part.name: i for i, part in enumerate(doc.parts)}
    parts = list(selected) + others
    order = sorted(range(len(parts)), key=lambda i: position[parts[i].name])
    runs = _runs(order, len(selected))

    def merge(own, other):
        # the rows by runs of slices: one copy, fewer steps than concatenating and reordering
        return np.concatenate([(own if fresh else other)[rows] for fresh, rows in runs])

    merged_boundaries, settled = {}, {}
    for view in VIEW_NAMES:
        own = boundaries[view]
        merged_boundaries[view] = ViewBoundaries.concatenate(
            [(own if fresh else kept.boundaries[view], rows) for fresh, rows in runs]
        )
        final, final_source = kept.settled[view]
        settled[view] = (
            merge(np.zeros(own.distance.shape), final),
            merge(np.zeros(own.source.shape, own.source.dtype), final_source),
        )
    positions, tangents = merge(skeletons.positions, kept.positions), merge(skeletons.tangents, kept.tangents)
    frozen = np.array(order) >= len(selected)
    return ([parts[i] for i in order], positions, tangents, merged_boundaries), frozen, settled


def _runs(order: list, fresh: int) -> list:
    """``order`` (indices into the fresh rows, then the kept ones) as runs of consecutive rows:
    [(from the fresh rows?, slice of those rows)], a run never spanning both."""
    runs = []
    for i in order:
        if runs and i == runs[-1][1] and i != fresh:
            runs[-1][1] = i + 1
        else:
            runs.append([i, i + 1])
    return [
        (start < fresh, slice(start, stop) if start < fresh else slice(start - fresh, stop - fresh))
        for start, stop in runs
    ]


@dataclass(frozen=True)
class _ContextRows:
    """What the boundary refinement reads of k parts taken from a context, in their order.

    positions, tangents : (k, s, 3); boundaries : view -> :class:`ViewBoundaries` of their first hits;
    settled : view -> their final (distance, source), (k, s, 2) each
    """

    positions: np.ndarray
    tangents: np.ndarray
    boundaries: dict
    settled: dict


#: a tube whose enclosed volume is at most this share of its bounding box's diagonal cubed encloses nothing
_FLAT_TUBE = 1e-9
#: the context rows of recent reconstructions: an edit re-runs a part or two and keeps the others
_CONTEXT = Recent(16)
#: each context part's rays, by its geometry: a part re-run by an edit changes only its own
_RAYS = Recent(64)


def _context_rows(geometries, cameras) -> _ContextRows:
    """The rows of parts taken from a context (their :class:`PartGeometry`), computed once for the same
    geometries and cameras."""
    return _CONTEXT.get((ids(geometries), cameras), lambda: _new_context_rows(geometries, cameras), keep=geometries)


def _new_context_rows(geometries, cameras) -> _ContextRows:
    rays = [_RAYS.get((id(g), cameras), partial(_part_rays, g, cameras), keep=(g,)) for g in geometries]
    end_on = dict(zip(VIEW_NAMES, end_on_samples(np.array([g.tangents for g in geometries])), strict=True))
    boundaries, settled = {}, {}
    for view in VIEW_NAMES:
        first = np.array([g.first_hits[view] for g in geometries])
        origins, directions, scale = (np.array([r[view][k] for r in rays]) for k in range(3))
        boundaries[view] = ViewBoundaries(origins, directions, scale, first, searched_sources(first), end_on[view])
        settled[view] = (
            np.array([g.distances[view] for g in geometries]),
            np.array([g.sources[view] for g in geometries]),
        )
    positions, tangents = (np.array([getattr(g, name) for g in geometries]) for name in ("positions", "tangents"))
    return _ContextRows(positions, tangents, boundaries, settled)


def _part_rays(geometry, cameras) -> dict:
    """view -> (origins, directions, pixels_per_unit) of a part's rays, (s, 2), (s, 2) and (s,)
    (:func:`~ortho_widgets.base_mesh.boundaries.view_rays`)."""
    measured = dict(zip(VIEW_NAMES, pole_directions(geometry.tangents), strict=True))
    return {view: view_rays(cameras[view], geometry.positions, measured[view]) for view in VIEW_NAMES}


def section_radii(skeletons: Skeletons, boundaries: dict, cameras: StereoPair, tolerances: Tolerances, fields: dict):
    """(c, s, 4) cross-section semi-axes from both views' boundaries, with fallbacks and warnings.

    Samples with no edge within reach are interpolated along the skeleton; a side with nothing at all
    takes the opposite side, a view with nothing takes the other view, and a part with nothing
    anywhere gets ``tolerances.fallback_radius`` of its length. ``fields``: view -> the drawing's
    :class:`EdgeField`, to say when a part's samples stand on a line (a ray from there measures nothing).
    """
    warnings = []
    # the distances in world units; where a view sees a part end-on, its sections' own extents, across the
    # rays as wide as the other view measures them (no sample is end-on in both views)
    plain = {view: fill_missing(boundaries[view].world(), skeletons.t) for view in VIEW_NAMES}
    world = {
        view: fill_missing(boundaries[view].section_extents(plain[other].mean(axis=-1)), skeletons.t)
        if boundaries[view].end_on.any()
        else plain[view]
        for view, other in zip(VIEW_NAMES, VIEW_NAMES[::-1], strict=True)
    }
    for view in VIEW_NAMES:
        vb: ViewBoundaries = boundaries[view]
        # hidden samples (OCCLUDED) are the refinement's to report, and those an erosion stroke's cap redraws
        # (CAPPED) its stroke's (the flags' mean as their count over the size: fewer steps)
        counted = (vb.source != CODE.OCCLUDED) & (vb.source != CODE.CAPPED)
        missing = (np.isnan(vb.distance) & counted).sum(axis=(1, 2)) / vb.source[0].size
        for index in (missing > 0.5).nonzero()[0]:
            on_line = float(fields[view].on_line(vb.origins[index]).mean())
            why = (
                f"; {on_line:.0%} of its skeleton samples stand on a drawn line there, from which a ray measures "
                "nothing: move the skeleton off the line"
                if on_line > 0.5
                else ""
            )
            # with nothing at all in this view the part takes the other view's width (below), not an interpolation,
            # or with nothing in either view a default one
            how = "interpolated"
            if np.isnan(vb.distance[index]).all():
                other = other_view(view)
                seen = not np.isnan(boundaries[other].distance[index]).all()
                how = f"it takes the {other} view's width" if seen else "it takes a default width"
            warnings.append(
                f"part {skeletons.names[index]!r}: no edge found for {missing[index]:.0%} of its {view} boundary; "
                f"{how} (add an addition stroke or an edge mark){why}"
            )
        # a side with nothing at all takes the opposite side (most updates have none: skip the copies)
        w = world[view]
        empty = np.isnan(w).all(axis=1)  # (c, 2)
        if empty.any():
            plus, minus = w[..., 0].copy(), w[..., 1].copy()
            w[..., 0] = np.where(empty[:, None, 0], minus, plus)
            w[..., 1] = np.where(empty[:, None, 1], plus, minus)
            np.copyto(vb.source, CODE.FALLBACK, where=empty[:, None, :])  # (broadcast: no mask made)
    front, side = world["front"], world["side"]
    front_none, side_none = np.isnan(front).all(axis=(1, 2)), np.isnan(side).all(axis=(1, 2))
    if front_none.any() or side_none.any():
        both = front_none & side_none
        for index in both.nonzero()[0]:
            warnings.append(
                f"part {skeletons.names[index]!r}: no boundary found in either view; built with a default radius"
            )
        default = tolerances.fallback_radius * skeletons.lengths[:, None, None]
        # a view with nothing takes the other view's mean
        front_mean, side_mean = _finite_mean(front), _finite_mean(side)
        front = np.where(both[:, None, None], default, np.where(front_none[:, None, None], side_mean, front))
        side = np.where(both[:, None, None], default, np.where(side_none[:, None, None], front_mean, side))
    for view in VIEW_NAMES:
        vb = boundaries[view]
        source = vb.source
        fallback = np.isnan(vb.distance) & (source != CODE.INTERPOLATED) & (source != CODE.OCCLUDED)
        fallback &= source != CODE.CAPPED
        source[fallback] = CODE.FALLBACK
    e1, e2 = skeletons.axes
    radii = quadrant_radii(front, side, e1, e2, skeletons.m_side)
    floor = tolerances.min_radius_px / cameras.front.pixels_per_unit
    return np.maximum(radii, floor), warnings


def _enclose_nothing(tubes: np.ndarray, volumes: np.ndarray) -> np.ndarray:
    """(c,) bool: which of the (c, n, 3) tubes with (c,) signed ``volumes`` enclose nothing (at most
    ``_FLAT_TUBE`` of their bounding box's diagonal cubed)."""
    extents = tubes.max(axis=1) - tubes.min(axis=1)
    return np.abs(volumes) <= _FLAT_TUBE * np.einsum("ij,ij->i", extents, extents) ** 1.5


def _flattened_by_the_box(centres, unboxed, boxed, faces) -> bool:
    """Whether the image box took a flat tube's volume: ``unboxed`` and ``boxed`` (s, r, 3) ring offsets about
    (s, 3) ``centres``, before and after :func:`~ortho_widgets.base_mesh.sweep.bound_to_box`."""
    if np.array_equal(boxed, unboxed):
        return False
    tube = tube_vertices(centres, unboxed)[None]
    return not _enclose_nothing(tube, signed_volumes(tube, faces))[0]


def _finite_mean(values: np.ndarray) -> np.ndarray:
    """(c, 1, 1) mean of each part's finite values in (c, s, 2) ``values`` (NaN for a part with none)."""
    finite = np.isfinite(values)
    count = finite.sum(axis=(1, 2), keepdims=True)
    total = np.where(finite, values, 0.0).sum(axis=(1, 2), keepdims=True)
    return np.where(count > 0, total / np.maximum(count, 1), np.nan)


def _row(rows, index):
    return None if rows is None else rows[index]


def build_meshes(skeletons: Skeletons, boundaries: dict, radii: np.ndarray, resolution: Resolution, box, *, bound=None):
    """Sweep each part's sections into a closed mesh; returns (meshes, geometry) dicts by part name and the
    warnings (a tube that encloses no volume).

    ``box``: (low, high), the world box the images span; no ring vertex leaves it
    (:func:`~ortho_widgets.base_mesh.sweep.bound_to_box`). ``bound``: a function of the (c, s, r, 3) ring
    offsets returning them shortened (the refinement's outline bound), or None.
    """
    e1, e2 = skeletons.axes
    offsets = ring_offsets(skeletons.normals, skeletons.binormals, e1, e2, radii, resolution.ring)
    reach = radii.max(axis=-1) * area_scale(resolution.ring)
    unboxed = offsets
    offsets = bound_to_box(skeletons.positions, offsets, reach, *box)
    if bound is not None:
        offsets = bound(offsets)
    faces = tube_faces(resolution.samples, resolution.ring)
    points = {view: boundaries[view].points() for view in VIEW_NAMES}
    # without refinement the first hits are the boundary
    first = {
        view: boundaries[view].distance if boundaries[view].first is None else boundaries[view].first
        for view in VIEW_NAMES
    }
    first_points = {view: boundaries[view].points(first[view]) for view in VIEW_NAMES}
    meshes, geometry, warnings = {}, {}, []
    tubes = [tube_vertices(skeletons.positions[i], offsets[i]) for i in range(len(skeletons.names))]
    # a skeleton that folds back on itself can sweep its tube inside out: the spec wants outward normals
    stacked = np.array(tubes) if tubes else np.zeros((0, 1, 3))  # (c, n, 3)
    volumes = signed_volumes(stacked, faces)
    inside_out = volumes < 0
    # one that runs back along itself can sweep as much of it inside out as outward: a tube that encloses nothing
    for index in _enclose_nothing(stacked, volumes).nonzero()[0]:
        if _flattened_by_the_box(skeletons.positions[index], unboxed[index], offsets[index], faces):
            why = "it lies along the edge of the drawing, and nothing of the character lies outside the images"
            advice = "draw its skeleton inside the drawing"
        else:
            why = "its skeleton ends where it began, or runs back along itself, at this resolution"
            advice = "draw the skeleton once along the part"
        warnings.append(f"part {skeletons.names[index]!r}: its tube encloses no volume ({why}); {advice}")
    for index, name in enumerate(skeletons.names):
        oriented = faces[:, ::-1] if inside_out[index] else faces
        meshes[name] = trimesh.Trimesh(tubes[index], oriented, process=False, validate=False)
        geometry[name] = PartGeometry(
            skeletons.positions[index],
            skeletons.tangents[index],
            skeletons.normals[index],
            skeletons.binormals[index],
            radii[index],
            np.concatenate((e1[index], e2[index]), axis=1).reshape(-1, 2, 3),  # (np.stack: slower)
            {view: points[view][index] for view in VIEW_NAMES},
            {view: boundaries[view].source[index] for view in VIEW_NAMES},
            {view: boundaries[view].distance[index] for view in VIEW_NAMES},
            {view: first[view][index] for view in VIEW_NAMES},
            {view: first_points[view][index] for view in VIEW_NAMES},
            {view: _row(boundaries[view].contacts, index) for view in VIEW_NAMES},
        )
    return meshes, geometry, warnings
