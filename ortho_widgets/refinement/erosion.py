"""End caps: an erosion stroke deforms the nearest cap of its part by Laplacian surface editing.

The paper ("End-caps of generalized cylinder"): with an erosion annotation, "the end-caps surfaces will
be deformed with Laplacian-based editing according to the annotation's shape. Otherwise, surfaces at
the ends of the generalized cylinder are planes." The stroke is the outline the cap should have in the
stroke's view: a dome beyond a skeleton that stops short of a rounded tip, a bevelled or flattened end,
a cut into the tube. Its cap is the end nearest to the stroke (:func:`nearest_end`).

1. **Profile.** The stroke, smoothed along its length (:func:`smooth_stroke`), is expressed in the
   cap's frame: lateral ``x`` along the view's measured direction m (the image perpendicular of the
   skeleton) and height ``h`` along the outward tangent u, from the skeleton's end. It is split where it
   crosses the axis (its highest crossing) into a right half (x > 0) and a left half, each running from
   its rim to the apex, and scaled laterally so that it starts on the tube's outline.
2. **Cap grid.** The planar fan cap is replaced by concentric rings between the end ring and a centre
   vertex, one per profile point resampled by arc length (:func:`capped_tube_faces`), so that the cap
   has vertices to move; the mesh stays closed and outward.
3. **Rotational guess.** The view sees only the cap's silhouette at ``m`` and ``-m``. Each profile
   quantity (ring scale, height) is split into its even part, the same in every direction, and its odd
   part, which tilts the cap along m: ``value(c) = even + odd * c`` with c the vertex's lateral
   coordinate on the end ring, normalised to [-1, 1]. A dome stays a dome seen from the other view (not
   a flat fin), a bevel stays a plane. With strokes in both views at one end, the even parts are blended
   by ``c_front^2`` and ``c_side^2``. The tube rings between the rim and a ring safely below the deepest
   cut are re-spaced along u so that the rim meets the stroke's ends (a cut into the tube, or a tube
   extended up to the stroke).
4. **Laplacian surface editing** (Sorkine, Cohen-Or, Lipman, Alexa, Roessl and Seidel, "Laplacian
   surface editing", SGP 2004), linear, with cotangent weights (:func:`laplacian_edit`). Handles: the cap
   vertices on the four pole meridians, the paper's four poles of a cross-section carried over to the
   cap: the two meridians the stroke's view sees as its silhouette go exactly onto the stroke, the two
   it cannot see keep the rotational profile (with strokes in both views, all four come from strokes).
   Anchors: every vertex outside the region of interest (the cap and the re-spaced rings), which never
   moves. The other vertices of the region move along their normals so that their Laplacian
   coordinates become those of the plane the cap was (zero) and, on the re-spaced rings, stay those of
   the tube: the cap between the meridians is the smoothest surface through them.

A result with a flipped or degenerate face falls back to the guess, and a guess with one to the planar
cap, each with a warning; an end where the tube does not run inward (the skeleton turns back, or bends tighter
than the part is wide: a tube ring to be re-spaced lies beyond the end ring or behind the deepest one) keeps its
planar cap, with a warning. Points are pixels of their view (x right, y down); geometry in world units.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import trimesh
from scipy.sparse.linalg import splu

from ..base_mesh.sweep import tube_faces
from ..geometry.cameras import VIEW_NAMES
from .settings import RefinementSettings

#: a view in which the outward tangent keeps less than this share of its length sees the end end-on
_END_ON = 0.2
#: (px) an erosion stroke shorter than this outlines nothing
_SHORTEST_PX = 2.0
#: relative area below which a triangle is degenerate (times the squared skeleton length)
_DEGENERATE = 1e-12
#: a stroke that starts nearer the axis than this share of the tube's half width is not scaled out to it
_RIM_SHARE = 0.25


# -- topology --------------------------------------------------------------------------------------


def cap_faces(start: int, outer: np.ndarray, steps: int, ring: int, *, first: bool) -> np.ndarray:
    """Faces of a cap grid: ``steps - 1`` new rings inside ``outer`` and a centre vertex.

    Parameters
    ----------
    start : index of the cap's first new vertex; its rings follow ring after ring, then the centre
    outer : (ring,) int, the tube's end ring
    steps : rings from the rim to the apex (1: a fan of the rim around the centre)
    ring : vertices per ring
    first : the cap closes the first end of the tube (its faces turn the other way)

    Returns
    -------
    faces : (2 * ring * (steps - 1) + ring, 3) int64, outward for a tube of :func:`tube_faces` order
    """
    k = np.arange(ring)
    rings = [np.asarray(outer)] + [start + j * ring + k for j in range(steps - 1)]
    centre = start + (steps - 1) * ring
    faces = []
    for o, i in zip(rings[:-1], rings[1:], strict=True):
        o1, i1 = np.roll(o, -1), np.roll(i, -1)
        if first:
            faces += [np.column_stack((i, o1, o)), np.column_stack((i, i1, o1))]
        else:
            faces += [np.column_stack((i, o, o1)), np.column_stack((i, o1, i1))]
    inner = rings[-1]
    fan = (
        (np.full(ring, centre), np.roll(inner, -1), inner)
        if first
        else (np.full(ring, centre), inner, np.roll(inner, -1))
    )
    faces.append(np.column_stack(fan))
    return np.concatenate(faces).astype(np.int64)


def capped_tube_faces(samples: int, ring: int, steps_first: int, steps_last: int) -> np.ndarray:
    """Faces of a tube whose caps are grids of ``steps_first`` and ``steps_last`` rings (1: planar fans).

    Vertex order: the ``samples * ring`` tube vertices, then the first cap's new rings and centre, then
    the last cap's. With both steps 1 this is :func:`~ortho_widgets.base_mesh.sweep.tube_faces`.
    """
    side = tube_faces(samples, ring)[: 2 * ring * (samples - 1)]
    start = samples * ring
    first = cap_faces(start, np.arange(ring), steps_first, ring, first=True)
    start_last = start + (steps_first - 1) * ring + 1
    last = cap_faces(start_last, (samples - 1) * ring + np.arange(ring), steps_last, ring, first=False)
    return np.concatenate((side, first, last))


# -- the stroke as a profile -----------------------------------------------------------------------


def stroke_to_cap_frame(points, camera, origin, lateral, outward):
    """(n, 2) stroke pixels -> (n, 2) world (x along ``lateral``, h along ``outward``) from ``origin``.

    Returns None when the view sees the end end-on, or its lateral axis along the outward one (edge-on):
    then its heights cannot be read.
    """
    mx = camera.directions_to_pixels(lateral[None])[0]
    ux = camera.directions_to_pixels(outward[None])[0]  # foreshortened where the tangent leaves the image
    if np.linalg.norm(ux) < _END_ON * camera.pixels_per_unit:
        return None
    frame = np.column_stack((mx, ux))
    if abs(np.linalg.det(frame)) < _END_ON * np.linalg.norm(mx) * np.linalg.norm(ux):
        return None
    offsets = np.asarray(points, dtype=np.float64) - camera.project(origin[None])[0]
    return np.linalg.solve(frame, offsets.T).T


def _resample(polyline: np.ndarray, count: int) -> np.ndarray:
    """(m, 2) polyline -> (count, 2) points equally spaced by arc length, ends kept."""
    step = np.linalg.norm(np.diff(polyline, axis=0), axis=1)
    arc = np.concatenate(([0.0], np.cumsum(step)))
    if arc[-1] <= 0:
        return np.repeat(polyline[:1], count, axis=0)
    u = np.linspace(0.0, arc[-1], count)
    return np.column_stack([np.interp(u, arc, polyline[:, i]) for i in range(2)])


def half_profiles(xh: np.ndarray):
    """Split a stroke in the cap frame into its right (x > 0) and left halves, each from rim to apex.

    Parameters
    ----------
    xh : (n, 2) float, the stroke as (x, h)

    Returns
    -------
    right, left : (m, 2) float polylines of (|x|, h), starting at the rim and ending at the apex (x = 0);
        a half the stroke does not reach is None. A stroke that never crosses the axis is extended
        level to it.
    """
    x, h = xh[:, 0], xh[:, 1]
    change = np.flatnonzero(np.sign(x[:-1]) * np.sign(x[1:]) < 0)
    touch = np.flatnonzero(x == 0)
    candidates = []  # (h at the crossing, index of the stroke point before it)
    for i in change:
        w = x[i] / (x[i] - x[i + 1])
        candidates.append((h[i] + w * (h[i + 1] - h[i]), i))
    candidates += [(h[i], i) for i in touch]
    if candidates:
        h_apex, i = max(candidates)
        apex = np.array([[0.0, h_apex]])
        before = np.concatenate((xh[: i + 1][xh[: i + 1, 0] != 0], apex))
        after = np.concatenate((apex, xh[i + 1 :][xh[i + 1 :, 0] != 0]))[::-1]
        halves = [piece for piece in (before, after) if len(piece) >= 2]
    else:  # one side only: from the end farther from the axis, then level to the axis
        piece = xh if abs(x[0]) >= abs(x[-1]) else xh[::-1]
        halves = [np.concatenate((piece, [[0.0, piece[-1, 1]]]))]
    right = left = None
    for piece in halves:
        side = np.mean(piece[:-1, 0])
        piece = np.column_stack((np.abs(piece[:, 0]), piece[:, 1]))
        if side >= 0:
            right = piece
        else:
            left = piece
    return right, left


# -- the cap ---------------------------------------------------------------------------------------


def cotangent_laplacian(vertices, faces) -> sp.csr_matrix:
    """(n, n) Laplacian ``I - D^-1 W`` with cotangent weights ``w_ij = (cot a_ij + cot b_ij) / 2``.

    The weights are those of the mesh's own geometry (clamped at a small positive value on obtuse
    triangles), so the Laplacian of a smooth surface points along its normal: unlike uniform weights it
    does not slide vertices over the surface.
    """
    vertices = np.asarray(vertices, dtype=np.float64)
    tri = vertices[faces]
    weights, rows, cols = [], [], []
    for corner in range(3):
        i, j = (corner + 1) % 3, (corner + 2) % 3
        u, v = tri[:, i] - tri[:, corner], tri[:, j] - tri[:, corner]
        cot = np.einsum("ij,ij->i", u, v) / np.maximum(np.linalg.norm(np.cross(u, v), axis=1), 1e-300)
        weights += [0.5 * cot, 0.5 * cot]
        rows += [faces[:, i], faces[:, j]]
        cols += [faces[:, j], faces[:, i]]
    n = len(vertices)
    w = sp.coo_matrix(
        (np.maximum(np.concatenate(weights), 1e-3), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
    ).tocsr()
    degree = np.asarray(w.sum(axis=1)).ravel()
    return (sp.identity(n, format="csr") - sp.diags(1.0 / np.maximum(degree, 1e-300)) @ w).tocsr()


def vertex_normals(vertices, faces) -> np.ndarray:
    """(n, 3) unit area-weighted vertex normals of a triangle mesh."""
    tri = vertices[faces]
    face = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normals = np.zeros_like(vertices)
    for corner in range(3):
        np.add.at(normals, faces[:, corner], face)
    return normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)


def laplacian_edit(vertices, faces, region, handles, targets, *, flat) -> np.ndarray:
    """Linear Laplacian surface editing (Sorkine et al. 2004) along the surface's normals.

    Parameters
    ----------
    vertices : (n, 3) float, the surface before editing
    faces : (m, 3) int
    region : (r,) int, vertices that may move (the region of interest); all others are fixed
    handles : (h,) int, vertices of the region placed exactly at ``targets``
    targets : (h, 3) float
    flat : (f,) int, vertices whose Laplacian coordinates become zero (a plane's: the planar cap the
        erosion replaces); the others keep those of ``vertices``

    Returns
    -------
    vertices : (n, 3) float, edited (NaN at the free vertices when the system is singular, as on a degenerate
        surface). Each free vertex of the region moves along its normal by t_i; the
        t minimise ``sum_i |(L x)_i - delta_i|^2`` over the rows of the region and of its fixed one-ring,
        with the fixed vertices and the handles as hard constraints. L has cotangent weights
        (:func:`cotangent_laplacian`); moving along normals keeps the vertices from sliding over the
        surface, so only its shape changes (a sparse least-squares problem, solved by its normal equations)
    """
    vertices = np.asarray(vertices, dtype=np.float64)
    laplacian = cotangent_laplacian(vertices, faces)
    delta = laplacian @ vertices
    delta[flat] = 0.0
    result = vertices.copy()
    result[handles] = targets
    free = np.setdiff1d(region, handles)
    if not free.size:
        return result
    normals = vertex_normals(vertices, faces)[free]
    rows = np.unique(np.concatenate((region, laplacian[region].indices)))
    system = laplacian[rows]
    columns = system[:, free]
    a = sp.vstack([columns @ sp.diags(normals[:, k]) for k in range(3)]).tocsc()
    rhs = (delta[rows] - system @ result).T.ravel()
    # the normal equations are symmetric positive definite (each free vertex moves along its own unit normal and
    # has its own Laplacian row, so ``a`` has full column rank): SuperLU's symmetric mode factors them without
    # pivoting, two to three times faster than its general mode
    normal = (a.T @ a).tocsc()
    try:
        factor = splu(normal, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True})
    except RuntimeError:  # exactly singular (degenerate faces: a zero normal): no edit, the caller falls back
        result[free] = np.nan
        return result
    result[free] += factor.solve(a.T @ rhs)[:, None] * normals
    return result


def _face_check(vertices, faces, interior, scale) -> bool:
    """Every face has a real area and faces away from the ``interior`` point (no flip, no fold)."""
    tri = vertices[faces]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    area2 = np.linalg.norm(normal, axis=1)
    outward = np.einsum("ij,ij->i", normal, tri.mean(axis=1) - interior)
    return bool(np.all(area2 > _DEGENERATE * scale**2) and np.all(outward > 0))


class _End:
    """One end of a part's tube, with the views' strokes expressed as profiles."""

    def __init__(self, which: int, rings: np.ndarray, centres: np.ndarray, tangents: np.ndarray) -> None:
        # which: 0 the first end, 1 the last; order: the rings from this end inward
        self.order = np.arange(len(rings)) if which == 0 else np.arange(len(rings))[::-1]
        self.origin = centres[self.order[0]]
        self.outward = -tangents[0] if which == 0 else tangents[-1]
        self.rim = rings[self.order[0]] - self.origin  # (ring, 3) end ring offsets
        self.profiles = {}  # view -> (lateral (3,), right (m, 2), left (m, 2))


def _blend(end: _End, steps: int):
    """Ring scales (steps + 1, ring) and heights (steps + 1, ring) of the rotational guess (see the module)."""
    even_s = np.zeros((steps + 1, len(end.rim)))
    even_h = np.zeros_like(even_s)
    odd_s = np.zeros_like(even_s)
    odd_h = np.zeros_like(even_s)
    total = np.zeros(len(end.rim))
    for lateral, right, left in end.profiles.values():
        along = end.rim @ lateral
        a_right, a_left = max(along.max(), 1e-12), max(-along.min(), 1e-12)
        c = np.where(along >= 0, along / a_right, along / a_left)
        r = _resample(right, steps + 1)
        l_ = _resample(left, steps + 1)
        s_r, s_l = r[:, 0] / a_right, l_[:, 0] / a_left
        weight = np.maximum(c**2, 1e-6)
        even_s += np.outer(0.5 * (s_r + s_l), weight)
        even_h += np.outer(0.5 * (r[:, 1] + l_[:, 1]), weight)
        odd_s += np.outer(0.5 * (s_r - s_l), c)
        odd_h += np.outer(0.5 * (r[:, 1] - l_[:, 1]), c)
        total += weight
    return even_s / total + odd_s, even_h / total + odd_h


def _steps(end: _End, spacing: float, settings: RefinementSettings) -> int:
    longest = max(
        float(np.sum(np.linalg.norm(np.diff(piece, axis=0), axis=1)))
        for _, right, left in end.profiles.values()
        for piece in (right, left)
    )
    return int(np.clip(np.ceil(longest / max(spacing, 1e-12)), settings.cap_rings_min, settings.cap_rings_max))


def _profiles_of(end: _End, strokes: dict, cameras, lateral_axes: dict, reach: dict, name: str, warnings: list) -> None:
    """Fill ``end.profiles`` from the strokes chosen for this end (view -> (n, 2) pixels).

    ``reach`` : view -> world units; a profile reaching further out of the end (a view that sees the end nearly
    end-on magnifies its heights) is scaled down to it.
    """
    for view, points in strokes.items():
        lateral, most = lateral_axes[view], reach[view]
        xh = stroke_to_cap_frame(points, cameras[view], end.origin, lateral, end.outward)
        if xh is None:
            warnings.append(
                f"part {name!r}: its erosion stroke in the {view} view is ignored: that view sees the end "
                "end-on or edge-on"
            )
            continue
        right, left = half_profiles(xh)
        if right is None and left is None:
            warnings.append(
                f"part {name!r}: its erosion stroke in the {view} view is ignored: it reaches neither side of "
                "the end's axis"
            )
            continue
        tallest = max(float(np.max(half[:, 1])) for half in (right, left) if half is not None)
        if tallest > most:
            warnings.append(
                f"part {name!r}: its erosion stroke in the {view} view reaches {tallest / most:.1f} times further "
                "out of the end than its radii allow; its heights are scaled down"
            )
            right, left = (None if half is None else half * [1.0, most / tallest] for half in (right, left))
        along = end.rim @ lateral
        rims = (max(along.max(), 1e-12), max(-along.min(), 1e-12))
        apex = (right if right is not None else left)[-1, 1]
        halves = []
        for half, rim in zip((right, left), rims, strict=True):
            if half is None:  # a side the stroke does not reach: straight from the rim to the apex
                half = np.array([[rim, 0.0], [0.0, apex]])
            # a hand-drawn stroke starts near, not on, the tube's outline: its lateral coordinates are
            # scaled so that it starts on it (else the cap's first ring would fold over the rim)
            halves.append(half * [rim / max(half[0, 0], _RIM_SHARE * rim), 1.0])
        end.profiles[view] = (lateral, *halves)


def erode_caps(part, index: int, cameras, skeletons, geometry, mesh, ring: int, settings: RefinementSettings):
    """Deform the caps of one part that its erosion strokes ask for (see the module).

    Parameters
    ----------
    part : the document part (its ``erosions``: strokes with ``view`` and ``points`` (n, 2) pixels)
    index : the part's index in ``skeletons``
    cameras : the document's cameras
    skeletons : the sampled skeletons; geometry : the part's :class:`~ortho_widgets.reconstruct.PartGeometry`
    mesh : the part's base mesh, in :func:`~ortho_widgets.base_mesh.sweep.tube_faces` order
    ring : vertices per ring

    Returns
    -------
    mesh : trimesh.Trimesh, closed and outward (the base mesh when nothing could be done)
    warnings : messages naming the part
    """
    warnings = []
    centres = geometry.positions
    samples = len(centres)
    rings = np.asarray(mesh.vertices[: samples * ring]).reshape(samples, ring, 3)
    lateral_axes = {view: getattr(skeletons, f"m_{view}")[index] for view in VIEW_NAMES}
    # (2, ring, 3) the end rings' offsets; a stroke's reach counts the half-widths its own view sees of the end
    # (a section's largest radius may lie in depth, which that view does not see)
    rims = rings[[0, -1]] - centres[[0, -1], None]
    reach = {
        view: settings.erosion_reach * np.abs(np.einsum("erj,ej->er", rims, axes[[0, -1]])).max(axis=1)
        for view, axes in lateral_axes.items()
    }
    chosen = _strokes_by_end(part, cameras, centres, reach, warnings)
    ends = []
    for which, strokes in enumerate(chosen):
        if not strokes:
            ends.append(None)
            continue
        end = _End(which, rings, centres, geometry.tangents)
        sample = end.order[0]
        axes = {v: a[sample] for v, a in lateral_axes.items()}
        _profiles_of(end, strokes, cameras, axes, {v: r[which] for v, r in reach.items()}, part.name, warnings)
        ends.append(end if end.profiles else None)
    if not any(ends):
        return mesh, warnings
    length = float(np.sum(np.linalg.norm(np.diff(centres, axis=0), axis=1)))
    spacing = length / max(samples - 1, 1)
    ring_spacing = 2.0 * np.pi * float(np.mean(np.linalg.norm(rims, axis=-1))) / ring
    spacing = min(spacing, ring_spacing)
    steps = [1 if end is None else _steps(end, spacing, settings) for end in ends]
    guess = rings.copy()
    caps, regions, flat, handles, targets = [], [], [], [], []
    start = samples * ring
    for which, end in enumerate(ends):
        built = None if end is None else _guess_end(end, guess, steps[which], spacing, settings, part.name, warnings)
        if built is None:  # a planar fan around the end's centre
            ends[which], steps[which] = None, 1
            caps.append(centres[[0, -1][which]][None])
            regions.append(None)
            start += 1
            continue
        cap, tube_rings, pinned = built
        caps.append(cap)
        tube = (tube_rings[:, None] * ring + np.arange(ring)[None]).ravel()
        regions.append(np.concatenate((tube, start + np.arange(len(cap)))))
        flat.append(start + np.arange(len(cap)))
        index, target = pinned
        handles.append(np.where(index >= 0, start + index, end.order[0] * ring + (-1 - index)))
        targets.append(target)
        start += len(cap)
    if not any(ends):
        return mesh, warnings
    faces = capped_tube_faces(samples, ring, steps[0], steps[1])
    vertices = np.concatenate([guess.reshape(-1, 3)] + caps)
    region = np.concatenate([r for r in regions if r is not None])
    handles = np.concatenate(handles).astype(np.intp)
    targets = np.concatenate(targets)
    edited = laplacian_edit(vertices, faces, region, handles, targets, flat=np.concatenate(flat))
    radius = float(np.max(np.linalg.norm(rings - centres[:, None], axis=-1)))

    def sound(candidate) -> bool:
        # each edited end is star-shaped from a point on its axis well inside the tube
        return all(
            _face_check(
                candidate, faces[np.isin(faces, r).any(axis=1)], end.origin - 2.0 * radius * end.outward, length
            )
            for end, r in zip(ends, regions, strict=True)
            if end is not None
        )

    if sound(edited):
        chosen_vertices = edited
    elif sound(vertices):
        chosen_vertices = vertices
        warnings.append(f"part {part.name!r}: the Laplacian editing of its cap folded a face; kept the unedited cap")
    else:
        warnings.append(
            f"part {part.name!r}: its erosion stroke would fold the cap's surface; the cap is left planar "
            "(draw the stroke from the part's outline on one side to the other)"
        )
        return mesh, warnings
    return trimesh.Trimesh(chosen_vertices, faces, process=False, validate=False), warnings


def nearest_end(points, end_pixels) -> int:
    """0 or 1: the end of a part nearest an erosion stroke.

    Parameters
    ----------
    points : (n, 2) float, the stroke's pixels
    end_pixels : (2, 2) float, the pixels of the skeleton's first and last samples in the stroke's view
    """
    points = np.asarray(points, dtype=np.float64)
    return int(np.argmin([np.linalg.norm(points - e, axis=1).mean() for e in end_pixels]))


def cap_samples(part, origins: dict) -> np.ndarray:
    """(s,) bool: the skeleton samples of a part that lie inside a cap its erosion strokes redraw.

    A stroke's points, each given to its nearest skeleton sample in the stroke's view, reach from the
    rim of the cap (the sample nearest the tube side where the stroke starts) to the end; the samples
    strictly beyond the rim belong to the cap, in both views: the lines there are the cap's outline, and
    the tube's width there is carried on from the samples before.

    Parameters
    ----------
    part : a document part (its ``erosions``)
    origins : view -> (s, 2) float, the pixels of its skeleton samples in that view
    """
    return redrawn_samples(part, origins, margin=-1)


def redrawn_samples(part, origins: dict, *, margin: int, view: str | None = None) -> np.ndarray:
    """(s,) bool: the samples from each end an erosion stroke (drawn in ``view``, or in any) redraws, to
    ``margin`` samples past its rim (rim included at 0; -1 gives :func:`cap_samples`). ``origins`` as for
    :func:`cap_samples`."""
    s = len(next(iter(origins.values())))
    inside = np.zeros(s, bool)
    for stroke in getattr(part, "erosions", None) or []:
        if view is not None and stroke.view != view:
            continue
        points = np.asarray(stroke.points, dtype=np.float64)
        samples = origins[stroke.view]
        gap = points[:, None, :] - samples[None]
        nearest = np.argmin(np.einsum("nsj,nsj->ns", gap, gap), axis=1)
        if nearest_end(points, samples[[0, -1]]) == 0:
            inside[: max(nearest.max() + margin + 1, 0)] = True
        else:
            inside[max(nearest.min() - margin, 0) :] = True
    return inside


def smooth_stroke(points, *, spacing: float = 1.0, sigma: float = 2.0) -> np.ndarray:
    """(n, 2) stroke pixels resampled every ``spacing`` pixels and smoothed with a Gaussian of ``sigma``
    pixels along its length (ends kept): a hand-drawn stroke's jitter would otherwise fold the cap."""
    points = np.asarray(points, dtype=np.float64)
    dense = _resample(
        points, max(int(np.ceil(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)) / spacing)) + 1, 2)
    )
    radius = int(np.ceil(3 * sigma / spacing))
    if len(dense) < 2 * radius + 1:
        return dense
    kernel = np.exp(-0.5 * (np.arange(-radius, radius + 1) * spacing / sigma) ** 2)
    kernel /= kernel.sum()
    padded = np.concatenate((2 * dense[:1] - dense[radius:0:-1], dense, 2 * dense[-1:] - dense[-2 : -radius - 2 : -1]))
    return np.column_stack([np.convolve(padded[:, i], kernel, mode="valid") for i in range(2)])


def _strokes_by_end(part, cameras, centres, reach, warnings) -> list:
    """[first end, last end]: view -> the (n, 2) pixels of the longest erosion stroke of that view nearest it.

    ``reach`` : view -> (2,) world distances; a stroke that comes no nearer than that to its end's centre is
    ignored.
    """
    chosen = [{}, {}]
    lengths = [{}, {}]
    for stroke in part.erosions:
        points = np.asarray(stroke.points, dtype=np.float64)
        length = float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))
        if length < _SHORTEST_PX:  # a dab, not an outline: its profile has no shape, only round-off
            warnings.append(
                f"part {part.name!r}: an erosion stroke in the {stroke.view} view is ignored: it is "
                f"{length:.1f} px long, too short to outline a cap"
            )
            continue
        ends = cameras[stroke.view].project(centres[[0, -1]])
        which = nearest_end(points, ends)
        nearest = float(np.min(np.linalg.norm(points - ends[which], axis=1)))
        if nearest > reach[stroke.view][which] * cameras[stroke.view].pixels_per_unit:
            warnings.append(
                f"part {part.name!r}: an erosion stroke in the {stroke.view} view is ignored: it passes no nearer "
                f"than {nearest:.0f} px to either end of the part"
            )
            continue
        if stroke.view in chosen[which]:
            warnings.append(
                f"part {part.name!r}: several erosion strokes in the {stroke.view} view at one end; the longest is used"
            )
            if length <= lengths[which][stroke.view]:
                continue
        chosen[which][stroke.view] = smooth_stroke(points)
        lengths[which][stroke.view] = length
    return chosen


def _guess_end(
    end: _End, guess: np.ndarray, steps: int, spacing: float, settings: RefinementSettings, name: str, warnings: list
):
    """Build one end's rotational guess (see the module); re-spaces ``guess``'s tube rings in place.

    Returns
    -------
    None when the tube does not run inward from the end (``guess`` untouched, a warning), else
    cap : ((steps - 1) * ring + 1, 3) float, the new rings and the centre
    tube_rings : ring indices re-spaced (the region of interest in the tube)
    handles : ((h,) int, (h, 3) float) indices and targets: an index ``i >= 0`` is vertex i of ``cap``,
        ``-1 - k`` is vertex k of the end ring
    """
    ring = len(end.rim)
    scale, height = _blend(end, steps)
    rim_height = height[0]
    heights = np.einsum("irj,j->ir", guess[end.order] - end.origin, end.outward)  # (samples, ring)
    needed = max(0.0, -rim_height.min()) + settings.cap_margin_rings * spacing
    deep = np.flatnonzero(heights.max(axis=1) <= -needed)
    half = len(end.order) // 2
    base = max(min(int(deep[0]) if deep.size else half, half), 1)
    # each re-spaced ring keeps its share of the way from the base ring up to the rim, which it must lie between: a
    # tube that turns back near the end (a ring beyond the rim, or behind the base ring) had its stretch multiplied
    rise = heights[:base] - heights[base]  # (base, ring), the rim's first
    if not (np.all(rise[0] > 0.0) and np.all((rise >= 0.0) & (rise <= rise[0]))):
        warnings.append(
            f"part {name!r}: its erosion stroke is ignored: the tube does not run inward from that end (its "
            "skeleton turns back there, or bends tighter than the part is wide); the cap is left planar"
        )
        return None
    if deep.size and deep[0] > half:
        warnings.append(f"part {name!r}: its erosion stroke cuts deeper than half the part; only that half is edited")
    rim_height = np.maximum(rim_height, heights[base] + 0.25 * spacing)
    moved = heights[base] + rise / rise[0] * (rim_height - heights[base])
    guess[end.order[:base]] += (moved - heights[:base])[..., None] * end.outward
    cap = end.origin + scale[1:-1, :, None] * end.rim[None] + height[1:-1, :, None] * end.outward
    apex = end.origin + float(np.mean(height[-1])) * end.outward
    cap = np.concatenate((cap.reshape(-1, 3), apex[None]))
    # handles on the four pole meridians: the stroke views' silhouettes go onto their strokes; with one
    # view, the two meridians it cannot see keep the rotational profile
    meridians = []
    for lateral, right, left in end.profiles.values():
        along = end.rim @ lateral
        meridians.append((int(np.argmax(along)), _resample(right, steps + 1), lateral, 1.0))
        meridians.append((int(np.argmin(along)), _resample(left, steps + 1), lateral, -1.0))
    if len(end.profiles) == 1:
        unseen = end.rim @ np.cross(end.outward, meridians[0][2])
        meridians += [(int(np.argmax(unseen)), None, None, 0.0), (int(np.argmin(unseen)), None, None, 0.0)]
    indices, targets = [], []
    for k, profile, lateral, side in meridians:
        index = np.arange(steps - 1) * ring + k  # vertex k of cap rings 1 .. steps - 1
        target = cap[index]
        if profile is not None:  # onto the stroke: its lateral and height, the depth kept
            offset = target - end.origin
            target = (
                target
                + (side * profile[1:-1, 0] - offset @ lateral)[:, None] * lateral
                + (profile[1:-1, 1] - offset @ end.outward)[:, None] * end.outward
            )
        indices += [[-1 - k], index]
        targets += [guess[end.order[0], k][None], target]
    indices.append([len(cap) - 1])
    targets.append(apex[None])
    return cap, end.order[:base], (np.concatenate(indices), np.concatenate(targets))
