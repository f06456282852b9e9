"""The refined boundary search of one view: Eq. 3 again, with marks, regions and occlusion, then additions.

The base mesh's search (:func:`~ortho_widgets.base_mesh.boundaries.search_views`, the paper's Eq. 3)
stops every ray at the first line it crosses. Here, part by part, from the part nearest to the camera
to the farthest:

1. a part with marks in the view searches its own copy of the edges (:mod:`.marks`);
2. a hit that makes a short dip in its side's boundary profile along the skeleton (a line crossing the
   part: a crease, an eye) is moved on to a line beyond it near the profile (:func:`pass_dips`), never
   past a line bordering the drawing's outside (the character's silhouette). Steps 1 and 2 use the
   part alone (:func:`first_hits`): their result, the part's *first hits*, is what the others read of
   it before its turn;
3. each hit is classified: a stray line inside the part's region (:mod:`.regions`) or the outline of a
   nearer part (:mod:`.occlusion`) is passed, and the ray marches on (at most
   ``settings.max_crossings`` times; past an occluder only as far as the part's visible boundary makes
   plausible), its dips passed again where it passed an occluder. A hit on an edge mark is always kept;
4. the part's addition strokes replace its boundary where they lie (:mod:`.additions`).

Nearest parts go first so that, when a farther part asks whose outline its ray stopped on, the nearer
parts' outlines are already their refined ones. Sources are recorded per sample
(:class:`~ortho_widgets.base_mesh.boundaries.Source`): EDGE, MARK, ADDITION, OCCLUDED (passed an
occluder and found nothing plausible beyond: interpolated later) or INTERPOLATED.

Pixel ``(x, y)``: x right, y down.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from ..base_mesh.boundaries import (
    CODE,
    SIDE_SIGNS,
    EdgeField,
    ViewBoundaries,
    line_exits,
    march_to_edges,
    pixel_values,
    ray_points,
)
from ..geometry.vectors import stack_last
from .additions import apply_additions
from .contacts import DEPTH_DECIMALS, ROUND_OFF_PX, Contacts, occluder_matrix, turn_order
from .end_on import end_on_parts
from .marks import part_edges
from .occlusion import Silhouettes, covered, hidden_hits, part_silhouette, polyline_distance, twins
from .regions import INK, OUTSIDE, RegionMap, region_map
from .settings import RefinementSettings

#: (px) a resumed march starts this far past the ink it leaves: beyond the reach of the march's own
#: look-back for a line's centre, so that it cannot find the line it left again
_PAST_INK = 3.0
#: (px) spacing of the reads along a ray past a dip
_STEP = 0.5
#: (px) ink labels are read at a hit, and this far before and after it (a line centre between two pixels)
_PROBES = np.array([0.0, -0.75, 0.75])


def _rows(values: np.ndarray, index) -> np.ndarray:
    """``values[index]`` for an index array or list along the first axis of an array of two or more
    dimensions, by ``take``: numpy's fancy indexing copies such rows several times slower."""
    return values.take(index, axis=0)


def in_view(items, view: str) -> list:
    """The annotations among ``items`` (None: none) drawn in ``view``."""
    return [item for item in (items or []) if item.view == view]


def _ink_labels(regions: RegionMap, hits, directions) -> np.ndarray:
    """(...) ink labels at hit points, given as (x, y) pairs of (...) arrays like their ray ``directions``;
    a point between two pixels of its line probes along its ray."""
    (x, y), (dx, dy) = hits, directions
    # the hit and its two probes read at once (fewer steps than reading the probes where needed)
    labels, before, after = regions.ink_at((x + np.multiply.outer(_PROBES, dx), y + np.multiply.outer(_PROBES, dy)))
    return np.where(labels == 0, np.maximum(before, after), labels)


def stray_lines(maps, origins, distance, directions, settings: RefinementSettings, *, among=None):
    """For each part, which ink components of its edges are stray lines (see :mod:`.regions`).

    Parameters
    ----------
    maps : c :class:`RegionMap` (parts sharing the view's edges share one object; None for a part not
        ``among``)
    origins : (c, s, 2) float, skeleton pixels
    distance : (c, s, 2) float, first hits along +m and -m (pixels, NaN for none)
    directions : (c, s, 2) float, unit pixel directions of +m
    among : (c,) bool or None, the parts to classify for (the others get None and labels 0)

    Returns
    -------
    stray : list of c (n_ink,) bool arrays, per ink label
    labels : (c, s, 2) int, the ink label of each first hit (0: none)
    outside : (c,) float, the share of each part's skeleton samples on the paper outside the drawing (0
        for a part not ``among``; read from the same labels as the regions)
    """
    c, s = origins.shape[:2]
    stray = [None] * c
    labels = np.zeros((c, s, 2), np.int64)
    outside = np.zeros(c)
    groups: dict[int, list[int]] = {}
    for p, regions in enumerate(maps):
        if among is None or among[p]:
            groups.setdefault(id(regions), []).append(p)
    for members in groups.values():
        regions = maps[members[0]]
        o, d, along = (_rows(a, members) for a in (origins, directions, distance))
        paper = regions.paper_at(o)
        region = regions.regions_of(paper, share=settings.region_share, min_seeds=settings.region_min_seeds)
        on_outside = (paper == regions.root).sum(axis=-1) / s
        enclosed = regions.enclosed(region)
        # a line the part's rays meet on both sides of one sample surrounds the skeleton: an outline
        # ((k, s, 2) arrays per coordinate: numpy loops slowly over a trailing axis of length 2)
        dx, dy = d[..., :1] * SIDE_SIGNS, d[..., 1:] * SIDE_SIGNS
        found = _ink_labels(regions, (o[..., :1] + along * dx, o[..., 1:] + along * dy), (dx, dy))
        both = (found[..., 0] == found[..., 1]) & (found[..., 0] > 0)
        rows, samples = both.nonzero()
        enclosed[rows, found[rows, samples, 0]] = False
        for row, p in enumerate(members):
            stray[p] = enclosed[row]
            labels[p] = found[row]
            outside[p] = on_outside[row]
    return stray, labels, outside


def _continuation_reach(distance, visible, fallback: float) -> np.ndarray:
    """(2 s,) the visible boundary distance around each ray's sample, on its side of the skeleton.

    Interpolated along the skeleton between the samples whose first hit was accepted (held constant past
    the first and last), so that a tapering part is judged by its width near the sample; a side with no
    visible sample takes the other side's (a part seen end-on: its rays all start from one point), and
    with none on either side ``fallback``. ``distance`` (2 s,) interleaves the +m and -m rays; ``visible``
    (2 s,) marks the accepted first hits.
    """
    index = np.arange(len(distance) // 2)
    sides = [
        np.interp(index, index[seen], distance[side::2][seen]) if seen.any() else None
        for side in (0, 1)
        for seen in [visible[side::2]]
    ]
    reach = np.empty(len(distance))
    for side in (0, 1):
        own = sides[side] if sides[side] is not None else sides[1 - side]
        reach[side::2] = fallback if own is None else own
    return reach


def closed_profile(distance, window: int) -> np.ndarray:
    """(..., s, 2) each side's boundary profile, closed along the skeleton over ``window`` samples.

    A grey-level closing (the running maximum, then the running minimum, of the (..., s, 2) hits; NaN
    is no hit and ignored; the ends are held): a dip narrower than the window is filled to the lower of
    the levels on its two sides, a narrowing at least as long as the window is kept, and nothing ever
    comes out lower than the hits. NaN where the window held no hit.
    """
    distance = np.asarray(distance, dtype=np.float64)
    # (fmax drops NaN; comparisons with the infinities rather than np.isneginf and np.isinf: fewer steps)
    up = ndimage.maximum_filter1d(np.fmax(distance, -np.inf), window, axis=-2, mode="nearest")
    up[up == -np.inf] = np.inf
    closed = ndimage.minimum_filter1d(up, window, axis=-2, mode="nearest")
    closed[closed == np.inf] = np.nan
    return closed


def dips(distance, settings: RefinementSettings) -> tuple[np.ndarray, np.ndarray]:
    """Which hits are short dips in their side's boundary profile (a line crossing the part, a crease).

    ``distance`` (..., s, 2): accepted hits. Returns the (..., s, 2) bool hits shorter than
    ``settings.dip_ratio`` times the closed profile (:func:`closed_profile` over the odd number of samples
    nearest to ``settings.dip_span`` times s), and that (..., s, 2) profile.
    """
    s = np.shape(distance)[-2]
    profile = closed_profile(distance, 2 * int(settings.dip_span * s / 2) + 1)
    return distance < settings.dip_ratio * profile, profile


def pass_dips(
    field, regions: RegionMap, marked, origins, directions, distance, short, profile, settings: RefinementSettings
):
    """Move the hits of short dips (:func:`dips`) on to a line beyond them near their side's profile.

    Parameters
    ----------
    field, regions, marked : the part's edges, their :class:`RegionMap` and its edge-mark pixels (or None)
    origins, directions : (r, 2) float, the part's rays, +m and -m interleaved; distance : (r,) float, the
        accepted hits (NaN: none)
    short, profile : (r,) bool and float, :func:`dips` of ``distance``

    Returns
    -------
    distance : (r,) float, each dip replaced by the centre of the first line beyond it whose centre lies
        within ``settings.dip_tolerance`` of the profile (plus 3 px), when the ray meets one before the
        outside of the drawing (a line bordering it is the character's silhouette: never passed) and
        after at most ``settings.max_crossings`` lines; a dip on an edge mark, or with no such line, keeps
        its hit. The ray is read every half pixel, in one pass for all dips.
    """
    distance = distance.copy()
    ray = short.nonzero()[0]
    if marked is not None and ray.size:
        on_mark, inside = pixel_values(marked, origins[ray] + distance[ray, None] * directions[ray])
        ray = ray[~(on_mark & inside)]
    if not ray.size:
        return distance
    target, hit = profile.take(ray), distance.take(ray)
    limit = (1.0 + settings.dip_tolerance) * target + _PAST_INK
    # read from the dip's own line (the first run of ink) to the limit
    along = hit[:, None] + np.arange(0.0, float((limit - hit).max()) + _STEP, _STEP)[None, :]
    classes = regions.classes_at(ray_points(_rows(origins, ray), _rows(directions, ray), along))
    # the ink up to the limit, before the ray first reaches the outside: a line that begins past it is not
    # passed to, and one that begins before it ends before it (the outside is paper)
    ink = (classes == INK) & (along <= limit[:, None]) & np.logical_and.accumulate(classes != OUTSIDE, axis=1)
    off_ink = ~ink  # (made once for both shifts)
    begins, ends = ink.copy(), ink  # (ink's values are not read again)
    begins[:, 1:] &= off_ink[:, :-1]
    ends[:, :-1] &= off_ink[:, 1:]
    # where each run began, as flat indices (fewer steps than indexing rows and columns; before a row's first
    # run they point elsewhere, but no line is found there)
    flat = np.arange(along.size).reshape(along.shape)
    begun = np.maximum.accumulate(np.where(begins, flat, 0), axis=1)
    centre = 0.5 * (along.ravel().take(begun) + along)
    crossed = begins.cumsum(axis=1)  # the dip's own line is the first
    good = ends & (np.abs(centre - target[:, None]) <= (limit - target)[:, None])
    good &= (crossed >= 2) & (crossed <= settings.max_crossings + 1)
    # each ray's first good read, by flat index (a row with none picks its first read, which is not good)
    pick = flat[:, 0] + good.argmax(axis=1)
    found = good.ravel().take(pick)
    distance[ray[found]] = centre.ravel().take(pick[found])
    return distance


def pass_all_dips(fields, maps, edges, origins, directions, distance, settings: RefinementSettings) -> None:
    """:func:`pass_dips` for every part, in place: one read for all the parts sharing the view's edges.

    ``fields``, ``maps``, ``edges``: each of the c parts' edges, :class:`RegionMap` and
    :class:`~ortho_widgets.refinement.marks.PartEdges` (or None); ``origins``, ``directions`` (c, 2 s, 2)
    its rays; ``distance`` (c, s, 2) its hits, updated.
    """
    s = distance.shape[1]
    short, profile = dips(distance, settings)
    groups: dict[int, list[int]] = {}
    for p in short.any(axis=(1, 2)).nonzero()[0]:
        groups.setdefault(id(fields[p]), []).append(p)
    for members in groups.values():
        first = members[0]
        marked = None if edges[first] is None else edges[first].marked
        distance[members] = pass_dips(
            fields[first],
            maps[first],
            marked,
            _rows(origins, members).reshape(-1, 2),
            _rows(directions, members).reshape(-1, 2),
            _rows(distance, members).reshape(-1),
            _rows(short, members).reshape(-1),
            _rows(profile, members).reshape(-1),
            settings,
        ).reshape(len(members), s, 2)


def part_rays(vb: ViewBoundaries) -> tuple[np.ndarray, np.ndarray]:
    """(c, 2 s, 2) origins and unit directions of every part's rays in a view, +m and -m interleaved (made
    once per view: :func:`first_hits` and :func:`refine_view` take them)."""
    c, s = vb.origins.shape[:2]
    # (filled by halves: fewer steps than np.stack)
    directions = np.empty((c, s, 2, 2))
    directions[:, :, 0] = vb.directions
    np.negative(vb.directions, out=directions[:, :, 1])
    return vb.origins.repeat(2, axis=1), directions.reshape(c, 2 * s, 2)


def first_hits(
    view: str, field: EdgeField, parts, boundaries: ViewBoundaries, settings, *, frozen=None, rays=None
) -> list:
    """Steps 1 and 2 of the module, for each part not ``frozen``: its first hits on its own edges.

    A part with marks in the view searches (Eq. 3) its own copy of the edges; then every part's short
    dips are passed (:func:`pass_all_dips`). ``boundaries.distance`` is updated in place. ``rays``:
    :func:`part_rays` of ``boundaries``, if already made. These hits
    depend on the part alone: they are what other parts' refinement reads of it before its turn.
    Returns c :class:`~ortho_widgets.refinement.marks.PartEdges` or None (no marks, or ``frozen``).
    """
    c, s = boundaries.origins.shape[:2]
    frozen = np.zeros(c, bool) if frozen is None else frozen
    edges = [None] * c
    own = (~frozen).nonzero()[0]
    if not own.size:
        return edges
    rays_o, rays_d = part_rays(boundaries) if rays is None else rays
    diagonal = float(np.hypot(*field.shape))
    for p in own:
        marks = in_view(getattr(parts[p], "marks", None), view)
        if marks:
            edges[p] = part_edges(field, marks)
            boundaries.distance[p] = march_to_edges(edges[p].field, rays_o[p], rays_d[p], diagonal).reshape(s, 2)
    fields = [field if edges[p] is None else edges[p].field for p in own]
    distance = _rows(boundaries.distance, own)
    pass_all_dips(
        fields,
        [region_map(f.mask) for f in fields],
        [edges[p] for p in own],
        _rows(rays_o, own),
        _rows(rays_d, own),
        distance,
        settings,
    )
    boundaries.distance[own] = distance
    return edges


def refine_view(
    view: str,
    camera,
    field: EdgeField,
    parts,
    boundaries: ViewBoundaries,
    positions,
    tangents,
    other_widths,
    capped,
    settings: RefinementSettings,
    *,
    edges=None,
    frozen=None,
    settled=None,
    rays=None,
) -> list:
    """Refine the boundaries of every part in one view, in place (steps 2 to 4 of the module).

    Parameters
    ----------
    view : ``"front"`` or ``"side"``
    camera : the view's camera
    field : the view's edges
    parts : the c document parts, in the order of ``boundaries``
    boundaries : the view's :class:`ViewBoundaries`, distance holding each part's first hits
        (:func:`first_hits` done) and first a copy of them; distance and source are updated
    positions, tangents : (c, s, 3) float, skeleton samples (world) and their unit tangents
    other_widths : (c,) float, each part's width in the other view (world units, NaN if unknown)
    capped : (c, s) bool, samples inside a cap that an erosion stroke redraws
        (:func:`~ortho_widgets.refinement.erosion.cap_samples`): left to the interpolation
    edges : c :class:`~ortho_widgets.refinement.marks.PartEdges` or None, from :func:`first_hits`
    frozen : (c,) bool, parts refined already (by an earlier reconstruction): they are not searched
        again, and take their ``settled`` (distance, source), each (c, s, 2), when their turn comes, so
        that they hide and twin the others exactly as in a run that refines them

    Returns
    -------
    warnings : messages naming the part (none for frozen parts)
    """
    vb = boundaries
    c, s = vb.origins.shape[:2]
    if c == 0:
        return []
    frozen = np.zeros(c, bool) if frozen is None else frozen
    edges = [None] * c if edges is None else edges
    vb.hidden = np.full((c, s, 2, 2), np.nan)
    diagonal = float(np.hypot(*field.shape))
    rays_o, rays_d = part_rays(vb) if rays is None else rays
    # rounded, so that parts moved by whole pixels (one depth margin apart) compare alike in any batch
    depth = camera.depth(positions.reshape(-1, 3)).reshape(c, s).round(DEPTH_DECIMALS)
    # a part seen end-on shows the outline of whichever of its sections is widest: its depth is taken
    # as that of its nearest section, so that what lies beside it does not hide it
    facing = np.abs(tangents @ camera.toward)  # (c, s) how much each tangent points at the camera
    end_on = end_on_parts(facing)
    if end_on.any():  # (mostly none: three steps saved)
        depth[end_on] = depth[end_on].max(axis=1, keepdims=True)
    margin = settings.depth_margin_px / camera.pixels_per_unit
    # strokes and region maps of the parts searched (a frozen part's are never read)
    is_frozen = frozen.tolist()
    additions = [
        [] if done else [a.points for a in in_view(getattr(part, "additions", None), view)]
        for part, done in zip(parts, is_frozen, strict=True)
    ]
    caps = [
        [] if done else [e.points for e in in_view(getattr(part, "erosions", None), view)]
        for part, done in zip(parts, is_frozen, strict=True)
    ]
    fields = [field if e is None else e.field for e in edges]
    maps = [None if done else region_map(f.mask) for f, done in zip(fields, is_frozen, strict=True)]
    stray, labels, outside = stray_lines(maps, vb.origins, vb.distance, vb.directions, settings, among=~frozen)

    warnings = []
    for p in (outside >= 0.5).nonzero()[0]:  # (rarely any: a part's hits are looked at only then)
        if not np.isfinite(vb.distance[p]).any():
            continue
        warnings.append(
            f"part {parts[p].name!r}: in the {view} view its skeleton lies mostly outside any closed outline, "
            "so lines inside it are not told apart from its outline (close the outline with an edge mark)"
        )

    # 3. occlusion: which parts may hide which (nearer somewhere, overlapping, not twins)
    twin = twins(
        vb.origins,
        other_widths,
        distance_px=settings.twin_distance_px,
        width_ratio=settings.twin_width_ratio,
        among=~frozen,  # a frozen part's row is never read
    )
    lo, hi = _boxes(vb.origins, vb.directions, vb.distance)
    occluders = occluder_matrix(
        lo, hi, depth.min(axis=1), depth.max(axis=1), twin, tolerance=settings.outline_tolerance_px, margin=margin
    )
    # an end section seen obliquely: its depth half-width times how much the tangent points at the camera
    tilt = facing.take([0, -1], axis=1)  # (take: fancy indexing copies slower)
    # an unknown (NaN) width as 0: np.nan_to_num in fewer steps (a width, a median of hits, is never infinite)
    known_widths = np.where(np.isnan(other_widths), 0.0, other_widths)
    end_height = 0.5 * known_widths[:, None] * tilt * camera.pixels_per_unit
    silhouettes: dict[int, Silhouettes] = {}
    # the frozen parts whose turn has come: their silhouettes are those of their settled boundaries (their
    # rows take them all at once at the end: fewer steps than one row at a time)
    settled_turns: set[int] = set()

    def silhouette(q: int) -> Silhouettes:
        if q not in silhouettes:
            distance = settled[0][q] if q in settled_turns else vb.distance[q]
            silhouettes[q] = part_silhouette(
                q, vb.origins[q], vb.directions[q], distance, depth[q], end_height=end_height[q]
            )
        return silhouettes[q]

    # nearest part first; a part with nothing to pass and no strokes keeps its first hits
    probes = {}
    for p in turn_order(depth).tolist():
        if is_frozen[p]:
            settled_turns.add(p)
            silhouettes.pop(p, None)
            continue
        if not (
            stray[p][labels[p]].any()
            or occluders[p].any()
            or edges[p] is not None
            or additions[p]
            or caps[p]
            or capped[p].any()
        ):
            # its probes: its first hits
            hits = vb.distance[p].reshape(-1)
            probes[p] = _probes(rays_o[p], rays_d[p], hits, depth[p].repeat(2), np.isfinite(hits).nonzero()[0])[1]
            continue
        others = Silhouettes.concatenate(silhouette(q) for q in occluders[p].nonzero()[0])
        doubles = Silhouettes.concatenate(silhouette(q) for q in twin[p].nonzero()[0])
        estimate = 0.5 * other_widths[p] * camera.pixels_per_unit
        distance, passed, span, probes[p] = _march_part(
            fields[p],
            maps[p],
            stray[p],
            labels[p].reshape(-1),
            None if edges[p] is None else edges[p].marked,
            rays_o[p],
            rays_d[p],
            vb.distance[p].reshape(-1).copy(),
            depth[p].repeat(2),
            others,
            doubles,
            settings,
            margin=margin,
            diagonal=diagonal,
            estimate=estimate if np.isfinite(estimate) else diagonal,
        )
        if passed.any():
            # lines seen past an occluder make dips of their own
            short, profile = dips(distance.reshape(s, 2), settings)
            distance = pass_dips(
                fields[p],
                maps[p],
                None if edges[p] is None else edges[p].marked,
                rays_o[p],
                rays_d[p],
                distance,
                short.reshape(-1),
                profile.reshape(-1),
                settings,
            )
        if caps[p]:
            # a line under the part's own erosion stroke is its cap's outline, not its side: the width
            # there comes from the samples before the cap
            hits = rays_o[p] + np.nan_to_num(distance)[:, None] * rays_d[p]
            on_cap = np.min([polyline_distance(hits, stroke) for stroke in caps[p]], axis=0)
            distance[on_cap <= settings.outline_tolerance_px] = np.nan
        in_cap = capped[p].repeat(2)
        distance[in_cap] = np.nan
        source = np.where(np.isfinite(distance), CODE.EDGE, np.where(passed, CODE.OCCLUDED, CODE.INTERPOLATED))
        if edges[p] is not None:
            hits = rays_o[p] + np.nan_to_num(distance)[:, None] * rays_d[p]
            on_mark, inside = pixel_values(edges[p].marked, hits)
            source[np.isfinite(distance) & on_mark & inside] = CODE.MARK
        vb.distance[p] = distance.reshape(s, 2)
        if passed.any():
            # a skeleton sample covered by a nearer part says nothing of where its hidden boundary begins
            covered_origin = hidden_hits(vb.origins[p], depth[p], others, tolerance=ROUND_OFF_PX, margin=margin)
            span[covered_origin.repeat(2)] = np.nan
            # (a hidden sample in a redrawn cap keeps its span: the tube there still reaches past the occluder)
            vb.hidden[p] = np.where((source == CODE.OCCLUDED)[:, None], span, np.nan).reshape(s, 2, 2)
        source[in_cap] = CODE.CAPPED
        vb.source[p] = source.reshape(s, 2).astype(np.int8)
        occluded = np.count_nonzero(source == CODE.OCCLUDED) / source.size
        if occluded > 0.5:
            warnings.append(
                f"part {parts[p].name!r}: {occluded:.0%} of its {view} boundary is hidden behind nearer parts; "
                "interpolated (draw the hidden outline as an addition stroke)"
            )
        # 4. additions
        if additions[p]:
            apply_additions(
                additions[p],
                vb.origins[p],
                vb.directions[p],
                vb.distance[p],
                vb.source[p],
                window=settings.addition_window,
            )
        # its silhouette changed (in any bit: at worst the same one is made again): recomputed if it hides
        # a later part (vb.first: the first hits its turn began with)
        if vb.distance[p].tobytes() != vb.first[p].tobytes():
            silhouettes.pop(p, None)
    if settled_turns:
        vb.distance[frozen], vb.source[frozen] = settled[0][frozen], settled[1][frozen]

    # what others read of each part, and where it reads them (for incremental updates)
    vb.contacts = [None] * c
    for p in (~frozen).nonzero()[0]:
        first = part_silhouette(p, vb.origins[p], vb.directions[p], vb.first[p], depth[p], end_height=end_height[p])
        vb.contacts[p] = Contacts(
            vb.origins[p],
            depth[p],
            float(other_widths[p]),
            lo[p],
            hi[p],
            first,
            silhouette(p),
            probes[p][:, :2],
            probes[p][:, 2],
        )
    return warnings


def _boxes(origins, directions, distance) -> tuple[np.ndarray, np.ndarray]:
    """(c, 2) each part's pixel box (low and high corner) around its (c, s, 2) skeleton ``origins`` and the
    first hits ``distance`` (c, s, 2) along its ``directions`` (c, s, 2) (+m) and their opposite (NaN: none)."""
    c, s = origins.shape[:2]
    # (c, 2 coordinates, ...): numpy reduces slowly over a middle axis followed by a short one
    origins, directions = origins.transpose(0, 2, 1), directions.transpose(0, 2, 1)
    along = (SIDE_SIGNS * distance).transpose(0, 2, 1)  # (c, 2 sides, s)
    extent = np.empty((c, 2, 3, s))  # the hits on either side, then the skeleton (np.concatenate: slower)
    np.add(origins[:, :, None], along[:, None] * directions[:, :, None], out=extent[:, :, :2])
    extent[:, :, 2] = origins
    extent = extent.reshape(c, 2, 3 * s)
    return np.fmin.reduce(extent, axis=2), np.fmax.reduce(extent, axis=2)  # NaN (no hit) ignored


def _probes(origins, directions, distance, depth, ray) -> tuple[tuple[np.ndarray, np.ndarray], np.ndarray]:
    """The hits of the rays ``ray`` ((k,) int) of one part, as (x, y) (each (k,)), and as probes: (k, 3) pixel
    x, y and the depth of their ray's skeleton sample; ``origins``, ``directions`` (r, 2), ``distance`` and
    ``depth`` (r,) of all its rays."""
    hits = ray_points(_rows(origins, ray), _rows(directions, ray), distance.take(ray))
    return hits, stack_last((*hits, depth.take(ray)))


def _march_part(
    field,
    regions,
    stray,
    first_labels,
    marked,
    origins,
    directions,
    distance,
    depth,
    others: Silhouettes,
    doubles: Silhouettes,
    settings: RefinementSettings,
    *,
    margin: float,
    diagonal: float,
    estimate: float,
):
    """March one part's rays on past ignored lines.

    Parameters
    ----------
    field, regions, stray, marked : the part's edges, their :class:`RegionMap`, its stray-line flags per ink
        label and its edge-mark pixels (or None)
    first_labels : (r,) int, the ink labels of the first hits (:func:`stray_lines` read them already)
    origins, directions : (r, 2) float, the part's rays; distance : (r,) float, their first hits
    depth : (r,) float, the depth of each ray's skeleton sample
    others : the silhouettes of the parts that may hide this one; doubles : those of its twins
    estimate : pixels, the part's half width in the other view; the search past an occluder or a stray line goes
        ``settings.passed_reach`` times as far as the part's visible distance around the sample on that
        side (:func:`_continuation_reach`), or as this where nothing on that side is visible

    Returns
    -------
    distance : (r,) float, the accepted hits (NaN: none)
    passed : (r,) bool, rays that passed an occluder
    span : (r, 2) float, pixels: where each ray met its first and its last occluder's line (NaN if none)
    probes : (k, 3) float, every hit that was asked whether another part hides it: pixel x, y and the
        depth of its ray's skeleton sample
    """
    passed = np.zeros(len(distance), bool)
    span = np.full((len(distance), 2), np.nan)
    reach = None
    pending = np.isfinite(distance)
    probes = [np.zeros((0, 3))]
    for crossing in range(settings.max_crossings + 1):
        ray = pending.nonzero()[0]
        if not ray.size:
            break
        hits, asked = _probes(origins, directions, distance, depth, ray)
        probes.append(asked)
        if crossing == 0:
            ink = first_labels.take(ray)
        else:
            ink = _ink_labels(regions, hits, _rows(directions, ray).T)
        skip = stray[ink]
        hidden = np.zeros(len(ray), bool)
        if len(others):
            hidden = hidden_hits(hits, depth[ray], others, tolerance=settings.outline_tolerance_px, margin=margin)
            if len(doubles) and hidden.any():
                at = hidden.nonzero()[0]  # each hit's answer is its own: only the hidden ones are asked
                hidden[at] = ~covered((hits[0][at], hits[1][at]), doubles, tolerance=settings.outline_tolerance_px)
        skip |= hidden
        if marked is not None:
            on_mark, inside = pixel_values(marked, np.column_stack(hits))
            skip &= ~(on_mark & inside)
        go = ray[skip]
        pending[:] = False
        if not go.size:
            break
        if reach is None:
            visible = np.isfinite(distance)
            visible[go] = False
            reach = settings.passed_reach * _continuation_reach(distance, visible, estimate)
        occluded = ray[hidden & skip]
        passed[occluded] = True
        span[occluded, 0] = np.fmin(span[occluded, 0], distance[occluded])
        span[occluded, 1] = distance[occluded]
        if crossing == settings.max_crossings:
            distance[go] = np.nan
            break
        go_origins, go_directions = _rows(origins, go), _rows(directions, go)
        start = line_exits(field, go_origins, go_directions, distance[go]) + _PAST_INK
        limit = reach[go]
        distance[go] = march_to_edges(field, go_origins, go_directions, limit, start)
        pending[go] = np.isfinite(distance[go])
    return distance, passed, span, np.concatenate(probes)
