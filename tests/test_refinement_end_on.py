"""Parts seen end-on: the unseen width rounds off toward the ends with the other view's profile."""

import numpy as np
import pytest
import trimesh
from shapes import document_for

from ortho_widgets import reconstruct
from ortho_widgets.geometry.cameras import Camera, StereoPair
from ortho_widgets.metrics import volume_iou
from ortho_widgets.refinement.end_on import round_end_on_ends

PAIR = StereoPair(Camera("front", (0.0, 0.0), 1.0), Camera("side", (0.0, 0.0), 1.0))


def spheroid(axis: int) -> trimesh.Trimesh:
    """An ellipsoid 1.2 long along world ``axis`` (0: X, 2: Z), 0.5 across, its centre 0.95 above the ground:
    its sections are circles, each a scaled copy of the others."""
    semi = np.array([0.25, 0.25, 0.25])
    semi[axis] = 0.6
    body = trimesh.creation.icosphere(subdivisions=4)
    body.apply_scale(semi)
    body.apply_translation([0.0, 0.95, 0.0])
    return body


@pytest.mark.parametrize(("view", "axis"), [("front", 2), ("side", 0)])
def test_a_spheroid_seen_end_on_rounds_off_at_its_ends(view, axis):
    truth = spheroid(axis)
    skeleton = np.zeros((3, 3))
    skeleton[:, 1] = 0.95
    skeleton[:, axis] = [0.55, 0.0, -0.55]  # key points a little inside the drawn tips, as a user clicks them
    doc, _ = document_for(truth, skeleton)
    result = reconstruct(doc)
    radii = result.geometry["part"].radii  # (s, 4): a+, a- (front), b+, b- (side)
    seen, unseen = (slice(2, 4), slice(0, 2)) if view == "front" else (slice(0, 2), slice(2, 4))
    middle = len(radii) // 2
    # the end-on view measured the widest section everywhere; toward the ends the width follows the height
    np.testing.assert_allclose(radii[middle, unseen], 0.25, rtol=0.06)
    # sections as wide as high at the middle, at most the widest section's width over the median height at the
    # ends (a spheroid's 1.13: a robust reference, not the highest section, which may read a neck)
    ratio = radii[:, unseen].sum(axis=1) / radii[:, seen].sum(axis=1)
    assert np.all((ratio > 0.95) & (ratio < 1.16))
    assert radii[0, unseen].sum() < 0.7 * radii[middle, unseen].sum()
    # (measured: volume IoU 0.86 with the width held, as in the base mesh, 0.93 rounded)
    held = reconstruct(doc, refine=False).parts["part"]
    assert volume_iou([result.parts["part"]], truth) > volume_iou([held], truth) + 0.05
    assert result.parts["part"].is_volume


def test_only_the_ends_below_the_median_height_are_scaled():
    s = 9
    height = np.array([0.2, 0.6, 1.0, 1.0, 0.8, 1.0, 1.0, 0.7, 0.3])  # the other view's full extent
    radii = np.empty((1, s, 4))
    radii[0, :, :2] = 1.0  # the end-on front view's widths: the widest section everywhere
    radii[0, :, 2:] = 0.5 * height[:, None]
    tangents = np.tile([0.0, 0.0, 1.0], (1, s, 1))  # along Z: end-on in the front view
    rounded = round_end_on_ends(radii, tangents, PAIR, floor=0.3)
    # median 0.8: the ends scale by height / 0.8; between the first and last sample reaching it (the dip
    # at 0.8 included) the width is kept
    np.testing.assert_allclose(rounded[0, :, 0], [0.3, 0.75, 1, 1, 1, 1, 1, 0.875, 0.375])  # (0.25: floored)
    np.testing.assert_array_equal(rounded[..., 2:], radii[..., 2:])
    assert round_end_on_ends(radii, np.tile([0.0, 1.0, 0.0], (1, s, 1)), PAIR, floor=0.3) is radii  # upright: unchanged
