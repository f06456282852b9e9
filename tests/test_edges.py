"""Edge extraction: line pixels of ink, coloured and pencil drawings, the bottle sheet, and the cache."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from ortho_widgets.geometry import edges
from ortho_widgets.geometry.edges import (
    EdgeCache,
    EdgeConfig,
    edge_cache,
    edges_for,
    edges_image,
    extract_edges,
    ink_intensity,
    to_rgb,
)

BOTTLE = Path(__file__).parent / "data" / "dust3d-bottle-reference-sheet.png"
SIZE = 512


def draw_figure(canvas, colors, thickness, line_type=cv2.LINE_AA):
    """Draw the test figure (ellipses, an open polyline, a wedge, a long line) on ``canvas`` in place.

    ``colors`` cycles over the five strokes.
    """
    strokes = [
        lambda c: cv2.ellipse(canvas, (256, 200), (120, 150), 0, 0, 360, c, thickness, line_type),
        lambda c: cv2.ellipse(canvas, (150, 400), (60, 40), 30, 0, 360, c, thickness, line_type),
        lambda c: cv2.polylines(
            canvas,
            [np.array([[40, 40], [200, 60], [470, 30], [480, 300]], np.int32)],
            False,
            c,
            thickness,
            line_type,
        ),
        lambda c: cv2.polylines(
            canvas, [np.array([[300, 480], [420, 380], [470, 490]], np.int32)], False, c, thickness, line_type
        ),
        lambda c: cv2.line(canvas, (60, 470), (60, 120), c, thickness, line_type),
    ]
    for i, stroke in enumerate(strokes):
        stroke(colors[i % len(colors)])
    return canvas


def truth(thickness):
    """(SIZE, SIZE) bool: the figure's pixels drawn without anti-aliasing."""
    return draw_figure(np.zeros((SIZE, SIZE), np.uint8), [1], thickness, cv2.LINE_8).astype(bool)


def dilate(mask, radius):
    kernel = np.ones((2 * radius + 1, 2 * radius + 1), np.uint8)
    return cv2.dilate(mask.astype(np.uint8), kernel).astype(bool)


def recall(mask, gt):
    """Fraction of the true line pixels with an edge pixel within 1 px."""
    return np.count_nonzero(gt & dilate(mask, 1)) / np.count_nonzero(gt)


def precision(mask, gt):
    """Fraction of the edge pixels within 2 px of a true line pixel."""
    return np.count_nonzero(mask & dilate(gt, 2)) / max(np.count_nonzero(mask), 1)


def pencil_drawing(thickness, *, contrast=0.3, grain=12.0, seed=0):
    """A grey pencil figure photographed on grey paper: lighting gradient, a step between two sheets,
    paper grain, sensor noise and dark specks; (SIZE, SIZE, 3) uint8."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:SIZE, 0:SIZE] / SIZE
    light = 0.62 + 0.4 * (0.6 * xx + 0.4 * (1 - yy))  # 0.62 in the lower left corner .. 1.02
    light[:, 300:] *= 0.92  # the second sheet of paper is a little darker
    texture = cv2.GaussianBlur(rng.normal(0, grain, (SIZE, SIZE)).astype(np.float32), (0, 0), 1.0)
    paper = 190 * light + texture
    stroke = cv2.GaussianBlur(draw_figure(np.zeros((SIZE, SIZE), np.float32), [1.0], thickness), (0, 0), 0.6)
    gray = paper * (1 - contrast * np.clip(stroke, 0, 1)) + rng.normal(0, 3, (SIZE, SIZE))
    gray[rng.random((SIZE, SIZE)) < 0.002] *= 0.6  # specks
    tint = np.array([1.0, 1.02, 0.98])
    return np.clip(gray[:, :, None] * tint, 0, 255).astype(np.uint8)


def load_bottle():
    """The bottle reference sheet, (910, 1024, 4) uint8 RGBA."""
    bgra = cv2.imread(str(BOTTLE), cv2.IMREAD_UNCHANGED)
    assert bgra is not None and bgra.shape == (910, 1024, 4)
    return cv2.cvtColor(bgra, cv2.COLOR_BGRA2RGBA)


# -- synthetic drawings ---------------------------------------------------------------------------


@pytest.mark.parametrize("thickness", [1, 2, 3, 4])
def test_black_ink_lines_are_found_and_nothing_else(thickness):
    image = draw_figure(np.full((SIZE, SIZE, 3), 255, np.uint8), [(0, 0, 0)], thickness)
    mask = extract_edges(image)
    assert mask.shape == (SIZE, SIZE) and mask.dtype == bool
    assert recall(mask, truth(thickness)) >= 0.95
    assert precision(mask, truth(thickness)) >= 0.95


def test_a_pixel_is_on_a_black_line_when_it_shares_a_side_with_the_ink():
    # a one-pixel black line at 45 degrees, without anti-aliasing: each row's ink pixel and its two side
    # neighbours are the line; the pixels two columns away touch the ink only at a corner, where the 3x3
    # blur leaves 1/16 of its darkness (with a threshold below 1/16 every row's band was 5 px wide)
    image = np.full((SIZE, SIZE, 3), 255, np.uint8)
    cv2.line(image, (100, 100), (400, 400), (0, 0, 0), 1, cv2.LINE_8)
    mask = extract_edges(image)
    rows = mask[110:390]
    assert (rows.sum(axis=1) == 3).all()
    assert all(rows[i, 109 + i : 112 + i].all() for i in range(len(rows)))


@pytest.mark.parametrize("gray", [120, 178, 200])
def test_light_grey_one_pixel_lines_on_clean_paper_are_found(gray):
    image = draw_figure(np.full((SIZE, SIZE, 3), 255, np.uint8), [(gray, gray, gray)], 1)
    assert recall(extract_edges(image), truth(1)) >= 0.95


@pytest.mark.parametrize("thickness", [1, 3])
def test_coloured_lines_are_found(thickness):
    colours = [(220, 30, 30), (30, 60, 220), (40, 160, 40), (255, 140, 0), (255, 225, 40)]
    image = draw_figure(np.full((SIZE, SIZE, 3), 255, np.uint8), colours, thickness)
    mask = extract_edges(image)
    assert recall(mask, truth(thickness)) >= 0.95
    assert precision(mask, truth(thickness)) >= 0.95


def test_light_yellow_line_is_dark_in_the_colour_aware_measure():
    # luminance puts this yellow at 213 of 255, too close to white; its blue channel is what shows it
    image = draw_figure(np.full((SIZE, SIZE, 3), 255, np.uint8), [(255, 225, 40)], 2)
    gt = truth(2)
    assert ink_intensity(image)[gt].mean() < 80
    assert recall(extract_edges(image), gt) >= 0.95


def far_fraction(mask, gt):
    """Fraction of the edge pixels farther than 4 px from every true line pixel (grain, specks)."""
    return np.count_nonzero(mask & ~dilate(gt, 4)) / max(np.count_nonzero(mask), 1)


@pytest.mark.parametrize("thickness", [1, 2, 4])
@pytest.mark.parametrize("seed", [0, 1])
def test_pencil_on_grey_paper_with_uneven_light(thickness, seed):
    gt = truth(thickness)
    mask = extract_edges(pencil_drawing(thickness, seed=seed))
    assert recall(mask, gt) >= 0.95
    assert precision(mask, gt) >= 0.95
    assert far_fraction(mask, gt) <= 0.002


@pytest.mark.parametrize(("contrast", "grain"), [(0.2, 12.0), (0.3, 20.0), (0.4, 6.0)])
def test_faint_lines_and_heavy_grain(contrast, grain):
    gt = truth(2)
    mask = extract_edges(pencil_drawing(2, contrast=contrast, grain=grain))
    assert recall(mask, gt) >= 0.95
    assert precision(mask, gt) >= 0.95
    assert far_fraction(mask, gt) <= 0.002


def test_blank_paper_with_gradient_step_and_grain_has_no_edges():
    image = pencil_drawing(2, contrast=0.0)
    assert not extract_edges(image).any()


def test_fills_up_to_the_widest_stroke_are_found_whole():
    image = np.full((SIZE, SIZE, 3), 255, np.uint8)
    cv2.line(image, (100, 100), (400, 380), (40, 40, 40), 12, cv2.LINE_AA)
    band = np.zeros((SIZE, SIZE), np.uint8)
    cv2.line(band, (100, 100), (400, 380), 1, 12)
    mask = extract_edges(image)
    assert recall(mask, band.astype(bool)) >= 0.99
    assert precision(mask, band.astype(bool)) >= 0.99


def test_wide_fills_need_a_wider_stroke_setting():
    image = np.full((SIZE, SIZE, 3), 255, np.uint8)
    cv2.circle(image, (256, 256), 80, (40, 40, 40), -1, cv2.LINE_AA)
    disk = np.zeros((SIZE, SIZE), np.uint8)
    cv2.circle(disk, (256, 256), 80, 1, -1)
    disk = disk.astype(bool)
    # by default a disk 160 px wide is no line: only its anti-aliased border is left, if anything
    assert np.count_nonzero(extract_edges(image)) < 0.05 * np.count_nonzero(disk)
    mask = extract_edges(image, config=EdgeConfig(max_line_width=170))
    assert recall(mask, disk) >= 0.99
    assert precision(mask, disk) >= 0.99


def test_lines_touching_the_border_are_found():
    image = np.full((100, 120), 255, np.uint8)
    image[:, :3] = 0
    image[-2:, :] = 0
    mask = extract_edges(image)
    assert mask[:, :3].all() and mask[-2:, :].all()
    assert not mask[:-4, 5:].any()  # the 3x3 blur may widen a line by a pixel


# -- input forms ----------------------------------------------------------------------------------


def test_gray_rgb_and_rgba_inputs_agree():
    gray = pencil_drawing(2)[:, :, 0]
    rgb = np.repeat(gray[:, :, None], 3, axis=2)
    rgba = np.concatenate([rgb, np.full((SIZE, SIZE, 1), 255, np.uint8)], axis=2)
    expected = extract_edges(gray)
    assert expected.any()
    np.testing.assert_array_equal(extract_edges(rgb), expected)
    np.testing.assert_array_equal(extract_edges(rgba), expected)
    np.testing.assert_array_equal(extract_edges(gray[:, :, None]), expected)


def test_rgba_is_composited_on_white():
    # black ink whose coverage is in the alpha channel, on a transparent background
    alpha = draw_figure(np.zeros((SIZE, SIZE), np.uint8), [255], 2)
    rgba = np.zeros((SIZE, SIZE, 4), np.uint8)
    rgba[:, :, 3] = alpha
    np.testing.assert_array_equal(to_rgb(rgba)[:, :, 0], 255 - alpha)
    mask = extract_edges(rgba)
    assert recall(mask, truth(2)) >= 0.95
    assert precision(mask, truth(2)) >= 0.95


def test_transparent_margin_is_no_edge():
    rgba = np.full((200, 200, 4), 170, np.uint8)
    rgba[:, :, 3] = 255
    rgba[:, :4, 3] = 0  # like the bottle sheet's left margin: white after compositing
    assert not extract_edges(rgba).any()


def test_to_rgb_forms():
    gray = np.arange(12, dtype=np.uint8).reshape(3, 4)
    assert to_rgb(gray).shape == (3, 4, 3)
    np.testing.assert_array_equal(to_rgb(gray)[:, :, 2], gray)
    rgb = np.zeros((3, 4, 3), np.uint8)
    assert to_rgb(rgb) is rgb


@pytest.mark.parametrize(
    ("image", "message"),
    [
        (np.zeros((10, 10), np.float64), "uint8"),
        (np.zeros((10, 10, 2), np.uint8), r"\(H, W, 3\)"),
        (np.zeros((10,), np.uint8), "shape"),
        (np.zeros((0, 10), np.uint8), "empty"),
    ],
)
def test_bad_images_are_refused(image, message):
    with pytest.raises(ValueError, match=message):
        extract_edges(image)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"max_line_width": 0},
        {"max_line_width": 2.5},
        {"threshold": 0.0},
        {"threshold": 0.3},
        {"min_area": 0},
        {"noise_factor": -1.0},
        {"noise_factor": 6.0},  # above strong_noise_factor: the strong threshold would lie below the other
    ],
)
def test_bad_configs_are_refused(kwargs):
    with pytest.raises(ValueError):
        EdgeConfig(**kwargs)


def test_edges_image():
    mask = np.zeros((5, 6), bool)
    mask[2, 1:4] = True
    picture = edges_image(mask)
    assert picture.shape == (5, 6, 3) and picture.dtype == np.uint8
    assert (picture[mask] == 0).all() and (picture[~mask] == 255).all()
    with pytest.raises(ValueError, match="mask"):
        edges_image(np.zeros((5, 6, 3), bool))


# -- the bottle reference sheet -------------------------------------------------------------------

#: hand-measured bounds (x0, y0, x1, y1) of the bottles on the sheet
BOTTLE_BOXES = [(128, 207, 260, 710), (636, 207, 768, 710)]
#: the caption "Artist: Jessica" and the address below it
CAPTION_BOX = (570, 795, 1024, 860)


@pytest.fixture(scope="module")
def bottle_edges():
    return extract_edges(load_bottle())


def test_bottle_outline_spans_the_bottle_in_each_half(bottle_edges):
    count, _, stats, _ = cv2.connectedComponentsWithStats(bottle_edges.view(np.uint8), connectivity=8)
    largest = stats[1 + np.argsort(stats[1:, cv2.CC_STAT_AREA])[::-1][:2]]
    lefts = sorted(largest[:, cv2.CC_STAT_LEFT])
    assert lefts[0] < 512 <= lefts[1]  # one in each half
    for _x, y, w, h, _ in largest:
        assert y <= 215 and y + h >= 700  # from the cap to the bottom
        assert 120 <= w <= 145


def test_bottle_edges_stay_on_the_bottle(bottle_edges):
    near = np.zeros(bottle_edges.shape, bool)
    for x0, y0, x1, y1 in BOTTLE_BOXES + [CAPTION_BOX]:
        near[y0 : y1 + 1, x0 : x1 + 1] = True
    stray = bottle_edges & ~dilate(near, 10)
    assert np.count_nonzero(stray) <= 0.002 * np.count_nonzero(bottle_edges)


def test_bottle_sheet_margin_and_seam_are_no_edges(bottle_edges):
    # the transparent left margin (x < 4) and the step between the two photographs (x ~ 516)
    assert not bottle_edges[:, :12].any()
    assert not bottle_edges[:, 505:530].any()


def test_bottle_outline_is_a_thin_band(bottle_edges):
    # a row through the bottle's body crosses two lines (left and right side), each a few pixels wide
    row = bottle_edges[600, :512].astype(np.int8)
    starts = np.flatnonzero(np.diff(row) == 1)
    ends = np.flatnonzero(np.diff(row) == -1)
    assert len(starts) == len(ends) == 2
    assert ((ends - starts) <= 10).all()


# -- the cache ------------------------------------------------------------------------------------


@pytest.fixture
def counted(monkeypatch):
    """Count the calls of ``extract_edges`` made by the cache."""
    calls = []

    def counting(image, *, config):
        calls.append(config)
        return extract_edges(image, config=config)

    monkeypatch.setattr(edges, "extract_edges", counting)
    return calls


def test_cache_extracts_once_per_content(counted):
    cache = EdgeCache()
    image = pencil_drawing(2)
    first = cache.get(image)
    assert cache.get(image) is first
    assert cache.get(image.copy()) is first  # same content, another array
    assert len(counted) == 1 and len(cache) == 1
    np.testing.assert_array_equal(first, extract_edges(image))
    assert not first.flags.writeable
    with pytest.raises(ValueError):
        first[0, 0] = True


def test_cache_tells_configs_and_contents_apart(counted):
    cache = EdgeCache()
    image = pencil_drawing(2)
    other = pencil_drawing(2, seed=5)
    cache.get(image)
    cache.get(image, config=EdgeConfig(threshold=0.08))
    cache.get(other)
    assert len(counted) == 3 and len(cache) == 3


def test_cache_sees_edits_in_place_on_fingerprinted_rows(counted):
    cache = EdgeCache()
    image = pencil_drawing(2)
    before = cache.get(image)
    image[100:110, 390:450] = 0  # spans fingerprinted rows
    after = cache.get(image)
    assert len(counted) == 2
    assert after[100:110, 390:450].any() and not before[100:110, 390:450].any()


def test_cache_forget_rehashes_the_array(counted):
    cache = EdgeCache()
    image = pencil_drawing(2)
    cache.get(image)
    image[101, 390:450] = 0  # one row between fingerprinted rows: unseen until forgotten
    cache.forget(image)
    assert cache.get(image)[101, 390:450].any()
    assert len(counted) == 2


def test_cache_keeps_the_most_recent(counted):
    cache = EdgeCache(maxsize=2)
    images = [np.full((40, 40), value, np.uint8) for value in (200, 210, 220)]
    for image in images:
        cache.get(image)
    assert len(cache) == 2
    cache.get(images[2])
    assert len(counted) == 3
    cache.get(images[0])  # evicted: extracted again
    assert len(counted) == 4
    cache.clear()
    assert len(cache) == 0
    with pytest.raises(ValueError, match="maxsize"):
        EdgeCache(maxsize=0)


def test_cache_forgets_dead_arrays():
    cache = EdgeCache()
    image = np.full((40, 40), 200, np.uint8)
    cache.digest(image)
    assert len(cache._known) == 1
    del image
    assert len(cache._known) == 0


def test_edges_for_uses_the_module_cache():
    image = pencil_drawing(1, seed=7)
    mask = edges_for(image)
    assert edge_cache.get(image) is mask
