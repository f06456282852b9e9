"""Defaults and tolerances of the reconstruction, in one place."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Resolution:
    """How finely each part is meshed.

    Attributes
    ----------
    samples : cross-sections along the skeleton (an integer >= 2)
    ring : vertices per cross-section (an integer >= 3)

    TypeError for what is not an integer (a bool, 2.5, "40"), ValueError for too few.
    """

    samples: int = 40
    ring: int = 32

    def __post_init__(self) -> None:
        for name, least in (("samples", 2), ("ring", 3)):
            value = getattr(self, name)
            if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
                raise TypeError(f"{name} must be an integer, got {value!r}")
            if value < least:
                raise ValueError(f"{name} must be at least {least}, got {value}")
            object.__setattr__(self, name, int(value))


def flag(value, name: str) -> bool:
    """A True/False argument as a bool; TypeError naming ``name`` for anything else (``"no"`` would be true)."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {value!r}")
    return bool(value)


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
