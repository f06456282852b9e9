"""Compare a reconstruction with ground truth: silhouette IoU, volume IoU (and where it falls short), Chamfer
distance.

A reconstruction is one mesh per part (``docs/document-v1.md``), and parts overlap where they join, so every
metric takes a mesh or a sequence of meshes and measures their union.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from .geometry.cameras import VIEW_NAMES, Camera
from .geometry.raster import iou, silhouette_mask, triangle_fragments

#: cells along the longest side of the common bounding box when ``volume_iou`` voxelises without a pitch
VOXEL_RESOLUTION = 128

_METHODS = ("auto", "boolean", "voxel")


def _mesh_list(meshes, what: str) -> list[trimesh.Trimesh]:
    """A mesh or a sequence of meshes -> a non-empty list of meshes with faces and finite vertices."""
    items = list(meshes) if isinstance(meshes, Sequence) and not isinstance(meshes, str) else [meshes]
    for item in items:
        if not hasattr(item, "vertices") or not hasattr(item, "faces"):
            raise TypeError(f"{what} must be a trimesh.Trimesh or a sequence of them, got {type(item).__name__}")
    items = [item for item in items if len(item.faces) > 0]
    if not items:
        raise ValueError(f"{what} has no faces")
    for item in items:
        if not np.isfinite(np.asarray(item.vertices, dtype=np.float64)).all():
            raise ValueError(f"{what}: its vertices hold NaN or infinite values")
    return items


def _soup(meshes: list) -> tuple[np.ndarray, np.ndarray]:
    """Meshes -> (n, 3) float vertices and (m, 3) int faces of all of them together."""
    vertices, faces, offset = [], [], 0
    for mesh in meshes:
        vertices.append(np.asarray(mesh.vertices, dtype=np.float64))
        faces.append(np.asarray(mesh.faces, dtype=np.int64) + offset)
        offset += len(mesh.vertices)
    return np.concatenate(vertices), np.concatenate(faces)


def _bounds(meshes: list) -> np.ndarray:
    """(2, 3) float: the bounding box of the vertices the meshes' faces use."""
    vertices, faces = _soup(meshes)
    used = vertices[np.unique(faces)]
    return np.stack((used.min(axis=0), used.max(axis=0)))


def silhouette_iou(mesh, camera: Camera, target_mask) -> float:
    """IoU of a mesh's silhouette in ``camera`` with a target mask.

    Parameters
    ----------
    mesh : trimesh.Trimesh or a sequence of them (their union is compared)
    camera : the view (``ortho_widgets.geometry.cameras.Camera``)
    target_mask : (H, W) bool, e.g. ``draw_views(...).silhouettes["front"]``

    Returns
    -------
    float in [0, 1]
    """
    if not isinstance(camera, Camera):
        raise TypeError(f"camera must be one view's Camera (e.g. cameras['front']), got {type(camera).__name__}")
    target = np.asarray(target_mask)
    if target.ndim != 2 or 0 in target.shape:
        raise ValueError(f"target_mask must have shape (H, W) with H, W >= 1, got {target.shape}")
    if target.dtype != bool and not np.isin(target, (0, 1)).all():
        raise ValueError(
            f"target_mask must be a bool mask (or of 0 and 1), got {target.dtype} values such as "
            f"{target[~np.isin(target, (0, 1))].flat[0]!r}: a drawing is not a silhouette"
        )
    target = target.astype(bool)
    vertices, faces = _soup(_mesh_list(mesh, "mesh"))
    return iou(silhouette_mask(vertices, faces, camera, target.shape), target)


def volume_iou(
    mesh_a, mesh_b, *, pitch: float | None = None, resolution: int = VOXEL_RESOLUTION, method: str = "auto"
) -> float:
    """Intersection over union of the volumes that two shapes enclose.

    Parameters
    ----------
    mesh_a, mesh_b : trimesh.Trimesh or a sequence of them; a point is inside a shape when it is inside any
        of its meshes or components (overlapping parts count once)
    pitch : float, voxel edge length for the voxel method; by default the common bounding box's longest side
        divided by ``resolution``
    resolution : int, voxels along the longest side when ``pitch`` is not given
    method : ``"boolean"`` (exact: a union and an intersection with the manifold3d engine; every connected
        component must be a closed, outward-oriented volume), ``"voxel"`` (see :func:`inside_grid`), or
        ``"auto"``: boolean when it applies, otherwise voxel

    Returns
    -------
    float in [0, 1]; ValueError when the voxel method finds no cell inside a shape (open, flat or tiny)
    """
    if method not in _METHODS:
        raise ValueError(f"method must be one of {_METHODS}, got {method!r}")
    a, b = _mesh_list(mesh_a, "mesh_a"), _mesh_list(mesh_b, "mesh_b")
    if method in ("auto", "boolean"):
        parts_a, parts_b = _volume_components(a), _volume_components(b)
        usable = _boolean_engine() and parts_a is not None and parts_b is not None
        if usable:
            return _boolean_iou(parts_a, parts_b)
        if method == "boolean":
            if not _boolean_engine():
                raise RuntimeError("method='boolean' needs the manifold3d package (pip install manifold3d)")
            which = "mesh_a" if parts_a is None else "mesh_b"
            raise ValueError(
                f"method='boolean' needs closed volumes, but a component of {which} is not one; use method='voxel'"
            )
    inside = _common_grid(a, b, pitch=pitch, resolution=resolution)[1]
    inside_a, inside_b = inside(a), inside(b)
    for cells, what in ((inside_a, "mesh_a"), (inside_b, "mesh_b")):
        if not cells.any():
            raise ValueError(
                f"{what} encloses no cell of the voxel grid: it is open or flat (the voxel method needs closed "
                "surfaces), or smaller than a cell (give a smaller pitch)"
            )
    return np.count_nonzero(inside_a & inside_b) / np.count_nonzero(inside_a | inside_b)


def _common_grid(a: list, b: list, *, pitch: float | None, resolution: int):
    """A grid over the common bounding box of two lists of meshes.

    Returns ``(centre_of, inside, inside_box)``: a function from an (nx, ny, nz) bool selection of cells to their
    (n, 3) centres; one from a list of meshes to the (nx, ny, nz) bool cells they fill (:func:`inside_grid`); and
    one from a single mesh to the cells it fills within its own bounding box, as (the box's 3 slices of the grid,
    its bool cells). ``pitch`` and ``resolution`` as in :func:`volume_iou`.
    """
    bounds = np.vstack((_bounds(a), _bounds(b)))
    low, high = bounds.min(axis=0), bounds.max(axis=0)
    if pitch is None:
        if int(resolution) < 1:
            raise ValueError(f"resolution must be a positive number of voxels, got {resolution}")
        pitch = float(np.max(high - low)) / int(resolution)
    pitch = float(pitch)
    if not np.isfinite(pitch) or pitch <= 0:
        raise ValueError(f"pitch must be a positive length, got {pitch}")
    counts = np.maximum(np.ceil((high - low) / pitch).astype(np.int64), 1)
    origin = (low + high) / 2.0 - counts * pitch / 2.0

    def centre_of(cells: np.ndarray) -> np.ndarray:
        return origin + (np.argwhere(cells) + 0.5) * pitch

    def inside(meshes: list) -> np.ndarray:
        return inside_grid(meshes, origin, pitch, counts)

    def inside_box(mesh) -> tuple[tuple[slice, ...], np.ndarray]:
        first, last = (np.floor((corner - origin) / pitch).astype(np.int64) for corner in _bounds([mesh]))
        first = np.clip(first, 0, counts - 1)
        stop = np.clip(last + 1, first + 1, counts)
        cells = inside_grid([mesh], origin + first * pitch, pitch, stop - first)
        return tuple(slice(start, end) for start, end in zip(first, stop, strict=True)), cells

    return centre_of, inside, inside_box


@dataclass(frozen=True)
class VolumeLosses:
    """Where a reconstruction's volume IoU against a reference falls short of 1, on a grid: shares of the union
    of the two, which add up to ``1 - iou``.

    A cell is inside a shape's *visual hull* when its centre projects inside that shape's silhouette in both
    views.

    Attributes
    ----------
    iou : the volume IoU on the grid
    extra_inside : cells the reconstruction fills and the reference does not, inside the reference's visual hull
        (a section's shape or a hidden extent: what the two silhouettes cannot tell)
    extra_outside : the same outside the reference's visual hull (a silhouette too wide)
    missed_sections : reference cells the reconstruction misses inside one part's own visual hull (the sections'
        shape, the ends)
    missed_junctions : reference cells missed inside the reconstruction's visual hull but no single part's
        (between parts)
    missed_outside : reference cells missed outside the reconstruction's visual hull (a silhouette too narrow, a
        part left out)
    extra_by_part : one share per part, in the order given: the cells the reference lacks that this part alone
        fills (which part to fix; cells two parts fill count for neither)
    """

    iou: float
    extra_inside: float
    extra_outside: float
    missed_sections: float
    missed_junctions: float
    missed_outside: float
    extra_by_part: tuple[float, ...]


def volume_losses(parts, reference, cameras, shapes: dict, *, resolution: int = VOXEL_RESOLUTION) -> VolumeLosses:
    """Split a reconstruction's shortfall in volume IoU by where it lies (:class:`VolumeLosses`).

    Parameters
    ----------
    parts : trimesh.Trimesh or a sequence of them, the reconstruction's parts (each part's own visual hull counts)
    reference : trimesh.Trimesh or a sequence of them, closed for a meaningful answer (see :func:`inside_grid`)
    cameras : the two views' cameras, ``cameras["front"]`` and ``cameras["side"]`` (a ``StereoPair``)
    shapes : view -> (H, W), the drawings' sizes in pixels
    resolution : cells along the longest side of the common bounding box

    Returns
    -------
    :class:`VolumeLosses`
    """
    made_parts, truth = _mesh_list(parts, "parts"), _mesh_list(reference, "reference")
    if not all(isinstance(_camera_of(cameras, view), Camera) for view in VIEW_NAMES):
        raise TypeError(
            f"cameras must give both views' Camera, cameras['front'] and cameras['side'] (a StereoPair), "
            f"got {type(cameras).__name__}"
        )
    for view in VIEW_NAMES:
        size = shapes.get(view) if isinstance(shapes, dict) else None
        if size is None or len(size) != 2 or min(int(n) for n in size) < 1:
            raise ValueError(
                f"shapes must give the (H, W) pixels of both views, 'front' and 'side'; {view!r}: {size!r}"
            )
    centre_of, inside, inside_box = _common_grid(made_parts, truth, pitch=None, resolution=resolution)
    made, true_cells = inside(made_parts), inside(truth)
    union = max(np.count_nonzero(made | true_cells), 1)
    boxes = [inside_box(part) for part in made_parts]
    filled_by = np.zeros(made.shape, np.int32)  # how many parts fill each cell
    for box, cells in boxes:
        filled_by[box] += cells
    lone_extra = (filled_by == 1) & made & ~true_cells
    extra_by_part = tuple(float(np.count_nonzero(cells & lone_extra[box]) / union) for box, cells in boxes)

    def silhouettes(meshes: list) -> dict:
        vertices, faces = _soup(meshes)
        return {view: silhouette_mask(vertices, faces, cameras[view], shapes[view]) for view in VIEW_NAMES}

    extra, missed = centre_of(made & ~true_cells), centre_of(true_cells & ~made)
    extra_inside = np.count_nonzero(_in_hull(extra, cameras, silhouettes(truth)))
    own = [silhouettes([part]) for part in made_parts]
    # the reconstruction's silhouette is its parts' together: one rasterisation each
    together = {view: np.logical_or.reduce([masks[view] for masks in own]) for view in VIEW_NAMES}
    in_union = _in_hull(missed, cameras, together)
    in_part = np.zeros(len(missed), bool)
    for masks in own:
        in_part |= _in_hull(missed, cameras, masks)
    return VolumeLosses(
        iou=float(np.count_nonzero(made & true_cells) / union),
        extra_inside=float(extra_inside / union),
        extra_outside=float((len(extra) - extra_inside) / union),
        missed_sections=float(np.count_nonzero(in_part) / union),
        missed_junctions=float(np.count_nonzero(in_union & ~in_part) / union),
        missed_outside=float(np.count_nonzero(~in_union) / union),
        extra_by_part=extra_by_part,
    )


def _camera_of(cameras, view: str):
    """``cameras[view]``, or None when ``cameras`` has no such item."""
    try:
        return cameras[view]
    except (KeyError, TypeError, IndexError):
        return None


def _in_hull(points: np.ndarray, cameras, silhouettes: dict) -> np.ndarray:
    """(n,) bool: which of (n, 3) world ``points`` project inside ``silhouettes`` (view -> (H, W) bool) in both
    views (off the image is outside)."""
    inside = np.ones(len(points), bool)
    for view in VIEW_NAMES:
        mask = silhouettes[view]
        x, y = np.floor(cameras[view].project(points)).astype(np.intp).T
        on = (x >= 0) & (x < mask.shape[1]) & (y >= 0) & (y < mask.shape[0])
        inside &= on
        inside[on] &= mask[y[on], x[on]]
    return inside


def inside_grid(meshes, origin, pitch: float, counts) -> np.ndarray:
    """Which cell centres of a regular grid lie inside a shape, by the winding number along +Z rays.

    Every column of cell centres is a ray along +Z; each face it crosses adds -1 if the face looks along +Z
    (the ray leaves) and +1 otherwise (it enters). A centre is inside when the running sum is positive, so
    overlapping closed components count once. Each mesh is first turned outward if its signed volume is
    negative. A ray through an edge shared by two faces meets one of them
    (:func:`~ortho_widgets.geometry.raster.triangle_fragments`).

    Parameters
    ----------
    meshes : trimesh.Trimesh or a sequence of them, closed and consistently oriented for a meaningful answer
    origin : (3,) float, the corner of the grid (cell (0, 0, 0) has its centre at ``origin + pitch / 2``)
    pitch : float, the cell edge length
    counts : (3,) int, cells along X, Y and Z

    Returns
    -------
    inside : (nx, ny, nz) bool
    """
    origin = np.asarray(origin, dtype=np.float64).reshape(3)
    nx, ny, nz = (int(n) for n in np.asarray(counts).reshape(3))
    vertices, faces = [], []
    offset = 0
    for mesh in _mesh_list(meshes, "meshes"):
        f = np.asarray(mesh.faces, dtype=np.int64)
        v = np.asarray(mesh.vertices, dtype=np.float64)
        tetra = v[f]
        signed = np.einsum("ij,ij->i", tetra[:, 0], np.cross(tetra[:, 1], tetra[:, 2])).sum()
        faces.append((f[:, ::-1] if signed < 0 else f) + offset)
        vertices.append(v)
        offset += len(v)
    vertices, faces = np.concatenate(vertices), np.concatenate(faces)
    grid = (vertices - origin) / pitch  # cell centres at integer + 0.5
    tri = grid[faces]
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    facing_z = np.sign(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])  # the sign of each face normal's Z
    toggles = np.zeros(ny * nx * (nz + 1), np.int32)
    for face, column, weights in triangle_fragments(grid[:, :2], faces, (ny, nx)):
        z = np.einsum("ij,ij->i", weights, tri[face, :, 2])
        first_above = np.clip(np.floor(z - 0.5).astype(np.int64) + 1, 0, nz)
        np.add.at(toggles, column * (nz + 1) + first_above, -facing_z[face].astype(np.int32))
    winding = np.cumsum(toggles.reshape(ny, nx, nz + 1)[:, :, :nz], axis=2)
    return (winding > 0).transpose(1, 0, 2)


def _boolean_engine() -> bool:
    """Whether trimesh has its manifold3d boolean engine."""
    return "manifold" in trimesh.boolean.engines_available


def _volume_components(meshes: list) -> list[trimesh.Trimesh] | None:
    """The connected components of the meshes, or None if one of them is not a closed outward volume."""
    parts = []
    for mesh in meshes:
        faces = np.asarray(mesh.faces, dtype=np.int64)
        adjacency = np.asarray(mesh.face_adjacency, dtype=np.int64).reshape(-1, 2)
        graph = coo_matrix(
            (np.ones(len(adjacency)), (adjacency[:, 0], adjacency[:, 1])), shape=(len(faces), len(faces))
        )
        count, labels = connected_components(graph, directed=False)
        for label in range(count):
            part = trimesh.Trimesh(mesh.vertices, faces[labels == label], process=False)
            part.remove_unreferenced_vertices()
            if not part.is_volume:
                return None
            parts.append(part)
    return parts


def _boolean_iou(parts_a: list, parts_b: list) -> float:
    """Exact volume IoU of the unions of two lists of closed volumes (manifold3d)."""
    union_a = parts_a[0] if len(parts_a) == 1 else trimesh.boolean.union(parts_a, engine="manifold")
    union_b = parts_b[0] if len(parts_b) == 1 else trimesh.boolean.union(parts_b, engine="manifold")
    common = trimesh.boolean.intersection([union_a, union_b], engine="manifold")
    shared = common.volume if len(common.faces) else 0.0
    total = union_a.volume + union_b.volume - shared
    return 1.0 if total <= 0 else float(np.clip(shared / total, 0.0, 1.0))


def chamfer_distance(mesh_a, mesh_b, *, samples: int = 20000, seed: int = 0) -> float:
    """Symmetric Chamfer distance between two surfaces, relative to ``mesh_b``'s size.

    ``samples`` points are drawn uniformly (by area) on each surface; the result is the mean of the two
    directed means of nearest-neighbour distances, divided by the diagonal of ``mesh_b``'s bounding box.

    Parameters
    ----------
    mesh_a, mesh_b : trimesh.Trimesh or a sequence of them (their faces are pooled; faces hidden inside an
        overlap are sampled too)
    samples : int, points per surface
    seed : int, seeds the sampling (the same seed for both, so identical surfaces give exactly 0)

    Returns
    -------
    float >= 0
    """
    if int(samples) < 1:
        raise ValueError(f"samples must be a positive number of points, got {samples}")
    a = trimesh.util.concatenate(_mesh_list(mesh_a, "mesh_a"))
    b_list = _mesh_list(mesh_b, "mesh_b")
    b = trimesh.util.concatenate(b_list)
    points_a, _ = trimesh.sample.sample_surface(a, int(samples), seed=seed)
    points_b, _ = trimesh.sample.sample_surface(b, int(samples), seed=seed)
    a_to_b = cKDTree(points_b).query(points_a)[0]
    b_to_a = cKDTree(points_a).query(points_b)[0]
    bounds = _bounds(b_list)
    diagonal = float(np.linalg.norm(bounds[1] - bounds[0]))
    if diagonal == 0:
        raise ValueError("mesh_b has an empty bounding box: its size cannot normalise the distance")
    return 0.5 * (a_to_b.mean() + b_to_a.mean()) / diagonal
