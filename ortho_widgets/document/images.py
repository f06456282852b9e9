"""Image references of a view: decoding to RGB, ``data:`` URIs, and paths relative to the document folder."""

from __future__ import annotations

import base64
import binascii
import os
import posixpath
from pathlib import Path, PurePosixPath, PureWindowsPath

import cv2
import numpy as np

from .errors import DocumentError

#: the start of an embedded image; the spec allows PNG only
DATA_URI_PREFIX = "data:image/png;base64,"
_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
#: how the error for an image path outside the document's folder ends (the CLI and the studio name their own switch)
OUTSIDE_ADVICE = "pass allow_outside=True to allow it"


def is_data_uri(image: str) -> bool:
    """True for ``data:`` URIs, which :func:`decode_reference` decodes only if base64 images."""
    return image.startswith("data:")


def leaves_folder(image: str) -> bool:
    """True when a path reference is absolute or climbs out of its folder with ``..`` (checked lexically)."""
    if PureWindowsPath(image).drive or PureWindowsPath(image).root or PurePosixPath(image).is_absolute():
        return True
    normal = posixpath.normpath(image.replace("\\", "/"))
    return normal == ".." or normal.startswith("../")


def reference_problem(image, path: str, *, allow_outside: bool) -> str | None:
    """The problem with a view's ``image`` reference (``None`` means in memory and is fine), or None."""
    if image is None:
        return None
    if not isinstance(image, str) or not image:
        return f"{path}: expected a relative path or a data: URI, got {image!r}"
    if is_data_uri(image):
        if not image.startswith(DATA_URI_PREFIX):
            return f"{path}: a data: URI must start {DATA_URI_PREFIX!r} (PNG only), got {image[:40]!r}"
        return None
    if not allow_outside and leaves_folder(image):
        return f"{path}: {image!r} leaves the document's folder; {OUTSIDE_ADVICE}"
    return None


def embedded_bytes(image: str, path: str) -> bytes:
    """The PNG file a ``data:image/png;base64,`` URI holds; :class:`DocumentError` naming ``path`` if it holds none."""
    problem = reference_problem(image, path, allow_outside=True)
    if problem:
        raise DocumentError(problem)
    try:
        data = base64.b64decode(image[len(DATA_URI_PREFIX) :], validate=True)
    except (binascii.Error, ValueError) as error:
        raise DocumentError(f"{path}: the data: URI is not valid base64 ({error})") from None
    if not data.startswith(_PNG_SIGNATURE):
        raise DocumentError(f"{path}: the data: URI does not hold a PNG file (its first bytes are {data[:8]!r})")
    return data


def embedded_problem(image: str, path: str) -> str | None:
    """The problem with the payload of a ``data:image/png;base64,`` URI (base64 of a PNG file), or None."""
    try:
        embedded_bytes(image, path)
    except DocumentError as error:
        return str(error)
    return None


def resolve(image: str, base_dir: Path | None) -> Path:
    """The file a path reference names: relative to ``base_dir`` (the current directory when None)."""
    return Path(base_dir if base_dir is not None else os.getcwd()).joinpath(image)


def reference_bytes(image: str, base_dir: Path | None, what: str) -> bytes:
    """The encoded image bytes of a reference (a file or a data: URI); ``what`` names it in errors."""
    if is_data_uri(image):
        return embedded_bytes(image, what)
    file = resolve(image, base_dir)
    try:
        return file.read_bytes()
    except FileNotFoundError:
        raise DocumentError(f"{what}: file not found: {image!r} (looked in {file.parent})") from None
    except OSError as error:
        raise DocumentError(f"{what}: cannot read {image!r}: {error}") from None


def decode(data: bytes, what: str) -> np.ndarray:
    """Encoded image bytes -> (H, W, 3) uint8 RGB (alpha composited on white, 16-bit scaled to 8)."""
    image = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
    if image is None:
        raise DocumentError(f"{what}: cannot decode the image ({len(data)} bytes)")
    return to_rgb(image, what, bgr=True)


def to_rgb(array, what: str, *, bgr: bool = False) -> np.ndarray:
    """An image array -> a new read-only (H, W, 3) uint8 RGB array.

    Parameters
    ----------
    array : (H, W) gray, (H, W, 3) colour or (H, W, 4) colour with alpha (composited on white);
        uint8, uint16 (scaled by 1/257), bool (True is white) or float in [0, 1]
    what : names the image in errors
    bgr : the channels are OpenCV's BGR(A) order rather than RGB(A)
    """
    image = np.asarray(array)
    if image.ndim == 3 and image.shape[2] == 1:
        image = image[:, :, 0]
    if not (image.ndim == 2 or (image.ndim == 3 and image.shape[2] in (3, 4))) or 0 in image.shape[:2]:
        raise DocumentError(f"{what}: expected an (H, W), (H, W, 3) or (H, W, 4) image, got shape {image.shape}")
    if image.dtype != np.uint8 or image.shape[-1] == 4:
        image = _to_float255(image, what)
        if image.shape[-1] == 4:
            alpha = image[:, :, 3:] / 255.0
            image = image[:, :, :3] * alpha + 255.0 * (1.0 - alpha)
        image = np.clip(np.rint(image), 0, 255).astype(np.uint8)
    if image.ndim == 2:
        image = np.repeat(image[:, :, None], 3, axis=2)
    rgb = np.array(image[:, :, ::-1] if bgr else image, order="C")  # always a copy
    rgb.setflags(write=False)
    return rgb


def _to_float255(image: np.ndarray, what: str) -> np.ndarray:
    if image.dtype == np.uint8:
        return image.astype(np.float64)
    if image.dtype == np.bool_:
        return image.astype(np.float64) * 255.0
    if image.dtype == np.uint16:
        return image / 257.0
    if image.dtype.kind == "f":
        if not np.isfinite(image).all() or image.min() < 0.0 or image.max() > 1.0:
            raise DocumentError(f"{what}: a float image must hold values in [0, 1]")
        return image * 255.0
    raise DocumentError(f"{what}: unsupported image dtype {image.dtype}; use uint8, uint16, bool or float in [0, 1]")


def png_data_uri(rgb: np.ndarray) -> str:
    """(H, W, 3) uint8 RGB -> a ``data:image/png;base64,`` URI (lossless)."""
    ok, encoded = cv2.imencode(".png", np.ascontiguousarray(rgb[:, :, ::-1]))
    if not ok:  # pragma: no cover - OpenCV encodes every uint8 BGR image as PNG
        raise DocumentError("cannot encode the image as PNG")
    return "data:image/png;base64," + base64.b64encode(encoded.tobytes()).decode("ascii")


def embed(data: bytes, what: str) -> str:
    """Encoded image bytes -> a PNG data: URI: PNG files as they are, other formats re-encoded."""
    if data.startswith(_PNG_SIGNATURE):
        return "data:image/png;base64," + base64.b64encode(data).decode("ascii")
    return png_data_uri(decode(data, what))


def rebase(image: str, source: Path | None, target: Path | None) -> str:
    """A path reference relative to folder ``source`` -> the same file relative to ``target``.

    Unchanged when the folders are the same; a POSIX-style relative path otherwise (it may start with
    ``..``; an absolute path when no relative path exists, e.g. another Windows drive).
    """
    src = os.path.abspath(source if source is not None else os.getcwd())
    dst = os.path.abspath(target if target is not None else os.getcwd())
    if src == dst:
        return image
    file = os.path.normpath(os.path.join(src, image))
    try:
        return Path(os.path.relpath(file, dst)).as_posix()
    except ValueError:
        return Path(file).as_posix()
