"""Occlusion-aware boundaries: an arm drawn over the torso in the side view, twins, the sample character."""

import numpy as np
import pytest
from refinement_scenes import figure, section_tube, stroke, vertical_axis

from ortho_widgets import reconstruct
from ortho_widgets.base_mesh.boundaries import Source
from ortho_widgets.data import sample_document
from ortho_widgets.refinement.occlusion import Silhouettes, covered

TORSO = (0.25, 0.15)  # half width (X), half depth (Z)
ARM = 0.06


def arm_axis(side: float, z: float, n: int = 80) -> np.ndarray:
    """An arm hanging from the shoulder, tilted outward in the front view, ``z`` in front of the torso's axis."""
    t = np.linspace(0.0, 1.0, n)
    return np.column_stack((side * (0.32 + 0.2 * t), 1.38 - 0.75 * t, np.full(n, z)))


def arms_over_torso(z: float, torso_mesh=None):
    torso = (vertical_axis(0.3, 1.5), torso_mesh) if torso_mesh is not None else (vertical_axis(0.3, 1.5), *TORSO)
    return figure({"torso": torso, "arm_l": (arm_axis(1.0, z), ARM, ARM), "arm_r": (arm_axis(-1.0, z), ARM, ARM)})


def behind_arm(geometry) -> np.ndarray:
    """(s,) bool: the torso samples at the heights of the arms."""
    y = geometry.positions[:, 1]
    return (y > 0.65) & (y < 1.35)


def depth_error(geometry, truth) -> float:
    """Largest relative error of the torso's two side semi-axes (b+, b-) behind the arms."""
    rows = behind_arm(geometry)
    return float(np.max(np.abs(geometry.radii[rows, 2:] / np.asarray(truth)[rows] - 1.0)))


@pytest.mark.parametrize("z", [0.0, 0.1])
def test_torso_depth_behind_an_arm_from_alignment_strokes_alone(z):
    # z = 0: the torso's outline shows on both sides of the arm; z = 0.1: the arm covers its front outline
    scene = arms_over_torso(z)
    base = reconstruct(scene.doc, refine=False)
    assert depth_error(base.geometry["torso"], np.full((40, 2), TORSO[1])) > 0.5  # cut short at the arm
    result = reconstruct(scene.doc)
    torso = result.geometry["torso"]
    assert result.warnings == []
    assert depth_error(torso, np.full((40, 2), TORSO[1])) <= 0.05
    np.testing.assert_allclose(torso.radii[behind_arm(torso), :2], TORSO[0], rtol=0.02)
    sources = torso.sources["side"][behind_arm(torso)]
    assert np.isin(sources, (Source.EDGE, Source.OCCLUDED)).all()
    if z > 0:  # the covered front outline was interpolated, the back outline seen
        assert (sources[:, 1] == Source.OCCLUDED).mean() > 0.8 and (sources[:, 0] == Source.EDGE).all()
    for name in ("arm_l", "arm_r"):  # the far arm, hidden, takes its twin's outline
        arm = result.geometry[name]
        np.testing.assert_allclose(np.median(arm.radii[5:-5], axis=0), ARM, rtol=0.05)
        assert (arm.sources["side"] == Source.EDGE).mean() > 0.9
    for mesh in result.parts.values():
        assert mesh.is_volume


def test_addition_stroke_draws_the_hidden_outline():
    # the torso bulges forward behind the arm: no visible sample can tell, the user's stroke does
    y = np.linspace(0.3, 1.5, 120)
    bulge = 0.15 + 0.02 * np.exp(-(((y - 1.0) / 0.15) ** 2))
    scene = arms_over_torso(0.1, section_tube(y, TORSO[0], bulge, np.full_like(y, 0.15)))
    torso = reconstruct(scene.doc).geometry["torso"]
    # a vertical part's second section axis e2 = tangent x e1 is -Z: b+ is the back, b- the front (+Z),
    # and the side view's +m side is the back too
    assert np.allclose(torso.axes[:, 1], [0.0, 0.0, -1.0])
    expected = np.column_stack((np.full(len(torso.positions), 0.15), np.interp(torso.positions[:, 1], y, bulge)))
    assert depth_error(torso, expected) > 0.05  # the hidden bulge is interpolated away
    hidden = np.column_stack((-bulge, y))[(y > 0.5) & (y < 1.45)]  # the side view draws +Z at h = -Z
    scene.doc.parts[0].additions.append(stroke("side", hidden, scene.cameras))
    result = reconstruct(scene.doc)
    torso = result.geometry["torso"]
    assert depth_error(torso, expected) <= 0.02
    assert (torso.sources["side"][behind_arm(torso), 1] == Source.ADDITION).all()
    assert all(mesh.is_volume for mesh in result.parts.values())


def test_sample_character_torso_depth_from_alignment_strokes_alone():
    """Pip (the bundled A-pose character): the arms are drawn over the torso in the side view."""
    doc = sample_document()
    depth = 0.10  # scripts/make_sample.py: the torso's half depth
    base = reconstruct(doc, refine=False).geometry["torso"]
    result = reconstruct(doc)
    torso = result.geometry["torso"]
    middle = (torso.positions[:, 1] > 0.6) & (torso.positions[:, 1] < 0.87)
    assert np.abs(base.radii[middle, 2:] / depth - 1).max() > 0.3
    np.testing.assert_allclose(torso.radii[middle, 2:], depth, rtol=0.05)
    assert result.warnings == []
    assert all(mesh.is_volume for mesh in result.parts.values())


def test_a_hit_is_covered_or_not_whatever_is_asked_with_it():
    # a sliver whose width runs out at one end (a part's boundary at distance 0 there): its two long edges
    # widened by the tolerance meet far beyond that corner; a hit there lies outside the sliver's box, and
    # its answer must not depend on the other hits of the call
    sliver = Silhouettes.from_corners([[[0.0, 0.0], [40.0, 0.5], [40.0, 1.0], [0.0, 0.0]]], [0], [1.0])
    beyond = np.array([[-20.0, -0.1]])
    near_middle = np.array([[20.0, 0.5]])
    alone = covered(beyond, sliver, tolerance=2.5)
    together = covered(np.concatenate((near_middle, beyond)), sliver, tolerance=2.5)
    assert not alone[0] and together.tolist() == [True, False]


def test_a_ray_past_a_line_inside_its_part_stays_near_the_part():
    """The penguin case with alignment strokes only: in the side view the far foot lies behind the near
    one (twins), and its top line lies inside the body's paper, so it is a line inside the foot's region.
    Its rays once passed it and ran on across the body to the head's outline, 411 px up (a slab from the
    foot to the head); past such a line a ray now searches as far as past an occluder."""
    from pathlib import Path

    from ortho_widgets.document import Document

    case = Path(__file__).resolve().parents[1] / "benchmarks" / "cases" / "penguin" / "doc.json"
    result = reconstruct(Document.load(case))
    near, far = (np.nanmax(result.geometry[name].distances["side"]) for name in ("foot_r", "foot_l"))
    assert far <= 1.25 * near
