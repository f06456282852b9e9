"""Defaults and tolerances of the reconstruction, in one place."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Resolution:
    """How finely each part is meshed.

    Attributes
    ----------
    samples : cross-sections along the skeleton (>= 2)
    ring : vertices per cross-section (>= 3)
    """

    samples: int = 40
    ring: int = 32

    def __post_init__(self) -> None:
        if int(self.samples) < 2:
            raise ValueError(f"samples must be at least 2, got {self.samples}")
        if int(self.ring) < 3:
            raise ValueError(f"ring must be at least 3, got {self.ring}")


@dataclass(frozen=True)
class Tolerances:
    """Thresholds of the boundary search and the fallbacks (pixels unless said otherwise).

    Attributes
    ----------
    coincident_px : consecutive key points closer than this are one point
    min_radius_px : no cross-section radius is smaller (keeps faces non-degenerate)
    fallback_radius : radius of a part with no boundary found anywhere, as a fraction of its skeleton length
    """

    coincident_px: float = 0.5
    min_radius_px: float = 0.5
    fallback_radius: float = 0.15


TOLERANCES = Tolerances()
