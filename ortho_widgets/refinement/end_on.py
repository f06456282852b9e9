"""Parts seen end-on: their unseen width follows the other view's profile toward a rounded end.

A view that looks along a part's skeleton (a dog's body in the front view) sees only the outline of its
widest section, the envelope of all of them: its boundary search measures the same width at every
sample, so the sections keep their full width right to the planar caps while the other view shows the
part rounding off there (the chest, the rump). The paper's sections are ellipses through the poles each
view measures and say nothing of this. Choice (beyond the paper): toward each end, where the other view's
height falls below its median over the part, the unseen width is scaled by the same factor, so the end
sections keep their shape as they shrink; between the first and the last sample that reach the median
nothing changes, so the widest section, the one the end-on view shows, keeps its measured width. The
factor reads only the part's own semi-axes, so an incremental update stays exact.
"""

from __future__ import annotations

import numpy as np

from ..geometry.cameras import VIEW_NAMES
from .occlusion import medians

#: a part whose tangent's median |cos| with a view's axis exceeds this is seen end-on in that view
END_ON = 0.9


def end_on_parts(facing: np.ndarray) -> np.ndarray:
    """(c,) bool: which parts a view sees end-on, from (c, s) ``facing``, each sample's |tangent . viewing axis|."""
    return medians(facing) > END_ON


def round_end_on_ends(radii: np.ndarray, tangents: np.ndarray, cameras, *, floor: float) -> np.ndarray:
    """(c, s, 4) semi-axes a+, a-, b+, b- with the unseen width of each end-on part rounded off at its ends.

    ``radii`` (c, s, 4): a along e1 (measured by the front view), b along e2 (by the side view);
    ``tangents`` (c, s, 3) unit skeleton tangents; ``floor``: the smallest semi-axis. A part seen end-on in
    the front view has its a scaled by its b's profile, one seen end-on from the side its b by its a's (see
    the module). Returns ``radii`` itself when no part is seen end-on.
    """
    if not len(radii):
        return radii
    # the semi-axes each view measures: the front view's pair (a), then the side view's (b)
    measured = dict(zip(VIEW_NAMES, (slice(0, 2), slice(2, 4)), strict=True))
    rounded = radii
    for view, other in zip(VIEW_NAMES, VIEW_NAMES[::-1], strict=True):
        end_on = end_on_parts(np.abs(tangents @ cameras[view].toward))
        for part in end_on.nonzero()[0]:
            height = radii[part, :, measured[other]].sum(axis=1)  # (s,) the other view's full extent
            factor = np.minimum(height / medians(height[None])[0], 1.0)
            reached = (factor >= 1.0).nonzero()[0]
            factor[reached[0] : reached[-1] + 1] = 1.0  # (the median is reached at some sample)
            if rounded is radii:
                rounded = radii.copy()
            rounded[part, :, measured[view]] = np.maximum(rounded[part, :, measured[view]] * factor[:, None], floor)
    return rounded
