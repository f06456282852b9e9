"""Front and side line drawings of a mesh, with the calibration of the views they are drawn in."""

from __future__ import annotations

import base64
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from ..geometry.cameras import VIEW_NAMES, Camera, StereoPair
from .pencil import PencilStyle, pencil_drawing
from .zbuffer import ink_coverage, line_pixels, render_depth


@dataclass(frozen=True)
class DrawingDefaults:
    """Defaults of :func:`draw_views`."""

    #: fraction of each image side left blank around the character when ``pixels_per_unit`` is fitted
    margin: float = 0.08
    #: occluding-contour threshold, as a fraction of the mesh's bounding-box diagonal
    depth_jump: float = 0.01
    #: crease threshold: the angle between the normals of two neighbouring visible faces, degrees
    crease_angle: float = 50.0


#: the line weights, creases and pencil style :func:`draw_views` uses unless told otherwise
DEFAULTS = DrawingDefaults()


@dataclass(frozen=True, eq=False)
class Drawings:
    """A front and a side drawing of one mesh and the cameras they were drawn with.

    Attributes
    ----------
    front, side : (H, W, 3) uint8 RGB images
    cameras : the two views; both share ``origin[1]`` and ``pixels_per_unit`` (same pixel row = same world Y)
    silhouettes : ``{"front": (H, W) bool, "side": (H, W) bool}``, the pixels whose centre sees the mesh
    lines : ``{"front": (H, W) bool, "side": (H, W) bool}``, the pixels on either side of every drawn line,
        before any pencil wobble: ground truth for edge extraction
    """

    front: np.ndarray
    side: np.ndarray
    cameras: StereoPair
    silhouettes: dict
    lines: dict

    @property
    def origin(self) -> dict:
        """``{"front": (ox, oy), "side": (ox, oy)}``: the pixel of the world origin in each view."""
        return {name: self.cameras[name].origin for name in VIEW_NAMES}

    @property
    def pixels_per_unit(self) -> dict:
        """``{"front": k, "side": k}``: pixels per world unit in each view (equal)."""
        return {name: self.cameras[name].pixels_per_unit for name in VIEW_NAMES}

    def image(self, view: str) -> np.ndarray:
        """(H, W, 3) uint8: the drawing of ``view`` (``"front"`` or ``"side"``)."""
        if view not in VIEW_NAMES:
            raise KeyError(f"no view named {view!r}; views are 'front' and 'side'")
        return self.front if view == "front" else self.side

    def document_dict(self, *, image_paths: dict | None = None) -> dict:
        """A version-1 document (``docs/document-v1.md``) with both views filled in and no parts.

        Parameters
        ----------
        image_paths : ``{"front": path, "side": path}`` to reference image files relative to the document's
            folder (see :meth:`save_images`); by default the images are embedded as PNG data URIs.
        """
        views = {}
        for name in VIEW_NAMES:
            camera = self.cameras[name]
            view = {
                "image": str(image_paths[name]) if image_paths is not None else _png_data_uri(self.image(name)),
                "origin": [float(camera.origin[0]), float(camera.origin[1])],
                "pixels_per_unit": float(camera.pixels_per_unit),
            }
            if name == "side":
                view["flip"] = bool(camera.flip)
            views[name] = view
        return {"format": "ortho-widgets", "version": 1, "views": views, "parts": []}

    def to_document(self, *, image_paths: dict | None = None, base_dir=None):
        """:meth:`document_dict` as an ``ortho_widgets.document.Document`` (the dict if that is missing).

        ``base_dir`` is the folder that relative ``image_paths`` are relative to.
        """
        try:
            from ..document import Document
        except ImportError:
            return self.document_dict(image_paths=image_paths)
        return Document.from_dict(self.document_dict(image_paths=image_paths), base_dir=base_dir)

    def save_images(self, folder) -> dict:
        """Write ``front.png`` and ``side.png`` into ``folder``; return the document dict that uses them."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        paths = {}
        for name in VIEW_NAMES:
            path = folder / f"{name}.png"
            if not cv2.imwrite(str(path), cv2.cvtColor(self.image(name), cv2.COLOR_RGB2BGR)):
                raise OSError(f"could not write {path}")
            paths[name] = path.name
        return self.document_dict(image_paths=paths)


def draw_views(
    mesh,
    *,
    size=(512, 512),
    pixels_per_unit: float | None = None,
    style: str | PencilStyle = "ink",
    line_width: float = 2.0,
    depth_jump: float = DEFAULTS.depth_jump,
    crease_angle: float = DEFAULTS.crease_angle,
    margin: float = DEFAULTS.margin,
    flip: bool = False,
    seed: int = 0,
) -> Drawings:
    """Draw a mesh as an artist would in a front and a side orthographic view.

    Each view is z-buffered (:func:`~ortho_widgets.synth.zbuffer.render_depth`) and inked where the
    silhouette ends, where depth jumps (occluding contours) and where the surface creases
    (:func:`~ortho_widgets.synth.zbuffer.line_pixels`). Coordinates follow ``ortho_widgets.geometry.cameras``:
    front h = X, side h = -Z (+Z with ``flip``).

    Parameters
    ----------
    mesh : trimesh.Trimesh (or anything with ``vertices`` (n, 3) and ``faces`` (m, 3)), in world coordinates
        (see :func:`~ortho_widgets.synth.normalize_mesh`)
    size : (height, width) of both images, or ``{"front": (height, width), "side": (height, width)}``
    pixels_per_unit : float, the scale of both views; by default the largest that fits the mesh in both
        images with ``margin`` left free on every side
    style : ``"ink"`` (black lines on white), ``"pencil"`` (grey wobbly strokes on uneven paper) or a
        :class:`~ortho_widgets.synth.pencil.PencilStyle`
    line_width : float, pixels (> 0)
    depth_jump : float, occluding-contour threshold as a fraction of the mesh's bounding-box diagonal
    crease_angle : float, degrees between neighbouring visible faces' normals that makes a crease
    margin : float in [0, 0.5), the blank share of each image side when fitting the scale
    flip : bool, draw the side view facing the other way (h = +Z)
    seed : int, seeds the pencil style's randomness (ink drawings do not depend on it)

    Returns
    -------
    Drawings
    """
    if not hasattr(mesh, "vertices") or not hasattr(mesh, "faces"):
        raise TypeError(
            f"mesh must be a trimesh.Trimesh (load files with trimesh.load(path, force='mesh')), "
            f"got {type(mesh).__name__}"
        )
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    if vertices.ndim != 2 or vertices.shape[1] != 3:
        raise ValueError(f"mesh.vertices must have shape (n, 3), got {vertices.shape}")
    if faces.ndim != 2 or faces.shape[1] != 3 or len(faces) == 0:
        raise ValueError(f"mesh.faces must have shape (m, 3) with m > 0, got {faces.shape}")
    if faces.min() < 0 or faces.max() >= len(vertices):
        raise ValueError(f"mesh.faces index vertices 0..{len(vertices) - 1}, got {faces.min()}..{faces.max()}")
    if not np.isfinite(vertices[np.unique(faces)]).all():
        raise ValueError("mesh.vertices: the faces use vertices that hold NaN or infinite values")
    if not line_width > 0:
        raise ValueError(f"line_width must be positive, got {line_width}")
    if not 0 <= margin < 0.5:
        raise ValueError(f"margin must be in [0, 0.5), got {margin}")
    if isinstance(style, str):
        if style not in ("ink", "pencil"):
            raise ValueError(f"style must be 'ink', 'pencil' or a PencilStyle, got {style!r}")
        pencil = PencilStyle() if style == "pencil" else None
    elif isinstance(style, PencilStyle):
        pencil = style
    else:
        raise TypeError(f"style must be 'ink', 'pencil' or a PencilStyle, got {type(style).__name__}")

    shapes = _view_shapes(size)
    used = vertices[np.unique(faces)]
    cameras = _fit_cameras(used, shapes, pixels_per_unit, margin, flip)
    diagonal = float(np.linalg.norm(used.max(axis=0) - used.min(axis=0)))
    rng = np.random.default_rng(seed)
    images, silhouettes, lines = {}, {}, {}
    for name in VIEW_NAMES:
        camera = cameras[name]
        depth = render_depth(vertices, faces, camera, shapes[name])
        marked = line_pixels(
            depth, vertices, faces, camera, depth_jump=depth_jump * diagonal, crease_angle=crease_angle
        )
        coverage = ink_coverage(marked, line_width)
        if pencil is None:
            gray = np.round(255.0 * (1.0 - coverage)).astype(np.uint8)
            images[name] = np.repeat(gray[..., None], 3, axis=2)
        else:
            images[name] = pencil_drawing(coverage, pencil, rng)
        silhouettes[name] = depth.covered
        lines[name] = marked
    return Drawings(images["front"], images["side"], cameras, silhouettes, lines)


def _view_shapes(size) -> dict:
    """``size`` -> ``{"front": (height, width), "side": (height, width)}`` of positive ints."""
    if isinstance(size, dict):
        missing = set(VIEW_NAMES) - set(size)
        if missing:
            raise ValueError(f"size must give both 'front' and 'side', missing {sorted(missing)}")
        shapes = {name: size[name] for name in VIEW_NAMES}
    else:
        shapes = {name: size for name in VIEW_NAMES}
    for name, shape in shapes.items():
        array = np.asarray(shape)
        if array.shape != (2,) or not np.all(array >= 1) or not np.all(array == np.round(array)):
            raise ValueError(f"size of {name} must be (height, width) in whole pixels, got {shape!r}")
        shapes[name] = (int(array[0]), int(array[1]))
    return shapes


def _fit_cameras(points, shapes, pixels_per_unit, margin, flip) -> StereoPair:
    """Cameras that centre the (n, 3) ``points`` in both views, sharing origin row and scale."""
    horizontal = {name: points @ Camera(name, (0.0, 0.0), 1.0, flip).horizontal_axis for name in VIEW_NAMES}
    y_low, y_high = points[:, 1].min(), points[:, 1].max()
    rows = min(shape[0] for shape in shapes.values())
    if pixels_per_unit is None:
        free = 1.0 - 2.0 * margin
        limits = [free * rows / max(y_high - y_low, 1e-12)]
        limits += [free * shapes[n][1] / max(np.ptp(horizontal[n]), 1e-12) for n in VIEW_NAMES]
        pixels_per_unit = min(limits)
    k = float(pixels_per_unit)
    origin_row = rows / 2.0 + k * (y_low + y_high) / 2.0
    cameras = {}
    for name in VIEW_NAMES:
        centre = (horizontal[name].min() + horizontal[name].max()) / 2.0
        cameras[name] = Camera(
            name, (float(shapes[name][1] / 2.0 - k * centre), float(origin_row)), k, flip and name == "side"
        )
    return StereoPair(cameras["front"], cameras["side"])


def _png_data_uri(image: np.ndarray) -> str:
    """(H, W, 3) uint8 RGB -> ``data:image/png;base64,...``."""
    ok, encoded = cv2.imencode(".png", cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
    if not ok:
        raise ValueError("could not encode the image as PNG")
    return "data:image/png;base64," + base64.b64encode(encoded.tobytes()).decode("ascii")
