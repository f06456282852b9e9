"""Region-based boundary extraction, edge marks and background marks."""

import cv2
import numpy as np
from refinement_scenes import capped_tube, part, polygon_mask
from shapes import ORIGIN, PIXELS_PER_UNIT, cameras, line_drawing

from ortho_widgets import reconstruct
from ortho_widgets.base_mesh.boundaries import Source
from ortho_widgets.document import Document
from ortho_widgets.refinement.regions import RegionMap

RADIUS, BOTTOM, TOP = 0.25, 0.3, 1.7
KEYS = [[0.0, BOTTOM, 0.0], [0.0, 1.0, 0.0], [0.0, TOP, 0.0]]
SEAM = np.array([[0.12, 0.7], [0.12, 1.3]])  # a line drawn inside the part, touching nothing
BUTTON = (-0.12, 0.55, 0.03)  # a small closed circle
CREASE = np.array([[0.25, 1.05], [0.05, 0.85]])  # a line that runs into the outline


def ink(image, polyline, camera):
    """Draw a (n, 2) world polyline (h, Y) two pixels wide, in place."""
    pixels = np.round((camera.plane_to_pixels(polyline) - 0.5) * 16).astype(np.int32)
    cv2.polylines(image, [pixels], False, (0, 0, 0), 2, cv2.LINE_8, 4)


def tube_document(*lines, button=False, gap=None, marks=()):
    pair = cameras()
    images = {
        view: line_drawing(polygon_mask(capped_tube(RADIUS, BOTTOM, TOP, 0.0), pair[view]))
        for view in ("front", "side")
    }
    front = images["front"]
    for line in lines:
        ink(front, line, pair.front)
    if button:
        x, y, r = BUTTON
        angle = np.linspace(0, 2 * np.pi, 60)
        ink(front, np.column_stack((x + r * np.cos(angle), y + r * np.sin(angle))), pair.front)
    if gap is not None:  # rub out a piece of the outline
        (x0, y0), (x1, y1) = pair.front.plane_to_pixels(np.asarray(gap)).astype(int)
        front[min(y0, y1) : max(y0, y1) + 1, min(x0, x1) : max(x0, x1) + 1] = 255
    doc = Document.from_images(front, images["side"], origin=ORIGIN, pixels_per_unit=PIXELS_PER_UNIT)
    doc.parts.append(part("p", KEYS, marks=marks))
    return doc


def solved(doc):
    """The refined reconstruction of ``doc``, its part checked closed and outward."""
    result = reconstruct(doc)
    assert result.parts["p"].is_volume
    return result


def rows(geometry, low, high):
    y = geometry.positions[:, 1]
    return (y > low) & (y < high)


def test_stray_lines_inside_a_part_do_not_cut_it_short():
    doc = tube_document(SEAM, button=True)
    base = reconstruct(doc, refine=False).geometry["p"]
    seam = rows(base, 0.72, 1.28)
    assert np.abs(base.radii[seam, 0] / RADIUS - 1).max() > 0.4  # stopped at the seam
    result = reconstruct(doc)
    g = result.geometry["p"]
    assert result.warnings == [] and result.parts["p"].is_volume
    np.testing.assert_allclose(g.radii[rows(g, 0.35, 1.65), :2], RADIUS, rtol=0.03)
    assert (g.sources["front"][rows(g, 0.35, 1.65)] == Source.EDGE).all()


def test_an_edge_mark_makes_a_stray_line_count():
    doc = tube_document(SEAM, marks=[("front", SEAM, "edge", 6.0)])
    g = solved(doc).geometry["p"]
    seam = rows(g, 0.78, 1.22)
    np.testing.assert_allclose(g.radii[seam, 0], 0.12, rtol=0.05)
    assert (g.sources["front"][seam, 0] == Source.MARK).all()
    # elsewhere the outline; the section's spline turns over a few samples at the step, without ringing
    np.testing.assert_allclose(g.radii[rows(g, 0.3, 0.56) | rows(g, 1.44, 1.7), 0], RADIUS, rtol=0.04)
    assert g.radii[:, 0].max() < RADIUS * 1.04 and g.radii[:, 0].min() > 0.12 * 0.95


def test_an_edge_mark_draws_a_missing_line():
    line = np.array([[0.1, 0.5], [0.1, 1.5]])
    g = solved(tube_document(marks=[("front", line, "edge", 6.0)])).geometry["p"]
    np.testing.assert_allclose(g.radii[rows(g, 0.6, 1.4), 0], 0.1, rtol=0.05)


def test_a_line_that_reaches_the_outline_is_passed_where_it_is_a_short_dip():
    base = reconstruct(tube_document(CREASE), refine=False).geometry["p"]
    crossing = rows(base, 0.88, 1.02)
    assert np.abs(base.radii[crossing, 0] / RADIUS - 1).max() > 0.2  # Eq. 3 stops at the crease
    # not a stray line (it touches the outline), but a short dip in the profile: passed
    result = solved(tube_document(CREASE))
    assert result.warnings == []
    np.testing.assert_allclose(result.geometry["p"].radii[crossing, 0], RADIUS, rtol=0.04)
    erase = np.array([[0.225, 1.025], [0.05, 0.85]])  # a background mark stopping 5 pixels short of the outline
    g = solved(tube_document(CREASE, marks=[("front", erase, "background", 4.0)])).geometry["p"]
    np.testing.assert_allclose(g.radii[crossing, 0], RADIUS, rtol=0.04)


def test_a_line_that_reaches_the_outline_and_runs_along_the_part_counts():
    line = np.array([[0.25, 1.5], [0.12, 1.35], [0.12, 0.45]])  # along more than half the part
    g = solved(tube_document(line)).geometry["p"]
    np.testing.assert_allclose(g.radii[rows(g, 0.5, 1.3), 0], 0.12, rtol=0.05)


def test_an_open_outline_is_reported_and_an_edge_mark_closes_it():
    gap = [[RADIUS - 0.02, 1.2], [RADIUS + 0.02, 1.26]]
    result = solved(tube_document(SEAM, gap=gap))
    assert any("'p'" in w and "outline" in w for w in result.warnings)
    patch = np.array([[RADIUS, 1.15], [RADIUS, 1.31]])
    result = solved(tube_document(SEAM, gap=gap, marks=[("front", patch, "edge", 6.0)]))
    assert result.warnings == []
    g = result.geometry["p"]
    np.testing.assert_allclose(g.radii[rows(g, 0.72, 1.28), 0], RADIUS, rtol=0.03)


def test_region_tree_of_a_drawing():
    # an outline with a line inside it and a circle inside that: the adjacency tree of its components
    mask = np.zeros((60, 60), np.uint8)
    cv2.rectangle(mask, (5, 5), (55, 55), 1, 1)
    cv2.line(mask, (40, 15), (40, 45), 1, 1)
    cv2.circle(mask, (20, 30), 5, 1, 1)
    regions = RegionMap.from_mask(mask.astype(bool))
    outline, stray, circle = (int(regions.ink_at(np.array(p))) for p in ([5.5, 30.5], [40.5, 30.5], [15.5, 30.5]))
    inside = int(regions.paper_at(np.array([30.5, 30.5])))
    assert len({outline, stray, circle}) == 3 and inside != regions.root
    skeleton = np.column_stack((np.full(20, 30.5), np.linspace(10, 50, 20)))[None]
    region = regions.part_regions(skeleton, share=0.2, min_seeds=3)
    assert region[0, inside] and region.sum() == 1
    enclosed = regions.enclosed(region)[0]
    assert enclosed[stray] and enclosed[circle] and not enclosed[outline]
