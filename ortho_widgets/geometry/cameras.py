"""The two orthographic cameras of a document and the epipolar constraint between them.

Coordinate conventions, written once (``docs/method.md`` repeats them):

* pixel ``(x, y)``: x to the right, y down, origin at the image's top-left corner;
* world ``(X, Y, Z)``: X right, Y up, Z toward the front camera;
* a view with ``origin = (ox, oy)`` and ``pixels_per_unit = k`` puts pixel ``(x, y)`` at the
  horizontal coordinate ``h = (x - ox) / k`` and at ``Y = (oy - y) / k``;
* front view: ``h = X``; side view: ``h = -Z`` (``h = +Z`` with ``flip``). This is the paper's
  Eq. 2 special case: ``(x1, y1)`` in front and ``(x2, y2)`` in side is the 3D point ``(x1, y1, -x2)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .vectors import stack_last

VIEW_NAMES = ("front", "side")


def other_view(view: str) -> str:
    """The view that is not ``view``."""
    return "side" if view == "front" else "front"


@dataclass(frozen=True)
class Camera:
    """One orthographic view: where its pixels sit in the world.

    Parameters
    ----------
    name : ``"front"`` or ``"side"``
    origin : (2,) float, the pixel of the world origin
    pixels_per_unit : float, pixels per world unit (> 0)
    flip : bool, side view only: the drawing faces the other way (h = +Z)
    """

    name: str
    origin: tuple[float, float]
    pixels_per_unit: float
    flip: bool = False

    def __post_init__(self) -> None:
        if self.name not in VIEW_NAMES:
            raise ValueError(f"camera name must be 'front' or 'side', got {self.name!r}")
        if not np.isfinite(self.pixels_per_unit) or self.pixels_per_unit <= 0:
            raise ValueError(f"{self.name}.pixels_per_unit must be a positive number, got {self.pixels_per_unit}")

    @classmethod
    def from_spec(cls, name: str, spec) -> Camera:
        """The camera of a document view (anything with ``origin``, ``pixels_per_unit``, ``flip``)."""
        return cls(
            name,
            (float(spec.origin[0]), float(spec.origin[1])),
            float(spec.pixels_per_unit),
            bool(getattr(spec, "flip", False)) if name == "side" else False,
        )

    # -- axes -------------------------------------------------------------------------------------
    @property
    def horizontal_axis(self) -> np.ndarray:
        """(3,) float: the world direction of +h (front +X, side -Z, flipped side +Z)."""
        if self.name == "front":
            return np.array([1.0, 0.0, 0.0])
        return np.array([0.0, 0.0, 1.0 if self.flip else -1.0])

    # -- conversions ------------------------------------------------------------------------------
    def pixels_to_plane(self, pixels) -> np.ndarray:
        """(n, 2) pixels -> (n, 2) world ``(h, Y)`` in this view's image plane."""
        return np.column_stack(self.plane_coordinates(pixels))

    def plane_coordinates(self, pixels) -> tuple[np.ndarray, np.ndarray]:
        """(n, 2) pixels -> their world h and Y in this view's image plane, (n,) each."""
        p = _as_points(pixels, 2, "pixels")
        k = self.pixels_per_unit
        return (p[:, 0] - self.origin[0]) / k, (self.origin[1] - p[:, 1]) / k

    def plane_to_pixels(self, plane) -> np.ndarray:
        """(n, 2) world ``(h, Y)`` -> (n, 2) pixels."""
        q = _as_points(plane, 2, "plane points")
        return np.column_stack(self._pixels_of(q[:, 0], q[:, 1]))

    def _pixels_of(self, h, y) -> tuple[np.ndarray, np.ndarray]:
        """The pixels' x and y of world image-plane coordinates ``h`` and ``Y`` (arrays of one shape)."""
        k = self.pixels_per_unit
        return h * k + self.origin[0], self.origin[1] - y * k

    def project(self, points) -> np.ndarray:
        """(n, 3) world points -> (n, 2) pixels of this view (orthographic)."""
        return np.column_stack(self.pixel_coordinates(_as_points(points, 3, "points")))

    def pixel_coordinates(self, points) -> tuple[np.ndarray, np.ndarray]:
        """(..., 3) world points -> their pixels' x and y, each (...) (:meth:`project` without stacking them:
        numpy loops over a trailing axis of length 2 slowly)."""
        v = np.asarray(points, dtype=np.float64)
        flat = v.reshape(-1, 3)
        x, y = self._pixels_of(flat @ self.horizontal_axis, flat[:, 1])
        return x.reshape(v.shape[:-1]), y.reshape(v.shape[:-1])

    def directions_to_pixels(self, directions) -> np.ndarray:
        """(n, 3) world directions -> (n, 2) pixel-space directions (scaled by pixels_per_unit)."""
        return np.column_stack(self.pixel_direction_coordinates(_as_points(directions, 3, "directions")))

    def pixel_direction_coordinates(self, directions) -> tuple[np.ndarray, np.ndarray]:
        """(..., 3) world directions -> the x and y of their pixel-space directions (scaled by
        pixels_per_unit), each (...)."""
        d = np.asarray(directions, dtype=np.float64)
        flat = d.reshape(-1, 3)
        k = self.pixels_per_unit
        x = (flat @ self.horizontal_axis) * k
        y = -flat[:, 1] * k
        return x.reshape(d.shape[:-1]), y.reshape(d.shape[:-1])

    @property
    def toward(self) -> np.ndarray:
        """(3,) float: the world direction toward this camera: front +Z; side +X (its picture's right is
        -Z, so it stands on +X), or -X when flipped."""
        if self.name == "front":
            return np.array([0.0, 0.0, 1.0])
        return np.array([-1.0 if self.flip else 1.0, 0.0, 0.0])

    def depth(self, points) -> np.ndarray:
        """(n,) distance toward this camera (larger is nearer; see :attr:`toward`)."""
        return _as_points(points, 3, "points") @ self.toward

    def pixel_row(self, y_world) -> np.ndarray:
        """World Y -> pixel row (the epipolar line of a point is this row in the other view)."""
        return self.origin[1] - np.asarray(y_world, dtype=np.float64) * self.pixels_per_unit


def _as_points(points, dim: int, what: str) -> np.ndarray:
    p = np.asarray(points, dtype=np.float64)
    if p.ndim == 1 and p.shape[0] == dim:
        p = p[None, :]
    if p.ndim != 2 or p.shape[1] != dim:
        raise ValueError(f"{what} must have shape (n, {dim}), got {p.shape}")
    return p


@dataclass(frozen=True)
class StereoPair:
    """The front and side cameras together: 3D key points and epipolar lines."""

    front: Camera
    side: Camera

    def __getitem__(self, name: str) -> Camera:
        if name == "front":
            return self.front
        if name == "side":
            return self.side
        raise KeyError(f"no view named {name!r}; views are 'front' and 'side'")

    def other(self, name: str) -> Camera:
        """The camera that is not ``name``."""
        return self.side if self[name] is self.front else self.front

    def triangulate(self, front_pixels, side_pixels) -> tuple[np.ndarray, np.ndarray]:
        """Corresponding (n, 2) front and side pixels -> ((n, 3) world points, (n,) Y disagreement in pixels).

        X comes from the front view, Z from the side view, Y is the mean of the two (the document spec);
        the disagreement is measured in pixels of the finer view (the larger ``pixels_per_unit``), so that
        "within 1 pixel" holds in both views whichever is the front.
        """
        front_h, front_y = self.front.plane_coordinates(front_pixels)
        side_h, side_y = self.side.plane_coordinates(side_pixels)
        if front_h.shape != side_h.shape:
            raise ValueError(
                f"front has {len(front_h)} points, side has {len(side_h)}: they must correspond one to one"
            )
        y = 0.5 * (front_y + side_y)
        z = side_h * self.side.horizontal_axis[2]
        points = stack_last((front_h, y, z))
        return points, np.abs(front_y - side_y) * max(self.front.pixels_per_unit, self.side.pixels_per_unit)

    def image_box(self, shapes: dict) -> tuple[np.ndarray, np.ndarray]:
        """The world box the two images span: X across the front image, Z across the side image, Y where
        both images' rows reach (each view shows the whole character, so nothing of it lies outside).

        Parameters
        ----------
        shapes : view name -> (height, width) of its image, in pixels

        Returns
        -------
        low, high : (3,) float
        """
        spans = {}  # view -> (h at column 0, h at the last column's edge), (Y at the bottom edge, Y at row 0)
        for view in VIEW_NAMES:
            camera, (height, width) = self[view], shapes[view]
            (x0, y0), k = camera.origin, camera.pixels_per_unit
            spans[view] = (-x0 / k, (width - x0) / k), ((y0 - height) / k, y0 / k)
        x, front_y = spans["front"]
        side_h, side_y = spans["side"]
        z = sorted(h * self.side.horizontal_axis[2] for h in side_h)
        low = np.array([x[0], max(front_y[0], side_y[0]), z[0]])
        high = np.array([x[1], min(front_y[1], side_y[1]), z[1]])
        return low, high

    def epipolar_row(self, view: str, pixels) -> np.ndarray:
        """(n, 2) pixels in ``view`` -> (n,) the pixel row of their epipolar lines in the other view."""
        plane = self[view].pixels_to_plane(pixels)
        return self.other(view).pixel_row(plane[:, 1])

    def snap_to_epipolar(self, view: str, pixels, reference) -> np.ndarray:
        """Move (n, 2) ``pixels`` of ``view`` onto the epipolar lines of (n, 2) ``reference`` pixels of the other view.

        Only y changes: a vertex under the epipolar lock moves along its epipolar line (a pixel row).
        """
        p = _as_points(pixels, 2, "pixels").copy()
        other = "side" if self[view] is self.front else "front"
        p[:, 1] = self.epipolar_row(other, reference)
        return p
