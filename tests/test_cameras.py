"""The orthographic cameras and the epipolar constraint, both ways."""

import numpy as np
import pytest

from ortho_widgets.geometry.cameras import Camera, StereoPair


def pair(flip=False):
    return StereoPair(Camera("front", (256.0, 480.0), 220.0), Camera("side", (250.0, 470.0), 200.0, flip=flip))


def test_paper_special_case_point_is_x1_y1_minus_x2():
    # equal origins and scales: pixel (x1, y1) front, (x2, y1) side -> (x1, y1, -x2) in view units
    cams = StereoPair(Camera("front", (0.0, 0.0), 1.0), Camera("side", (0.0, 0.0), 1.0))
    points, gap = cams.triangulate([[3.0, -5.0]], [[7.0, -5.0]])
    np.testing.assert_allclose(points, [[3.0, 5.0, -7.0]])
    assert gap[0] == 0.0


@pytest.mark.parametrize("flip", [False, True])
def test_pixels_world_round_trip(flip):
    cams = pair(flip)
    rng = np.random.default_rng(1)
    world = rng.uniform(-2, 2, size=(50, 3))
    front, side = cams.front.project(world), cams.side.project(world)
    back, gap = cams.triangulate(front, side)
    np.testing.assert_allclose(back, world, atol=1e-12)
    np.testing.assert_allclose(gap, 0.0, atol=1e-9)


def test_side_view_horizontal_is_minus_z_or_plus_z_when_flipped():
    point = np.array([[0.0, 0.0, 1.0]])  # one unit toward the front camera
    assert pair().side.project(point)[0, 0] == pytest.approx(250.0 - 200.0)
    assert pair(flip=True).side.project(point)[0, 0] == pytest.approx(250.0 + 200.0)


def test_depth_grows_toward_each_camera():
    cams = pair()
    near_front, far_front = [[0.0, 0.0, 1.0]], [[0.0, 0.0, -1.0]]
    assert cams.front.depth(near_front)[0] > cams.front.depth(far_front)[0]
    # the side camera sees -Z to the right, so it stands on +X
    assert cams.side.depth([[1.0, 0.0, 0.0]])[0] > cams.side.depth([[-1.0, 0.0, 0.0]])[0]


def test_epipolar_row_maps_world_height_between_views():
    cams = pair()
    world = np.array([[0.1, 0.7, -0.3], [0.0, 1.4, 0.2]])
    front, side = cams.front.project(world), cams.side.project(world)
    np.testing.assert_allclose(cams.epipolar_row("front", front), side[:, 1])
    np.testing.assert_allclose(cams.epipolar_row("side", side), front[:, 1])


def test_snap_moves_only_the_row_onto_the_epipolar_line():
    cams = pair()
    world = np.array([[0.1, 0.7, -0.3]])
    front, side = cams.front.project(world), cams.side.project(world)
    off = side + [[0.0, 9.0]]
    snapped = cams.snap_to_epipolar("side", off, front)
    assert snapped[0, 0] == off[0, 0]
    assert snapped[0, 1] == pytest.approx(side[0, 1])


def test_bad_cameras_and_shapes_are_named():
    with pytest.raises(ValueError, match="pixels_per_unit"):
        Camera("front", (0.0, 0.0), 0.0)
    with pytest.raises(ValueError, match="'front' or 'side'"):
        Camera("top", (0.0, 0.0), 1.0)
    with pytest.raises(ValueError, match=r"shape \(n, 3\)"):
        pair().front.project([[1.0, 2.0]])
    with pytest.raises(ValueError, match="correspond"):
        pair().triangulate([[1.0, 2.0]], [[1.0, 2.0], [3.0, 4.0]])


@pytest.mark.parametrize("flip", [False, True])
def test_the_image_box_is_what_both_images_span(flip):
    cams = pair(flip)
    shapes = {"front": (500, 400), "side": (460, 300)}  # (height, width)
    low, high = cams.image_box(shapes)
    rng = np.random.default_rng(2)
    world = rng.uniform(low, high, size=(200, 3))
    for view, (height, width) in shapes.items():
        pixels = cams[view].project(world)
        assert (
            (pixels >= -1e-9).all() and (pixels[:, 0] <= width + 1e-9).all() and (pixels[:, 1] <= height + 1e-9).all()
        )
    # each wall is an image's edge: X the front's columns, Z the side's, Y the rows both images reach
    corners = cams.front.project(np.array([low, high]))
    np.testing.assert_allclose(sorted(corners[:, 0]), [0.0, 400.0], atol=1e-9)
    side_columns = cams.side.project(np.array([low, high]))[:, 0]
    np.testing.assert_allclose(sorted(side_columns), [0.0, 300.0], atol=1e-9)
    rows = {view: cams[view].pixel_row(np.array([low[1], high[1]])) for view in shapes}
    # the front image (rows 0-500, origin row 480 at 220 px/unit) reaches Y in [-0.09, 2.18], the side (0-460,
    # 470, 200) [0.05, 2.35]: the box is [0.05, 2.18]
    np.testing.assert_allclose([low[1], high[1]], [(470 - 460) / 200, 480 / 220], atol=1e-12)
    assert rows["front"].min() == pytest.approx(0.0) and rows["side"].max() == pytest.approx(460.0)
