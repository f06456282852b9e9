"""Paper and pencil: turn clean line coverage into a drawing that looks scanned, for edge extraction tests."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np


@dataclass(frozen=True)
class PencilStyle:
    """How a pencil drawing on paper looks. Tones are fractions of white; lengths are pixels.

    Pass an instance as ``draw_views(..., style=PencilStyle(...))`` to change one of them.
    """

    #: mean brightness of the paper
    paper: float = 0.88
    #: peak-to-peak brightness of the paper's light gradient across the image
    light_gradient: float = 0.08
    #: standard deviation of the paper's blotchy low-frequency tone
    blotches: float = 0.02
    #: standard deviation of the paper's grain (pixel noise, slightly blurred)
    grain: float = 0.025
    #: (3,) RGB tint of the paper (warm grey)
    tint: tuple[float, float, float] = (1.0, 0.985, 0.95)
    #: how much of the paper's brightness a fully pressed stroke removes
    graphite: float = 0.7
    #: largest share of the darkness that the pressure variation along a stroke takes away
    pressure_variation: float = 0.4
    #: standard deviation of the stroke's displacement (wobble)
    wobble: float = 1.2
    #: the wobble's wavelength
    wobble_scale: float = 28.0
    #: darkness of a second, independently wobbling pass over every stroke (sketchy redrawing); 0 for none
    second_pass: float = 0.35


def smooth_noise(shape, scale: float, rng: np.random.Generator) -> np.ndarray:
    """(H, W) float32 noise with features about ``scale`` pixels wide, zero mean and unit standard deviation.

    Gaussian noise on a coarse grid, upsampled with bicubic interpolation.
    """
    height, width = int(shape[0]), int(shape[1])
    coarse = rng.standard_normal((max(2, int(np.ceil(height / scale)) + 2), max(2, int(np.ceil(width / scale)) + 2)))
    field = cv2.resize(coarse.astype(np.float32), (width, height), interpolation=cv2.INTER_CUBIC)
    std = field.std()
    return (field - field.mean()) / (std if std > 0 else 1.0)


def paper(shape, style: PencilStyle, rng: np.random.Generator) -> np.ndarray:
    """(H, W) float32 brightness of blank paper: a light gradient, blotches and grain."""
    height, width = int(shape[0]), int(shape[1])
    angle = rng.uniform(0, 2 * np.pi)
    y, x = np.mgrid[0:height, 0:width].astype(np.float32)
    along = (x - width / 2) * np.cos(angle) + (y - height / 2) * np.sin(angle)
    span = max(float(np.abs(along).max()), 1.0)
    tone = style.paper + 0.5 * style.light_gradient * along / span
    tone += style.blotches * smooth_noise(shape, max(height, width) / 5, rng)
    grain = cv2.GaussianBlur(rng.standard_normal((height, width)).astype(np.float32), (0, 0), 0.7)
    tone += style.grain * grain / max(float(grain.std()), 1e-6)
    return tone.astype(np.float32)


def _wobbled(coverage: np.ndarray, style: PencilStyle, rng: np.random.Generator) -> np.ndarray:
    """``coverage`` displaced by a smooth random field and darkened unevenly, as one pencil pass draws it."""
    height, width = coverage.shape
    y, x = np.mgrid[0:height, 0:width].astype(np.float32)
    dx = style.wobble * smooth_noise(coverage.shape, style.wobble_scale, rng)
    dy = style.wobble * smooth_noise(coverage.shape, style.wobble_scale, rng)
    moved = cv2.remap(coverage, x + dx, y + dy, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    pressure = 1.0 - style.pressure_variation * (0.5 + 0.5 * np.tanh(smooth_noise(coverage.shape, 40.0, rng)))
    return moved * pressure


def pencil_drawing(coverage: np.ndarray, style: PencilStyle, rng: np.random.Generator) -> np.ndarray:
    """(H, W) float line coverage in [0, 1] -> (H, W, 3) uint8 RGB pencil drawing on paper."""
    coverage = np.asarray(coverage, dtype=np.float32)
    stroke = _wobbled(coverage, style, rng)
    if style.second_pass > 0:
        stroke = np.maximum(stroke, style.second_pass * _wobbled(coverage, style, rng))
    blank = paper(coverage.shape, style, rng)
    # graphite catches the paper's tooth: brighter grain keeps a little more of the stroke
    tooth = np.clip(0.85 + 0.5 * (blank - style.paper), 0.6, 1.0)
    tone = blank * (1.0 - style.graphite * np.clip(stroke * tooth, 0.0, 1.0))
    rgb = tone[..., None] * np.asarray(style.tint, np.float32)
    return np.clip(np.round(rgb * 255.0), 0, 255).astype(np.uint8)
