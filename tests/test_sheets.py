"""Reference sheets: splitting into front and side views with a shared ground row."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from ortho_widgets.geometry.sheets import SheetSplit, drawing_box, split_sheet

BOTTLE = Path(__file__).parent / "data" / "dust3d-bottle-reference-sheet.png"


def figure(canvas, cx, top, bottom, width):
    """A simple character outline in place: a head circle over a body ellipse, ``top..bottom`` tall."""
    head = (bottom - top) // 5
    cv2.circle(canvas, (cx, top + head), head, (30, 30, 30), 2, cv2.LINE_AA)
    body = (bottom - top - 2 * head) // 2
    centre = (cx, top + 2 * head + body)
    cv2.ellipse(canvas, centre, (width // 2, body), 0, 0, 360, (30, 30, 30), 2, cv2.LINE_AA)


def caption(canvas, x, y):
    cv2.putText(canvas, "Artist: Someone", (x, y), cv2.FONT_HERSHEY_SIMPLEX, 0.8, (0, 0, 0), 2, cv2.LINE_AA)
    cv2.putText(canvas, "https://example.org/x", (x, y + 24), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (0, 0, 0), 1)


@pytest.fixture(scope="module")
def bottle():
    bgra = cv2.imread(str(BOTTLE), cv2.IMREAD_UNCHANGED)
    return split_sheet(cv2.cvtColor(bgra, cv2.COLOR_BGRA2RGBA))


def test_bottle_halves_share_height_and_ground(bottle):
    assert isinstance(bottle, SheetSplit)
    assert bottle.front.shape == bottle.side.shape == (910, 512, 3)
    assert bottle.front.dtype == bottle.side.dtype == np.uint8
    assert bottle.origin_front[1] == bottle.origin_side[1]
    assert 700 <= bottle.origin_front[1] <= 720  # the bottle's bottom, not the caption below it


def test_bottle_origin_columns_sit_on_the_bottles(bottle):
    assert abs(bottle.origin_front[0] - 195) <= 8
    assert abs(bottle.origin_side[0] - (700 - 512)) <= 8
    assert 480 <= bottle.pixels_per_unit <= 530  # the bottle is about 500 px tall
    for box in (bottle.box_front, bottle.box_side):
        x0, y0, x1, y1 = box
        assert 195 <= y0 <= 215 and 700 <= y1 <= 720 and 120 <= x1 - x0 <= 145


def test_caption_does_not_move_the_ground():
    sheet = np.full((600, 800, 3), 255, np.uint8)
    figure(sheet, 200, 100, 450, 120)
    figure(sheet, 620, 100, 450, 80)
    caption(sheet, 430, 540)  # lower right corner, below the ground
    split = split_sheet(sheet)
    assert split.front.shape == split.side.shape == (600, 400, 3)
    assert abs(split.origin_front[1] - 451) <= 3 and split.origin_side[1] == split.origin_front[1]
    assert abs(split.origin_front[0] - 200.5) <= 2
    assert abs(split.origin_side[0] - 220.5) <= 2
    assert abs(split.pixels_per_unit - 351) <= 4


def test_separate_feet_belong_to_the_drawing():
    sheet = np.full((400, 600, 3), 255, np.uint8)
    figure(sheet, 150, 50, 300, 80)
    cv2.rectangle(sheet, (120, 310), (180, 318), (0, 0, 0), 2)  # feet, a gap below the body
    figure(sheet, 450, 50, 300, 80)
    split = split_sheet(sheet)
    assert abs(split.origin_front[1] - 320) <= 2
    assert split.origin_side[1] == split.origin_front[1]


def test_blank_side_half_gets_its_centre():
    sheet = np.full((300, 401, 3), 255, np.uint8)  # odd width: the middle column is dropped
    figure(sheet, 90, 40, 250, 60)
    split = split_sheet(sheet)
    assert split.front.shape == split.side.shape == (300, 200, 3)
    np.testing.assert_array_equal(split.side, sheet[:, 201:])
    assert split.box_side is None
    assert split.origin_side == (100.0, split.origin_front[1])


def test_blank_sheet():
    split = split_sheet(np.full((120, 200), 230, np.uint8))
    assert split.origin_front == (50.0, 120.0) and split.origin_side == (50.0, 120.0)
    assert split.pixels_per_unit == 120.0
    assert split.front.shape == (120, 100, 3)


def test_halves_are_copies():
    sheet = np.full((100, 100, 3), 255, np.uint8)
    split = split_sheet(sheet)
    split.front[:] = 0
    assert (sheet == 255).all()


def test_drawing_box_ignores_short_marks_far_away():
    mask = np.zeros((300, 300), bool)
    mask[20:220, 100] = True  # a tall stroke
    mask[20:220, 160] = True  # a second one, apart from it but as tall
    mask[280:284, 200:290] = True  # a caption-like short mark far below
    assert drawing_box(mask) == (100, 20, 160, 219)
    assert drawing_box(np.zeros((5, 5), bool)) is None
    with pytest.raises(ValueError, match="mask"):
        drawing_box(np.zeros((5, 5, 3), bool))


def test_too_narrow_sheet_is_refused():
    with pytest.raises(ValueError, match="2 pixels wide"):
        split_sheet(np.zeros((10, 1), np.uint8))


@pytest.mark.parametrize(
    "mark",
    [
        lambda s: cv2.rectangle(s, (0, 0), (s.shape[1] - 1, s.shape[0] - 1), (0, 0, 0), 3),  # a frame
        lambda s: cv2.line(s, (s.shape[1] // 2, 0), (s.shape[1] // 2, s.shape[0] - 1), (0, 0, 0), 2),  # a divider
        lambda s: cv2.rectangle(s, (0, 0), (3, s.shape[0] - 1), (0, 0, 0), -1),  # a dark strip at the edge
    ],
)
def test_frames_dividers_and_edge_strips_are_not_the_drawing(mark):
    sheet = np.full((400, 600, 3), 255, np.uint8)
    figure(sheet, 150, 50, 300, 80)
    figure(sheet, 450, 50, 300, 80)
    clean = split_sheet(sheet)
    marked = sheet.copy()
    mark(marked)
    split = split_sheet(marked)
    assert (split.origin_front, split.origin_side, split.pixels_per_unit) == (
        clean.origin_front,
        clean.origin_side,
        clean.pixels_per_unit,
    )


def test_the_bottle_sheet_read_without_its_alpha_gives_the_same_calibration():
    # its 4 leftmost columns are transparent over black: read as RGB they are a black strip down the edge
    path = Path(__file__).parent / "data" / "dust3d-bottle-reference-sheet.png"
    rgba = cv2.cvtColor(cv2.imread(str(path), cv2.IMREAD_UNCHANGED), cv2.COLOR_BGRA2RGBA)
    with_alpha, without = split_sheet(rgba), split_sheet(np.ascontiguousarray(rgba[:, :, :3]))
    assert without.pixels_per_unit == with_alpha.pixels_per_unit == 506.0
    assert without.origin_front == with_alpha.origin_front == (194.5, 711.0)
