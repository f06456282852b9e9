"""Addition strokes replace the edges where they lie; sections between constraints are cubic B-splines."""

import numpy as np
import pytest
from refinement_scenes import capped_tube, document, part, polygon_mask
from shapes import cameras

from ortho_widgets import reconstruct
from ortho_widgets.base_mesh.boundaries import Source
from ortho_widgets.base_mesh.cross_sections import area_scale

RADIUS, BOTTOM, TOP = 0.2, 0.3, 1.7
KEYS = [[0.0, BOTTOM, 0.0], [0.0, 1.0, 0.0], [0.0, TOP, 0.0]]


def tube_masks():
    pair = cameras()
    return {view: polygon_mask(capped_tube(RADIUS, BOTTOM, TOP, 0.0), pair[view]) for view in ("front", "side")}


def bulge(y):
    """The outline an addition stroke draws: the tube's radius swelling to 0.3 between heights 0.7 and 1.5."""
    inside = (y > 0.7) & (y < 1.5)
    return np.where(inside, RADIUS + 0.1 * np.sin(np.pi * (y - 0.7) / 0.8) ** 2, RADIUS)


def reconstruct_with(view: str, points):
    result = reconstruct(document(tube_masks(), [part("p", KEYS, additions=[(view, points)])]))
    assert result.parts["p"].is_volume and result.warnings == []
    return result, result.geometry["p"]


def front_of_tube_in_side_view(y, offset):
    """Points (h, Y) of the side view at world depth Z = +offset (the side view draws Z at h = -Z)."""
    return np.column_stack((-np.asarray(offset), y))


def test_addition_makes_the_section_egg_shaped():
    y = np.linspace(0.7, 1.5, 20)
    result, g = reconstruct_with("side", front_of_tube_in_side_view(y, bulge(y)))
    # a vertical part's section axes: e1 = +X (a+, a-), e2 = -Z (b+ toward the back, b- toward the front)
    assert np.allclose(g.axes[:, 0], [1.0, 0.0, 0.0]) and np.allclose(g.axes[:, 1], [0.0, 0.0, -1.0])
    np.testing.assert_allclose(g.radii[:, 3], bulge(g.positions[:, 1]), rtol=0.02)
    np.testing.assert_allclose(g.radii[:, :3], RADIUS, rtol=0.02)
    middle = np.argmin(np.abs(g.positions[:, 1] - 1.1))
    ring = result.parts["p"].vertices[middle * 32 : (middle + 1) * 32]
    # a vertex at each pole, which the ring puts area_scale(32) out so that it encloses the ellipse's area
    front, back, side = 0.3 * area_scale(32), -0.2 * area_scale(32), 0.2 * area_scale(32)
    assert ring[:, 2].max() == pytest.approx(front, rel=0.02) and ring[:, 2].min() == pytest.approx(back, rel=0.02)
    assert ring[:, 0].max() == pytest.approx(side, rel=0.02) and ring[:, 0].min() == pytest.approx(-side, rel=0.02)
    # the stroke's samples are marked, the others still come from the edges
    span = (g.positions[:, 1] > 0.72) & (g.positions[:, 1] < 1.48)
    assert (g.sources["side"][span, 1] == Source.ADDITION).all()
    assert (g.sources["side"][:, 0] != Source.ADDITION).all() and (g.sources["front"] != Source.ADDITION).all()


@pytest.mark.parametrize("count, reverse", [(200, False), (20, True), (7, False)])
def test_stroke_direction_and_point_count_do_not_matter(count, reverse):
    y = np.linspace(0.7, 1.5, 20)
    _, reference = reconstruct_with("side", front_of_tube_in_side_view(y, bulge(y)))
    y = np.linspace(0.7, 1.5, count)
    points = front_of_tube_in_side_view(y, bulge(y))
    _, g = reconstruct_with("side", points[::-1] if reverse else points)
    tolerance = 0.01 if count >= 20 else 0.03  # 7 points: a coarser polyline
    np.testing.assert_allclose(g.radii, reference.radii, rtol=tolerance)


def test_a_two_point_stroke_that_starts_off_the_outline_bends_without_kinks():
    # a straight stroke 0.28 from the axis: the boundary jumps by 0.08 where it starts and stops
    _, g = reconstruct_with("side", front_of_tube_in_side_view([0.8, 1.4], [0.28, 0.28]))
    y, b = g.positions[:, 1], g.radii[:, 3]
    np.testing.assert_allclose(b[(y > 0.95) & (y < 1.25)], 0.28, rtol=0.01)
    np.testing.assert_allclose(b[(y < 0.6) | (y > 1.6)], RADIUS, rtol=0.02)
    assert np.abs(np.diff(b)).max() < 0.4 * 0.08  # spread over several samples, not a step
    assert b.max() < 0.28 * 1.02 and b.min() > RADIUS * 0.98  # and no ringing


def test_a_stroke_may_run_past_the_end_of_the_skeleton():
    _, g = reconstruct_with("side", front_of_tube_in_side_view([1.2, 1.95], [0.26, 0.26]))
    y = g.positions[:, 1]
    assert (g.sources["side"][y > 1.3, 1] == Source.ADDITION).all()
    np.testing.assert_allclose(g.radii[y > 1.35, 3], 0.26, rtol=0.01)


def test_addition_in_the_front_view():
    y = np.linspace(0.7, 1.5, 20)
    _, g = reconstruct_with("front", np.column_stack((bulge(y), y)))  # the +X side
    plain = reconstruct(document(tube_masks(), [part("p", KEYS)])).geometry["p"]
    np.testing.assert_allclose(g.radii[:, 0], bulge(g.positions[:, 1]), rtol=0.03)
    np.testing.assert_allclose(g.radii[:, 1:], plain.radii[:, 1:], rtol=0.01)  # the other three untouched
