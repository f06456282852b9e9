"""Known shapes drawn as line drawings: ground truth for the reconstruction tests."""

from __future__ import annotations

import numpy as np
import trimesh

from ortho_widgets.geometry.cameras import Camera, StereoPair
from ortho_widgets.geometry.raster import mesh_silhouette, outline

SIZE = (512, 512)
ORIGIN = (256.0, 480.0)
PIXELS_PER_UNIT = 200.0


def cameras(size=SIZE) -> StereoPair:
    return StereoPair(Camera("front", ORIGIN, PIXELS_PER_UNIT), Camera("side", ORIGIN, PIXELS_PER_UNIT))


def elliptic_tube(centres, in_plane: float, depth: float, ring: int = 256) -> trimesh.Trimesh:
    """A tube along a planar (X, Y) polyline with elliptic sections and flat ends.

    Parameters
    ----------
    centres : (n, 3) float, points of the skeleton, all with Z = 0
    in_plane : semi-axis in the X-Y plane (seen as half the width in the front view)
    depth : semi-axis along Z (seen as half the width in the side view, for a vertical tube)
    """
    centres = np.asarray(centres, dtype=np.float64)
    tangent = np.gradient(centres, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    normal = np.cross([0.0, 0.0, 1.0], tangent)  # in the X-Y plane
    angle = np.linspace(0, 2 * np.pi, ring, endpoint=False)
    offsets = (
        np.cos(angle)[None, :, None] * in_plane * normal[:, None, :]
        + np.sin(angle)[None, :, None] * depth * np.array([0.0, 0.0, 1.0])[None, None, :]
    )
    return _closed_tube(centres, offsets)


def round_tube(centres, radius: float, ring: int = 128) -> trimesh.Trimesh:
    """A tube of circular sections along any (n, 3) polyline (frames carried along it), with flat ends."""
    centres = np.asarray(centres, dtype=np.float64)
    tangent = np.gradient(centres, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    normals = [np.cross(tangent[0], [0.0, 0.0, 1.0] if abs(tangent[0, 2]) < 0.9 else [1.0, 0.0, 0.0])]
    for t in tangent[1:]:
        carried = normals[-1] - t * (normals[-1] @ t)
        normals.append(carried / np.linalg.norm(carried))
    normal = np.array(normals) / np.linalg.norm(normals[0])
    binormal = np.cross(tangent, normal)
    angle = np.linspace(0, 2 * np.pi, ring, endpoint=False)[None, :, None]
    offsets = radius * (np.cos(angle) * normal[:, None, :] + np.sin(angle) * binormal[:, None, :])
    return _closed_tube(centres, offsets)


def _closed_tube(centres: np.ndarray, offsets: np.ndarray) -> trimesh.Trimesh:
    """The closed, outward mesh of (n, ring, 3) section ``offsets`` round (n, 3) ``centres``."""
    ring = offsets.shape[1]
    vertices = np.concatenate(((centres[:, None] + offsets).reshape(-1, 3), centres[[0, -1]]))
    n = len(centres)
    faces = []
    for i in range(n - 1):
        for k in range(ring):
            a, b = i * ring + k, i * ring + (k + 1) % ring
            faces += [[a, b, a + ring], [b, b + ring, a + ring]]
    for k in range(ring):
        faces.append([n * ring, (k + 1) % ring, k])
        last = (n - 1) * ring
        faces.append([n * ring + 1, last + k, last + (k + 1) % ring])
    mesh = trimesh.Trimesh(vertices, np.array(faces), process=False)
    if mesh.volume < 0:
        mesh.invert()
    return mesh


def line_drawing(mask: np.ndarray, width: int = 1) -> np.ndarray:
    """(H, W) bool silhouette -> (H, W, 3) uint8: its outline in black ink on white paper."""
    image = np.full(mask.shape + (3,), 255, np.uint8)
    image[outline(mask, width)] = 0
    return image


def draw(mesh: trimesh.Trimesh, pair: StereoPair, size=SIZE):
    """Front and side drawings of a mesh, and its two silhouettes."""
    masks = {view: mesh_silhouette(mesh, pair[view], size) for view in ("front", "side")}
    return {view: line_drawing(mask) for view, mask in masks.items()}, masks


def document_for(mesh: trimesh.Trimesh, skeleton, size=SIZE):
    """A document with the drawings of ``mesh`` and one part whose key points are ``skeleton``.

    Parameters
    ----------
    skeleton : (n, 3) float, world key points of the part's skeleton (what a user would click)

    Returns
    -------
    doc, masks : the Document and the two true silhouettes
    """
    from ortho_widgets.document import Document, Part

    pair = cameras(size)
    images, masks = draw(mesh, pair, size)
    doc = Document.from_images(images["front"], images["side"], origin=ORIGIN, pixels_per_unit=PIXELS_PER_UNIT)
    skeleton = np.asarray(skeleton, dtype=np.float64)
    doc.parts.append(Part("part", {"front": pair.front.project(skeleton), "side": pair.side.project(skeleton)}))
    return doc, masks


def arc(radius: float, start: float, stop: float, centre=(0.0, 0.0), n: int = 200) -> np.ndarray:
    """(n, 3) points of a circular arc in the X-Y plane (angles in radians)."""
    angle = np.linspace(start, stop, n)
    return np.column_stack((centre[0] + radius * np.cos(angle), centre[1] + radius * np.sin(angle), np.zeros(n)))
