"""One view of a document: the drawing's image reference and where its pixels sit in the world."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import images
from ._fields import copy_json, extra_problems, is_number, positive_problem, show
from .errors import DocumentError

#: the keys of a view object in the file (spec "Views and coordinates")
VIEW_KEYS = ("image", "origin", "pixels_per_unit", "flip")


@dataclass(eq=False, repr=False)
class ViewSpec:
    """A view: ``image`` reference, ``origin`` pixel of the world origin, ``pixels_per_unit`` scale, ``flip``.

    Pixel ``(x, y)`` (x right, y down, origin at the image's top-left corner) is at horizontal
    ``h = (x - ox) / k`` and ``Y = (oy - y) / k`` (see :mod:`ortho_widgets.geometry.cameras`).

    Parameters
    ----------
    image : a path relative to ``base_dir`` (the document's folder), a ``data:image/...;base64,`` URI,
        or None for an image held only in memory (:meth:`from_array`)
    origin : (2,) float, the pixel ``(ox, oy)`` of the world origin
    pixels_per_unit : float > 0
    flip : bool, side view only: the drawing faces the other way (h = +Z instead of -Z)
    extra : unknown keys of the view object, written back in place
    base_dir : the folder a relative ``image`` is relative to (the current directory when None);
        :class:`Document` sets it to its own ``base_dir``. Not part of the content (``==`` ignores it).
    """

    image: str | None
    origin: tuple[float, float]
    pixels_per_unit: float
    flip: bool = False
    extra: dict = field(default_factory=dict)
    base_dir: Path | None = field(default=None, kw_only=True)
    _pixels: np.ndarray | None = field(default=None, init=False)
    _png_uri: str | None = field(default=None, init=False)
    _name: str = field(default="view", init=False)  # "views.front" once a Document holds it
    _absent: frozenset | None = field(default=None, init=False)  # optional keys the file lacked; None: built in code

    def __post_init__(self) -> None:
        origin = self.origin
        if isinstance(origin, (list, tuple, np.ndarray)) and len(origin) == 2 and all(map(is_number, origin)):
            self.origin = (float(origin[0]), float(origin[1]))
        if is_number(self.pixels_per_unit):
            self.pixels_per_unit = float(self.pixels_per_unit)
        if isinstance(self.flip, np.bool_):
            self.flip = bool(self.flip)
        if self.base_dir is not None:
            self.base_dir = Path(self.base_dir)

    @classmethod
    def from_array(
        cls, array, origin=None, pixels_per_unit=None, *, flip: bool = False, what: str = "array"
    ) -> ViewSpec:
        """A view of an in-memory image (``image`` is None; saving embeds it as a PNG data: URI).

        Parameters
        ----------
        array : (H, W) gray or (H, W, 3) RGB or (H, W, 4) RGBA image, uint8 (see :func:`images.to_rgb`)
        origin : (2,) float; default ``(W / 2, H / 2)``, the image centre
        pixels_per_unit : float; default ``H / 2``, so the image spans Y in [-1, 1]
        what : names the image in errors
        """
        view = cls(None, (0.0, 0.0), 1.0, flip)
        view._pixels = images.to_rgb(array, what)
        height, width = view._pixels.shape[:2]
        view.origin = (width / 2.0, height / 2.0) if origin is None else origin
        view.pixels_per_unit = height / 2.0 if pixels_per_unit is None else pixels_per_unit
        view.__post_init__()
        return view

    # -- pixels -------------------------------------------------------------------------------------
    @property
    def pixels(self) -> np.ndarray:
        """(H, W, 3) uint8 RGB, read-only: decoded from ``image`` on first use, then cached.

        Raises :class:`DocumentError` naming the view and the path when the file is missing or unreadable.
        """
        if self._pixels is None:
            what = f"{self._name}.image"
            if not isinstance(self.image, str):
                raise DocumentError(f"{what}: no image (expected a path or a data: URI, got {show(self.image)})")
            self._pixels = images.decode(images.reference_bytes(self.image, self.base_dir, what), what)
        return self._pixels

    @property
    def shape(self) -> tuple[int, int]:
        """``(H, W)`` of :attr:`pixels`."""
        return self.pixels.shape[:2]

    def image_ref(self, folder: Path | None, *, embed_outside: bool) -> str:
        """The ``image`` value to write into a document stored in ``folder``.

        In-memory images and, with ``embed_outside``, paths that would leave ``folder`` become PNG
        data: URIs; other paths are rebased from :attr:`base_dir` onto ``folder``.
        """
        if self.image is None:
            if self._png_uri is None:
                self._png_uri = images.png_data_uri(self.pixels)
            return self._png_uri
        if images.is_data_uri(self.image):
            return self.image
        image = images.rebase(self.image, self.base_dir, folder)
        if embed_outside and images.leaves_folder(image):
            what = f"{self._name}.image"
            return images.embed(images.reference_bytes(self.image, self.base_dir, what), what)
        return image

    # -- checks -------------------------------------------------------------------------------------
    def camera_problems(self, path: str, *, side: bool) -> list[str]:
        """The problems of ``origin``, ``pixels_per_unit`` and ``flip`` (``side``: this is the side view)."""
        found = [
            _origin_problem(self.origin, f"{path}.origin"),
            positive_problem(self.pixels_per_unit, f"{path}.pixels_per_unit"),
        ]
        if not isinstance(self.flip, bool):
            found.append(f"{path}.flip: expected true or false, got {show(self.flip)}")
        elif self.flip and not side:
            found.append(f"{path}.flip: only the side view can be flipped")
        return [p for p in found if p is not None]

    def problems(self, path: str, *, allow_outside: bool, strict: bool, check_images: bool) -> list[str]:
        """The problems of ``image`` and ``extra``, each naming ``path.field``."""
        found = [images.reference_problem(self.image, f"{path}.image", allow_outside=allow_outside)]
        if check_images and found[0] is None and isinstance(self.image, str):
            if images.is_data_uri(self.image):
                found.append(images.embedded_problem(self.image, f"{path}.image"))
            elif not (file := images.resolve(self.image, self.base_dir)).is_file():
                found.append(f"{path}.image: file not found: {self.image!r} (looked in {file.parent})")
        found += extra_problems(self.extra, VIEW_KEYS, path, strict=strict)
        return [p for p in found if p is not None]

    # -- content ------------------------------------------------------------------------------------
    def __eq__(self, other) -> bool:
        if not isinstance(other, ViewSpec):
            return NotImplemented
        if (self.origin, self.pixels_per_unit, self.flip, self.extra) != (
            other.origin,
            other.pixels_per_unit,
            other.flip,
            other.extra,
        ):
            return False
        if isinstance(self.image, str) and isinstance(other.image, str):
            return self.image == other.image
        # an in-memory image equals any reference that decodes to the same pixels
        try:
            return np.array_equal(self.pixels, other.pixels)
        except DocumentError:
            return False

    __hash__ = None

    def __deepcopy__(self, memo) -> ViewSpec:
        view = ViewSpec(
            self.image,
            self.origin,
            self.pixels_per_unit,
            self.flip,
            copy_json(self.extra),
            base_dir=self.base_dir,
        )
        # the caches are read-only, so the copy can share them
        view._pixels, view._png_uri, view._name, view._absent = (
            self._pixels,
            self._png_uri,
            self._name,
            self._absent,
        )
        return view

    def __repr__(self) -> str:
        image = self.image
        if isinstance(image, str) and len(image) > 48:
            image = f"{image[:30]}...({len(image)} chars)"
        elif image is None:
            image = "<in memory>"
        return (
            f"ViewSpec(image={image!r}, origin={self.origin!r}, pixels_per_unit={self.pixels_per_unit!r}, "
            f"flip={self.flip!r})"
        )


def _origin_problem(origin, path: str) -> str | None:
    if origin is None:
        return f"{path}: missing"
    if not (isinstance(origin, tuple) and len(origin) == 2 and all(isinstance(v, float) for v in origin)):
        return f"{path}: expected 2 numbers [x, y], got {show(origin)}"
    if not np.isfinite(origin).all():
        return f"{path}: must be finite, got {show(list(origin))}"
    return None
