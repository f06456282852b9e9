"""What an artist inks in one orthographic view: a z-buffer and the lines it shows.

Lines sit on the cracks between neighbouring pixels where
* coverage changes (the silhouette outline, including holes such as the gap between an arm and the body),
* depth jumps (occluding contours: an arm over the torso), or
* the visible surface folds (creases: the normals of the two pixels' faces differ by a sharp angle).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..geometry.cameras import Camera
from ..geometry.raster import triangle_fragments


@dataclass(frozen=True)
class DepthImage:
    """A z-buffer of one view.

    Attributes
    ----------
    depth : (H, W) float, ``Camera.depth`` (larger is nearer), ``-inf`` where empty
    face : (H, W) int, the visible face at each pixel centre, ``-1`` where empty
    """

    depth: np.ndarray
    face: np.ndarray

    @property
    def covered(self) -> np.ndarray:
        """(H, W) bool: pixels whose centre sees the mesh (its silhouette)."""
        return self.face >= 0


def render_depth(vertices, faces, camera: Camera, shape) -> DepthImage:
    """Z-buffer a triangle mesh: the nearest face and its depth at every pixel centre.

    Parameters
    ----------
    vertices : (n, 3) float, world coordinates
    faces : (m, 3) int
    camera : the view
    shape : (height, width)
    """
    vertices = np.asarray(vertices, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    height, width = int(shape[0]), int(shape[1])
    vertex_depth = camera.depth(vertices)
    depth = np.full(height * width, -np.inf)
    fragments = []
    for face, pixel, weights in triangle_fragments(camera.project(vertices), faces, (height, width)):
        z = np.einsum("ij,ij->i", weights, vertex_depth[faces[face]])
        np.maximum.at(depth, pixel, z)
        fragments.append((face, pixel, z))
    visible = np.full(height * width, -1, np.int64)
    for face, pixel, z in fragments:
        nearest = z == depth[pixel]
        visible[pixel[nearest]] = face[nearest]
    return DepthImage(depth.reshape(height, width), visible.reshape(height, width))


def line_pixels(
    image: DepthImage, vertices, faces, camera: Camera, *, depth_jump: float, crease_angle: float
) -> np.ndarray:
    """(H, W) bool: the pixels on either side of every line crack of a z-buffered view.

    Parameters
    ----------
    image : the view's z-buffer (:func:`render_depth`)
    vertices : (n, 3) float, faces : (m, 3) int, camera : as given to :func:`render_depth`
    depth_jump : float, world units: an occluding contour separates two covered neighbours when neither
        pixel's face plane, extended by one pixel, comes within this distance of the other's depth
    crease_angle : float, degrees: a crease separates two covered neighbours on different faces whose
        normals (turned toward the camera) differ by more than this
    """
    vertices = np.asarray(vertices, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    triangles = vertices[faces]
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.divide(normals, length, out=np.zeros_like(normals), where=length > 0)
    toward_camera = camera.toward
    normals *= np.where(normals @ toward_camera < 0, -1.0, 1.0)[:, None]
    gradient = _depth_gradients(camera.project(vertices)[faces], camera.depth(vertices)[faces])
    cos_crease = np.cos(np.radians(crease_angle))

    covered = image.covered
    face = np.maximum(image.face, 0)
    marked = np.zeros(covered.shape, bool)
    for axis in (0, 1):  # neighbours below (pixel y grows), then to the right (x grows)
        p = (slice(None, -1), slice(None)) if axis == 0 else (slice(None), slice(None, -1))
        q = (slice(1, None), slice(None)) if axis == 0 else (slice(None), slice(1, None))
        step = 1 - axis  # the gradient component along this axis: (d/dx, d/dy)
        fp, fq = face[p], face[q]
        both = covered[p] & covered[q]
        zp, zq = np.where(both, image.depth[p], 0.0), np.where(both, image.depth[q], 0.0)
        residual_p = np.abs(zq - zp - gradient[fp, step])
        residual_q = np.abs(zp - zq + gradient[fq, step])
        jump = np.minimum(residual_p, residual_q) > depth_jump
        crease = (fp != fq) & (np.einsum("...i,...i->...", normals[fp], normals[fq]) < cos_crease)
        flagged = (covered[p] != covered[q]) | (both & (jump | crease))
        marked[p] |= flagged
        marked[q] |= flagged
    return marked


def _depth_gradients(pixels, depth) -> np.ndarray:
    """(m, 3, 2) projected triangles and (m, 3) vertex depths -> (m, 2) depth change per pixel along x and y.

    Edge-on triangles (zero projected area) get a zero gradient; they are never visible.
    """
    e1, e2 = pixels[:, 1] - pixels[:, 0], pixels[:, 2] - pixels[:, 0]
    d1, d2 = depth[:, 1] - depth[:, 0], depth[:, 2] - depth[:, 0]
    area2 = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    gx = d1 * e2[:, 1] - d2 * e1[:, 1]
    gy = e1[:, 0] * d2 - e2[:, 0] * d1
    safe = np.where(area2 != 0, area2, 1.0)
    return np.where(area2[:, None] != 0, np.column_stack((gx, gy)) / safe[:, None], 0.0)


def ink_coverage(marked: np.ndarray, line_width: float) -> np.ndarray:
    """(H, W) bool crack pixels -> (H, W) float32 in [0, 1]: anti-aliased lines ``line_width`` pixels wide.

    A marked pixel's centre is half a pixel from its crack, so a pixel at distance d from the nearest marked
    pixel is about d + 0.5 from the line's centre and is covered by ``clip(line_width / 2 - d, 0, 1)``.
    """
    if not np.any(marked):
        return np.zeros(marked.shape, np.float32)
    distance = cv2.distanceTransform((~marked).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    return np.clip(line_width / 2.0 - distance, 0.0, 1.0).astype(np.float32)
