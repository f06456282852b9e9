"""Edge masks of drawings: the pixels of the drawn lines, and a cache that computes each image's mask once.

The boundary search of the base mesh (paper, Eq. 3) marches along rays and stops at the first line it
crosses, so an edge mask here is the set of line pixels themselves (each stroke a connected band a few
pixels wide), not the double response of a gradient detector such as Canny. Method and measurements:
``docs/method.md``.

Images are (H, W) gray, (H, W, 3) RGB or (H, W, 4) RGBA ``uint8`` arrays, indexed ``image[y, x]``
(pixel x right, y down); RGBA is composited on white.
"""

from __future__ import annotations

import hashlib
import weakref
from collections import OrderedDict
from dataclasses import dataclass

import cv2
import numpy as np


@dataclass(frozen=True)
class EdgeConfig:
    """The few parameters of :func:`extract_edges`.

    Darkness is relative to the local paper: ``1 - ink / paper`` with ``ink`` the darkest colour channel
    and ``paper`` the brightness of the paper around the pixel, so it is 0 on paper, 1 on black ink and
    the same for a pencil line in a shadow as in the light.
    """

    #: (px) the widest stroke found whole; a solid fill wider than this is no line (only its soft border
    #: can show): raise it for drawings with solid silhouettes
    max_line_width: int = 15
    #: relative darkness (0..1) a pixel needs to belong to a line, on clean paper. It lies between the
    #: weights that the 3x3 blur gives a black pixel's corner and side neighbours (1/16 and 1/8), so a
    #: pixel belongs to a black line when it shares a side with the ink, not when it only touches a corner
    threshold: float = 0.09
    #: relative darkness (0..1) some pixel of every kept line reaches (hysteresis: faint ends stay attached)
    strong_threshold: float = 0.12
    #: on grainy paper ``threshold`` rises to at least this many times the median relative darkness of the
    #: image (the paper's grain: lines cover far less than half of a drawing) ...
    noise_factor: float = 2.5
    #: ... and ``strong_threshold`` to at least this many times it
    strong_noise_factor: float = 5.0
    #: (px) lines with fewer pixels are dropped as paper grain and specks
    min_area: int = 24

    def __post_init__(self) -> None:
        if int(self.max_line_width) != self.max_line_width or self.max_line_width < 1:
            raise ValueError(f"max_line_width must be a positive integer, got {self.max_line_width}")
        if not 0.0 < self.threshold <= self.strong_threshold < 1.0:
            raise ValueError(
                "thresholds must satisfy 0 < threshold <= strong_threshold < 1, "
                f"got threshold={self.threshold}, strong_threshold={self.strong_threshold}"
            )
        if not 0 <= self.noise_factor <= self.strong_noise_factor:
            raise ValueError(
                "noise factors must satisfy 0 <= noise_factor <= strong_noise_factor, "
                f"got noise_factor={self.noise_factor}, strong_noise_factor={self.strong_noise_factor}"
            )
        if int(self.min_area) != self.min_area or self.min_area < 1:
            raise ValueError(f"min_area must be a positive integer, got {self.min_area}")


def _as_image(image) -> np.ndarray:
    """The image as a uint8 array of shape (H, W), (H, W, 3) or (H, W, 4), else a ValueError."""
    image = np.asarray(image)
    if image.dtype != np.uint8:
        raise ValueError(
            f"image must be a uint8 array, got dtype {image.dtype}; "
            "scale floats in [0, 1] with (image * 255).round().astype(np.uint8)"
        )
    if image.ndim == 3 and image.shape[2] == 1:
        image = image[:, :, 0]
    if not (image.ndim == 2 or (image.ndim == 3 and image.shape[2] in (3, 4))):
        raise ValueError(f"image must have shape (H, W), (H, W, 3) or (H, W, 4), got {image.shape}")
    if image.shape[0] == 0 or image.shape[1] == 0:
        raise ValueError(f"image must not be empty, got shape {image.shape}")
    return image


def _over_white(values: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """(H, W[, C]) uint8 ``values`` composited on white with (H, W) uint8 ``alpha``: v a / 255 + 255 - a."""
    if values.ndim == 3:
        alpha = cv2.merge([alpha] * values.shape[2])
    return cv2.add(cv2.multiply(values, alpha, scale=1 / 255), 255 - alpha)


def to_rgb(image) -> np.ndarray:
    """(H, W), (H, W, 3) or (H, W, 4) uint8 -> (H, W, 3) uint8 RGB; RGBA composited on white."""
    image = _as_image(image)
    if image.ndim == 2:
        return np.repeat(image[:, :, None], 3, axis=2)
    if image.shape[2] == 4:
        return _over_white(image[:, :, :3], image[:, :, 3])
    return image


def ink_intensity(image) -> np.ndarray:
    """(H, W) uint8: the darkest colour channel of each pixel, RGBA composited on white.

    Colour-aware brightness: a red, blue or even yellow line on white is as dark here as a black one,
    since one of its channels is low, while white or grey paper keeps all three high. (Compositing on
    white is monotone per channel, so it commutes with the minimum and is applied to it.)
    """
    image = _as_image(image)
    if image.ndim == 2:
        return image
    ink = np.minimum(np.minimum(image[:, :, 0], image[:, :, 1]), image[:, :, 2])
    if image.shape[2] == 4:
        ink = _over_white(ink, image[:, :, 3])
    return ink


def relative_darkness(image, *, config: EdgeConfig = EdgeConfig()) -> np.ndarray:
    """(H, W) uint8: how much darker than its paper each pixel is, 0 (paper) .. 255 (black ink).

    The paper is the morphological closing of the (3x3-blurred) :func:`ink_intensity` with a square a
    little wider than ``config.max_line_width``: closing removes dark valleys narrower than the square
    and keeps everything else, lighting gradients and steps between paper sheets included, so dividing
    by it flattens uneven light without turning a shadow's border into a line.
    """
    ink = cv2.GaussianBlur(ink_intensity(image), (3, 3), 0)
    side = int(config.max_line_width) + 2
    side += 1 - side % 2  # odd, so the square is centred on the pixel
    kernel = cv2.getStructuringElement(cv2.MORPH_RECT, (side, side))
    paper = cv2.morphologyEx(ink, cv2.MORPH_CLOSE, kernel)
    # 255 * (paper - ink) / paper, rounded; OpenCV's divide gives 0 where paper == 0 (black background)
    return cv2.divide(cv2.subtract(paper, ink), paper, scale=255)


def extract_edges(image, *, config: EdgeConfig = EdgeConfig()) -> np.ndarray:
    """The pixels of the drawn lines (ink, pencil, coloured strokes) of a drawing.

    A pixel is on a line when its :func:`relative_darkness` exceeds ``config.threshold``; a connected
    group of such pixels (8-connectivity) is kept when it has at least ``config.min_area`` pixels and
    one of them exceeds ``config.strong_threshold`` (hysteresis), which drops paper grain and noise
    without breaking a faint stroke's ends off. On grainy paper the thresholds are raised to
    ``config.noise_factor`` and ``config.strong_noise_factor`` times the median darkness (measured on
    every 4th row and column). Lines are not thinned: each stays the band of pixels it covers, and the
    boundary search takes the band's centre. These pixels are the edge set E of Eq. 3.

    Parameters
    ----------
    image : (H, W) gray, (H, W, 3) RGB or (H, W, 4) RGBA uint8 (RGBA composited on white)
    config : thresholds and the widest stroke

    Returns
    -------
    mask : (H, W) bool, True on line pixels
    """
    darkness = relative_darkness(image, config=config)
    grain = float(np.median(darkness[::4, ::4]))
    low = max(255 * config.threshold, config.noise_factor * grain)
    high = max(255 * config.strong_threshold, config.strong_noise_factor * grain)
    candidate = darkness > low
    count, labels = cv2.connectedComponents(candidate.view(np.uint8), connectivity=8, ltype=cv2.CV_32S)
    # work on the candidate pixels only (a few percent of a drawing): cheaper than per-image statistics
    candidate_labels = labels[candidate]
    keep = np.zeros(count, dtype=bool)
    keep[labels[darkness > high]] = True
    keep &= np.bincount(candidate_labels, minlength=count) >= config.min_area
    keep[0] = False  # the background label
    mask = np.zeros(candidate.shape, dtype=bool)
    mask[candidate] = keep[candidate_labels]
    return mask


def edges_image(mask) -> np.ndarray:
    """(H, W) bool edge mask -> (H, W, 3) uint8 picture of it: black lines on white."""
    mask = np.asarray(mask)
    if mask.ndim != 2:
        raise ValueError(f"mask must have shape (H, W), got {mask.shape}")
    gray = np.where(mask.astype(bool), np.uint8(0), np.uint8(255))
    return np.repeat(gray[:, :, None], 3, axis=2)


#: every how many rows the quick fingerprint of :class:`EdgeCache` reads (whole rows, all channels)
_FINGERPRINT_ROW_STEP = 4


def _digest(data: np.ndarray) -> bytes:
    """SHA-1 of an array's bytes with its shape and dtype (SHA-1 is the fastest hashlib digest here)."""
    h = hashlib.sha1(usedforsecurity=False)
    h.update(repr((data.shape, data.dtype.str)).encode())
    h.update(np.ascontiguousarray(data).data)
    return h.digest()


class EdgeCache:
    """Edge masks computed once per image content and :class:`EdgeConfig`, most recent ``maxsize`` kept.

    Masks are keyed by a hash of the whole image. The hash of an array object is remembered while the
    object lives, together with a quick fingerprint (its buffer address and a hash of every 4th row);
    asking again for the same object costs only the fingerprint (about a tenth of an extraction). An
    edit in place that changes no fingerprinted row is not seen: pass a new array, or call
    :meth:`forget`.

    Returned masks are read-only, since they are shared; copy one to edit it.
    """

    def __init__(self, maxsize: int = 32) -> None:
        if int(maxsize) != maxsize or maxsize < 1:
            raise ValueError(f"maxsize must be a positive integer, got {maxsize}")
        self.maxsize = int(maxsize)
        self._masks: OrderedDict[tuple[bytes, EdgeConfig], np.ndarray] = OrderedDict()
        # id(array) -> (weak reference to it, quick fingerprint, full digest)
        self._known: dict[int, tuple[weakref.ref, tuple, bytes]] = {}

    def __len__(self) -> int:
        """How many masks are stored."""
        return len(self._masks)

    def _fingerprint(self, image: np.ndarray) -> tuple:
        rows = image[::_FINGERPRINT_ROW_STEP]
        address = image.__array_interface__["data"][0]
        return (image.shape, image.dtype.str, image.strides, address, _digest(rows))

    def digest(self, image) -> bytes:
        """The content hash that keys ``image``'s masks (remembered for this array object)."""
        image = _as_image(image)
        key = id(image)
        fingerprint = self._fingerprint(image)
        known = self._known.get(key)
        if known is not None and known[0]() is image and known[1] == fingerprint:
            return known[2]
        full = _digest(image)
        try:
            ref = weakref.ref(image, lambda _, key=key: self._known.pop(key, None))
        except TypeError:  # an object without weak references: hash it every time
            return full
        self._known[key] = (ref, fingerprint, full)
        return full

    def get(self, image, *, config: EdgeConfig = EdgeConfig()) -> np.ndarray:
        """:func:`extract_edges` of ``image``, computed on the first call for its content and ``config``.

        Returns
        -------
        mask : (H, W) bool, read-only
        """
        image = _as_image(image)
        key = (self.digest(image), config)
        mask = self._masks.get(key)
        if mask is not None:
            self._masks.move_to_end(key)
            return mask
        mask = extract_edges(image, config=config)
        mask.flags.writeable = False
        self._masks[key] = mask
        while len(self._masks) > self.maxsize:
            self._masks.popitem(last=False)
        return mask

    def forget(self, image) -> None:
        """Drop what is remembered about the array object ``image`` (call after editing it in place)."""
        self._known.pop(id(image), None)

    def clear(self) -> None:
        """Drop every stored mask and hash."""
        self._masks.clear()
        self._known.clear()


#: the process-wide cache behind :func:`edges_for`
edge_cache = EdgeCache()


def edges_for(image, *, config: EdgeConfig = EdgeConfig()) -> np.ndarray:
    """``edge_cache.get(image, config=config)``: the image's (H, W) bool read-only edge mask, cached."""
    return edge_cache.get(image, config=config)
