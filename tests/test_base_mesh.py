"""The paper's global step (Eq. 3 and generalized cylinders) against shapes whose truth is known."""

import numpy as np
import pytest
import trimesh
from shapes import ORIGIN, PIXELS_PER_UNIT, SIZE, arc, cameras, document_for, elliptic_tube, round_tube

from ortho_widgets import Document, reconstruct
from ortho_widgets.base_mesh.boundaries import (
    EdgeField,
    ViewBoundaries,
    march_to_edges,
    ray_polyline_hits,
    view_rays,
)
from ortho_widgets.base_mesh.cross_sections import (
    SAME_AXIS,
    SOLVED_AXIS,
    area_scale,
    end_on_samples,
    pole_directions,
    quadrant_radii,
    ring_offsets,
)
from ortho_widgets.base_mesh.sweep import bound_to_box
from ortho_widgets.document import DocumentError, Part
from ortho_widgets.geometry.curves import SkeletonCurves
from ortho_widgets.geometry.raster import iou, mesh_silhouette


def straight_tube():
    y = np.linspace(0.3, 1.9, 100)
    return elliptic_tube(np.column_stack((np.zeros_like(y), y, np.zeros_like(y))), 0.35, 0.2)


def curved_tube():
    return elliptic_tube(arc(0.8, -0.6 * np.pi / 2, 0.6 * np.pi / 2, centre=(-0.35, 1.1)), 0.18, 0.28)


def assert_matches_truth(result, truth, masks, *, min_iou=0.98, volume_tolerance=0.03):
    mesh = result.parts["part"]
    assert mesh.is_volume
    pair = cameras()
    for view in ("front", "side"):
        assert iou(mesh_silhouette(mesh, pair[view], SIZE), masks[view]) >= min_iou, view
    assert mesh.volume == pytest.approx(truth.volume, rel=volume_tolerance)


def test_straight_tube_with_different_front_and_side_radii():
    truth = straight_tube()
    doc, masks = document_for(truth, [[0.0, 0.3, 0.0], [0.0, 1.1, 0.0], [0.0, 1.9, 0.0]])
    result = reconstruct(doc)
    assert result.warnings == []
    assert_matches_truth(result, truth, masks)
    # the sections are ellipses with the drawn half-widths: 0.35 across X, 0.2 across Z
    radii = result.geometry["part"].radii[5:-5]
    np.testing.assert_allclose(radii[:, :2], 0.35, rtol=0.02)
    np.testing.assert_allclose(radii[:, 2:], 0.2, rtol=0.03)


def test_a_straight_tube_encloses_the_volume_of_its_elliptic_sections():
    # rings on the ellipse at equal angles of the frame enclosed 0.990 of it (a 32-gon's 0.9936, less at the
    # flatter sections' ends)
    truth = straight_tube()
    doc, _ = document_for(truth, [[0.0, 0.3, 0.0], [0.0, 1.1, 0.0], [0.0, 1.9, 0.0]])
    assert reconstruct(doc).parts["part"].volume == pytest.approx(truth.volume, rel=0.003)


def polygon_area(points):
    """Area of a planar polygon given by its (n, 3) vertices in the X-Y plane (shoelace)."""
    x, y = points[:, 0], points[:, 1]
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


@pytest.mark.parametrize("flatness", [1.0, 0.25, 0.1])
@pytest.mark.parametrize("frame_angle", [0.0, 0.3, 2.0])
def test_rings_enclose_their_ellipse_and_keep_a_flat_section_wide(flatness, frame_angle):
    normal = np.array([[np.cos(frame_angle), np.sin(frame_angle), 0.0]])
    binormal = np.array([[-np.sin(frame_angle), np.cos(frame_angle), 0.0]])  # tangent +Z
    e1, e2 = np.array([[1.0, 0.0, 0.0]]), np.array([[0.0, 1.0, 0.0]])
    a, b = 0.4, 0.4 * flatness
    ring = ring_offsets(normal, binormal, e1, e2, np.array([[a, a, b, b]]), 32)[0]
    assert polygon_area(ring) == pytest.approx(np.pi * a * b, rel=1e-9)
    # the width each view sees lies between the polygon's edge midpoints and its vertices, around the ellipse's
    # (at equal angles of the frame a section with b/a = 0.25 turned 0.3 rad in it kept 94 % of its width)
    low, high = area_scale(32) * np.cos(np.pi / 32), area_scale(32)
    for extent, semi_axis in ((ring[:, 0].max(), a), (ring[:, 1].max(), b)):
        assert low - 1e-9 <= extent / semi_axis <= high + 1e-9
    if flatness == 1.0:  # on a circle the vertices stay at the frame's angles: a tube does not twist
        angles = np.arctan2(ring[:, 1], ring[:, 0]) - frame_angle
        np.testing.assert_allclose(np.cos(angles), np.cos(np.linspace(0, 2 * np.pi, 32, endpoint=False)), atol=1e-12)


def test_a_section_changes_continuously_as_its_skeleton_turns_until_both_views_measure_one_axis():
    # T = unit(1, h, 1): as h goes 1 -> 0 the side view's measured direction turns onto the front view's
    # (|sin| 0.87 -> 0); exact supports of an ellipse a = 0.2 (along e1), b = 0.4 (along e2)
    h = np.linspace(1.0, 0.0, 4001)
    tangents = np.column_stack((np.ones_like(h), h, np.ones_like(h))) / np.sqrt(2.0 + h * h)[:, None]
    e1, m_side = pole_directions(tangents)
    e2 = np.cross(tangents, e1)
    cos, sin = (m_side * e1).sum(axis=1), np.abs((m_side * e2).sum(axis=1))
    a, b = 0.2, 0.4
    support = np.sqrt(a * a * cos * cos + b * b * sin * sin)
    radii = quadrant_radii(np.full((len(h), 2), a), np.column_stack((support, support)), e1, e2, m_side)
    np.testing.assert_allclose(radii[:, :2], a)
    assert (sin > SOLVED_AXIS).any() and (sin < SAME_AXIS).any()
    np.testing.assert_allclose(radii[sin >= SOLVED_AXIS, 2:], b, rtol=1e-12)  # solved where it is well posed
    np.testing.assert_allclose(radii[sin <= SAME_AXIS, 2:], a, rtol=1e-12)  # a circle where nobody sees e2
    # no jump anywhere: a step of at most 0.0004 in |sin| moves b by at most 0.002 (it jumped by b - a = 0.2
    # at SAME_AXIS)
    assert np.abs(np.diff(sin)).max() < 4e-4
    assert np.abs(np.diff(radii[:, 2])).max() < 2e-3
    blended = (sin > SAME_AXIS) & (sin < SOLVED_AXIS)
    assert ((radii[blended, 2] > a) & (radii[blended, 2] < b)).all()


def test_rings_are_bounded_by_the_image_box_along_their_offsets():
    low, high = np.array([-1.0, 0.0, -1.0]), np.array([1.0, 2.0, 1.0])
    angles = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    circle = np.column_stack((np.cos(angles), np.sin(angles), np.zeros(16)))  # in the X-Y plane
    centres = np.array([[[0.0, 1.0, 0.0], [0.7, 1.0, 0.0]]])  # (1, 2, 3)
    offsets = np.stack((0.5 * circle, 0.5 * circle))[None]  # (1, 2, 16, 3): the second crosses X = 1
    reach = np.full((1, 2), 0.5)
    bounded = bound_to_box(centres, offsets, reach, low, high)
    vertices = centres[:, :, None] + bounded
    assert (vertices >= low - 1e-12).all() and (vertices <= high + 1e-12).all()
    np.testing.assert_array_equal(bounded[0, 0], offsets[0, 0])  # the ring inside keeps every vertex
    crossing = offsets[0, 1, :, 0] > 0.3
    assert crossing.any()
    np.testing.assert_allclose(vertices[0, 1, crossing, 0], 1.0)  # stopped on the wall X = 1...
    # ...along their own offsets, shortened, not turned
    np.testing.assert_allclose(np.cross(bounded[0, 1], offsets[0, 1]), 0.0, atol=1e-12)
    np.testing.assert_array_equal(bounded[0, 1, ~crossing], offsets[0, 1, ~crossing])
    # a ring wholly inside comes back as the same array (no copy on every update)
    inside = offsets[:, :1].copy()
    assert bound_to_box(centres[:, :1], inside, reach[:, :1], low, high) is inside
    # a centre past a wall (a skeleton curving out of an image between its key points): its vertices reach no
    # farther out than it, and those that turn back inside keep their offsets
    outside = np.array([[[1.2, 1.0, 0.0]]])
    kept = bound_to_box(outside, 0.5 * circle[None, None], reach[:, :1], low, high)[0, 0]
    inward = circle[:, 0] <= 0
    np.testing.assert_allclose(kept[~inward, 0], 0.0, atol=1e-15)
    np.testing.assert_array_equal(kept[inward], 0.5 * circle[inward])


def test_curved_skeleton():
    truth = curved_tube()
    keys = arc(0.8, -0.6 * np.pi / 2, 0.6 * np.pi / 2, centre=(-0.35, 1.1), n=5)
    doc, masks = document_for(truth, keys)
    result = reconstruct(doc)
    assert_matches_truth(result, truth, masks)


def test_off_centre_skeleton_gives_an_asymmetric_section():
    truth = straight_tube()
    # a skeleton drawn 0.1 to the right of the tube's axis in the front view
    doc, masks = document_for(truth, [[0.1, 0.3, 0.0], [0.1, 1.9, 0.0]])
    result = reconstruct(doc)
    a_plus, a_minus = result.geometry["part"].radii[20, :2]
    assert a_plus == pytest.approx(0.25, rel=0.03) and a_minus == pytest.approx(0.45, rel=0.03)
    assert_matches_truth(result, truth, masks)


def test_horizontal_part_seen_end_on_in_the_side_view():
    # a tube along X: the side view sees its section, not its length
    x = np.linspace(-0.8, 0.8, 100)
    truth = elliptic_tube(np.column_stack((x, np.full_like(x, 1.0), np.zeros_like(x))), 0.2, 0.3)
    doc, masks = document_for(truth, [[-0.8, 1.0, 0.0], [0.8, 1.0, 0.0]])
    result = reconstruct(doc)
    radii = result.geometry["part"].radii[5:-5]
    np.testing.assert_allclose(radii, np.array([[0.2, 0.2, 0.3, 0.3]]).repeat(len(radii), 0), rtol=0.05)
    assert_matches_truth(result, truth, masks, min_iou=0.97)


@pytest.mark.parametrize("elevation", [0.0, 8.0])
@pytest.mark.parametrize("degrees", [6.0, 10.0, 12.0])
def test_a_part_turned_off_the_side_views_axis_is_not_measured_deeper_by_its_own_length(degrees, elevation):
    # a tube along X turned about Y (and raised): the side view sees it nearly end-on (projected tangent < 0.25),
    # its rays run along the short projected skeleton and meet the outline of the whole tube; flat, it measured
    # b 0.28-0.36 for 0.22 (volume 1.26-1.62 times the truth) before the sections' own extents were taken out
    # of the envelope, raised 8 degrees 1.05-1.13, and 0.84-0.91 with sections taken as round across the rays
    centre = np.array([0.0, 1.0, 0.0])
    up = np.radians(elevation)
    half = 0.55 * np.array([np.cos(up), np.sin(up), 0.0])
    x = np.linspace(-1.0, 1.0, 100)[:, None]
    truth = elliptic_tube(centre + x * half, 0.12, 0.22)
    turn = trimesh.transformations.rotation_matrix(np.radians(degrees), [0, 1, 0], point=centre)
    truth.apply_transform(turn)
    doc, masks = document_for(truth, trimesh.transform_points(np.array([centre - half, centre, centre + half]), turn))
    for refine in (False, True):
        result = reconstruct(doc, refine=refine)
        # within 2 px of the truth at every section
        np.testing.assert_allclose(result.geometry["part"].radii[5:-5, 2:], 0.22, rtol=0, atol=2 / PIXELS_PER_UNIT)
        assert result.parts["part"].volume == pytest.approx(truth.volume, rel=0.02)
    assert_matches_truth(result, truth, masks, min_iou=0.97)


def test_a_part_seen_end_on_over_half_its_length_keeps_the_sections_there():
    # along X (end-on in the side view), then bending down and forward: every sample's offset along an end-on
    # ray used to count, however far off the ray's line, and the end-on sections fell to the floor (0.86 of
    # the volume)
    keys = np.array([[-0.6, 1.3, 0.0], [-0.1, 1.3, 0.0], [0.1, 0.7, 0.45]])
    centres, _ = SkeletonCurves([keys]).evaluate(np.linspace(0.0, 1.0, 400))
    truth = round_tube(centres[0], 0.1)
    doc, masks = document_for(truth, keys)
    for refine in (False, True):
        result = reconstruct(doc, refine=refine)
        assert end_on_samples(result.geometry["part"].tangents)[1].sum() >= 8
        assert result.parts["part"].volume == pytest.approx(truth.volume, rel=0.03)
        np.testing.assert_allclose(result.geometry["part"].radii[2:12], 0.1, rtol=0, atol=2 / PIXELS_PER_UNIT)


def test_an_end_on_sections_extent_leaves_out_the_skeleton_along_its_ray_but_not_off_it():
    # one part's five samples in pixels: three on the ray's line (+x), one 2 px off it, one 60 px off it (a bend
    # away); the middle sample is seen end-on, its rays along +x and -x, its section 10 px wide across them
    origins = np.array([[[10.0, 0.0], [12.0, 0.0], [15.0, 0.0], [19.0, 2.0], [24.0, 60.0]]])
    directions = np.tile([1.0, 0.0], (1, 5, 1))
    end_on = np.array([[False, False, True, False, False]])
    boundaries = ViewBoundaries(origins, directions, np.ones((1, 5)), np.zeros((1, 5, 2)), np.zeros((1, 5, 2)), end_on)
    distance = np.full((1, 5, 2), 30.0)
    distance[0, 2] = [25.0, 20.0]  # +x: to the far side of the ellipse round x = 19; -x: beyond the one round x = 10
    across = np.full((1, 5), 10.0)
    extents = boundaries.section_extents_px(distance, across)
    # +x: the ellipse (r along, 10 across) round (19, 2) reaches x = 15 + 25 when r sqrt(1 - (2 / 10)^2) = 21; the
    # sample 60 px off the line, more than 10, does not count
    np.testing.assert_allclose(extents[0, 2], [21.0 / np.sqrt(0.96), 15.0])
    # the samples not seen end-on keep their distances
    np.testing.assert_array_equal(np.delete(extents[0], 2, axis=0), 30.0)
    # with no width across (NaN) the sections are taken as wide across as along: 25 px
    unknown = boundaries.section_extents_px(distance, np.full((1, 5), np.nan))
    np.testing.assert_allclose(unknown[0, 2, 0], 21.0 / np.sqrt(1.0 - 4.0 / 625.0))
    distance[0, 2, 0] = np.nan  # NaN stays NaN
    assert np.isnan(boundaries.section_extents_px(distance, across)[0, 2, 0])


def test_every_part_is_closed_and_outward():
    truth = curved_tube()
    doc, _ = document_for(truth, arc(0.8, -0.9, 0.9, centre=(-0.35, 1.1), n=4))
    result = reconstruct(doc, samples=12, ring=7)
    mesh = result.parts["part"]
    assert mesh.is_volume and mesh.volume > 0
    assert len(mesh.vertices) == 12 * 7 + 2
    # the combined mesh holds every part
    assert len(result.mesh.faces) == len(mesh.faces)


def blank_document(keys_front, keys_side):
    white = np.full(SIZE + (3,), 255, np.uint8)
    doc = Document.from_images(white, white, origin=ORIGIN, pixels_per_unit=PIXELS_PER_UNIT)
    doc.parts.append(Part("ghost", {"front": keys_front, "side": keys_side}))
    return doc


def test_no_edge_within_reach_falls_back_with_a_warning_naming_the_part():
    doc = blank_document([[256.0, 400.0], [256.0, 200.0]], [[256.0, 400.0], [256.0, 200.0]])
    result = reconstruct(doc)
    assert result.parts["ghost"].is_volume
    assert any("'ghost'" in w and "no boundary" in w for w in result.warnings)
    # nothing in either view: each view's warning says the width is a default one, not the other view's
    nothing = [w for w in result.warnings if "'ghost': no edge found" in w]
    assert len(nothing) == 2 and all("it takes a default width" in w for w in nothing), nothing


def test_skeleton_off_the_image_is_refused_and_does_not_crash_the_core():
    doc = blank_document([[-300.0, 400.0], [-300.0, 200.0]], [[900.0, 400.0], [900.0, 200.0]])
    with pytest.raises(DocumentError) as caught:
        reconstruct(doc)
    assert caught.value.problems == [
        "parts[0].alignment.front: point 0 (-300, 400) lies outside the front image (512 x 512 pixels)",
        "parts[0].alignment.side: point 0 (900, 400) lies outside the side image (512 x 512 pixels)",
    ]
    result = reconstruct(doc, check=False)  # what the model runs: the core still builds a part
    assert result.parts["ghost"].is_volume
    assert any("'ghost'" in w for w in result.warnings)


def test_reconstruct_refuses_what_is_not_a_valid_document():
    doc = blank_document([[256.0, 400.0], [256.0, 200.0]], [[256.0, 400.0], [256.0, 200.0]])
    doc.parts[0].alignment["front"][1, 0] = np.nan  # edited in memory, never validated
    with pytest.raises(DocumentError, match=r"parts\[0\].alignment.front: key points must be finite"):
        reconstruct(doc)
    doc.parts[0].alignment["front"][1, 0] = 256.0
    doc.parts.append(Part("ghost", doc.parts[0].alignment))
    with pytest.raises(DocumentError, match='"ghost" is used twice'):
        reconstruct(doc)
    with pytest.raises(
        TypeError, match=r"reconstruct needs a Document \(Document.load\(path\) reads a file\), got str"
    ):
        reconstruct("character.json")


def test_reconstruct_arguments_are_checked():
    doc = blank_document([[256.0, 400.0], [256.0, 200.0]], [[256.0, 400.0], [256.0, 200.0]])
    with pytest.raises(TypeError, match="samples must be an integer, got 2.5"):
        reconstruct(doc, samples=2.5)
    with pytest.raises(ValueError, match="ring must be at least 3, got 0"):
        reconstruct(doc, ring=0)
    with pytest.raises(TypeError, match="samples must be an integer, got '40'"):
        reconstruct(doc, samples="40")
    with pytest.raises(TypeError, match="refine must be True or False, got 'no'"):
        reconstruct(doc, refine="no")  # a non-empty string was taken as True
    with pytest.raises(ValueError, match="parts: 'ghost' named more than once"):
        reconstruct(doc, parts=["ghost", "ghost"])
    assert list(reconstruct(doc, parts="ghost").parts) == ["ghost"]


def test_a_document_without_parts_gives_an_empty_reconstruction():
    doc = blank_document([[256.0, 400.0], [256.0, 200.0]], [[256.0, 400.0], [256.0, 200.0]])
    doc.parts.clear()
    result = reconstruct(doc)
    assert result.parts == {} and result.warnings == [] and len(result.mesh.faces) == 0
    assert (
        reconstruct(blank_document([[256.0, 400.0], [256.0, 200.0]], [[256.0, 400.0], [256.0, 200.0]]), parts=[]).parts
        == {}
    )


def test_coincident_key_points_fall_back_to_a_small_part():
    truth = straight_tube()
    doc, _ = document_for(truth, [[0.0, 1.1, 0.0], [0.0, 1.1, 0.0]])
    result = reconstruct(doc)
    mesh = result.parts["part"]
    assert mesh.is_volume
    assert any("'part'" in w and "coincide" in w for w in result.warnings)
    # sized from the drawing: as wide as the tube
    assert mesh.extents[0] == pytest.approx(0.7, rel=0.05)


def test_one_part_of_many_is_reconstructed_alone():
    truth = straight_tube()
    doc, _ = document_for(truth, [[0.0, 0.3, 0.0], [0.0, 1.9, 0.0]])
    doc.parts.append(
        Part(
            "twin",
            {"front": doc.parts[0].alignment["front"] + [2, 0], "side": doc.parts[0].alignment["side"]},
        )
    )
    both = reconstruct(doc)
    alone = reconstruct(doc, parts=["twin"])
    assert list(both.parts) == ["part", "twin"] and list(alone.parts) == ["twin"]
    np.testing.assert_allclose(alone.parts["twin"].vertices, both.parts["twin"].vertices)


def test_resolution_is_a_keyword_and_is_checked():
    truth = straight_tube()
    doc, _ = document_for(truth, [[0.0, 0.3, 0.0], [0.0, 1.9, 0.0]])
    assert len(reconstruct(doc, samples=10, ring=8).parts["part"].vertices) == 82
    with pytest.raises(ValueError, match="samples"):
        reconstruct(doc, samples=1)


def test_rays_of_a_skeleton_on_a_pixel_corner_do_not_depend_on_round_off():
    # a part seen end-on whose skeleton projects onto a whole pixel: the march reads floor(x), so the
    # round-off by which two batches differ in its samples must not reach the rays
    camera = cameras().front
    on_corner = np.array([[[0.25, 0.5, 0.0], [0.25, 0.5, -1.0]]])  # pixel (ORIGIN + 0.25 k, ...), whole
    nudged = on_corner + np.array([-1e-14, 1e-14, 0.0])
    measured = np.broadcast_to([1.0, 0.0, 0.0], on_corner.shape)
    exact, near = view_rays(camera, on_corner, measured), view_rays(camera, nudged, measured)
    assert np.all(exact[0] == np.round(exact[0]))
    for a, b in zip(exact, near, strict=True):
        np.testing.assert_array_equal(a, b)


def test_march_finds_the_centre_of_the_line_it_crosses():
    mask = np.zeros((100, 100), bool)
    mask[:, 60:63] = True  # a 3-pixel line whose centre is at x = 61.5
    field = EdgeField.from_mask(mask)
    distance = march_to_edges(field, [[10.0, 50.5], [10.0, 20.5], [70.0, 50.5]], [[1, 0], [1, 0], [1, 0]], 200)
    np.testing.assert_allclose(distance[:2], 51.5, atol=0.5)
    assert np.isnan(distance[2])  # nothing to the right of the line


def test_march_never_jumps_over_a_thin_diagonal_line():
    mask = np.eye(200, dtype=bool) | np.eye(200, k=1, dtype=bool)
    field = EdgeField.from_mask(mask)
    rng = np.random.default_rng(0)
    angles = rng.uniform(0, 2 * np.pi, 500)
    origins = np.column_stack((np.full(500, 150.0), np.full(500, 50.0)))  # below-right of the diagonal
    directions = np.column_stack((np.cos(angles), np.sin(angles)))
    distance = march_to_edges(field, origins, directions, 400)
    # where each ray meets the line x - y = 0.5 (the band's middle), if it does inside the image
    along = (origins[:, 0] - origins[:, 1] - 0.5) / (directions[:, 1] - directions[:, 0])
    meet = origins + along[:, None] * directions
    reaches = (along > 0) & np.all((meet >= 1) & (meet <= 199), axis=1)
    assert reaches.sum() > 100
    assert not np.isnan(distance[reaches]).any()
    np.testing.assert_allclose(distance[reaches], along[reaches], atol=2.5)


def test_ray_polyline_hits():
    polyline = np.array([[5.0, -5.0], [5.0, 5.0], [10.0, 5.0]])
    d = ray_polyline_hits([[0.0, 0.0], [0.0, 0.0], [0.0, 7.0]], [[1.0, 0.0], [-1.0, 0.0], [1.0, 0.0]], polyline)
    assert d[0] == pytest.approx(5.0) and np.isnan(d[1]) and np.isnan(d[2])


def test_result_meshes_are_plain_trimesh():
    truth = straight_tube()
    doc, _ = document_for(truth, [[0.0, 0.3, 0.0], [0.0, 1.9, 0.0]])
    result = reconstruct(doc)
    assert isinstance(result.parts["part"], trimesh.Trimesh)
    assert set(result.timings) >= {"skeletons", "boundaries", "mesh", "total"}


def test_signed_volumes_are_the_enclosed_volumes_and_negative_inside_out():
    from ortho_widgets.base_mesh.sweep import outward, signed_volumes

    box, ball = trimesh.creation.box((1.0, 2.0, 3.0)), trimesh.creation.icosphere(subdivisions=2)
    for mesh in (box, ball):
        vertices, faces = np.asarray(mesh.vertices)[None], np.asarray(mesh.faces)
        assert signed_volumes(vertices, faces)[0] == pytest.approx(mesh.volume, rel=1e-12)
        assert signed_volumes(vertices, faces[:, ::-1])[0] == pytest.approx(-mesh.volume, rel=1e-12)
    inside_out = trimesh.Trimesh(box.vertices, box.faces[:, ::-1], process=False)
    assert outward(box) is box and not inside_out.is_volume
    assert outward(inside_out).is_volume and outward(inside_out).volume == pytest.approx(box.volume)


def test_a_part_whose_skeleton_stands_on_a_line_is_told_to_move_it_off():
    # a part seen end-on in front, its one projected point on the drawing's outline there: every ray starts on that
    # line and measures nothing, so the front view says nothing of its width ("no edge found" alone did not say why)
    from ortho_widgets.data import sample_path
    from ortho_widgets.reconstruct import edge_field

    doc = Document.load(sample_path())
    row = 250.0
    on_line = float(np.flatnonzero(edge_field(doc.views["front"].pixels).mask[int(row)])[0]) + 0.5
    messages = {}
    for x in (on_line, 280.0):  # on the arm's outline, then inside the torso
        data = doc.to_dict()
        data["parts"] = [
            {"name": "stub", "alignment": {"front": [[x, row], [x, row]], "side": [[270.0, row], [300.0, row]]}}
        ]
        result = reconstruct(Document.from_dict(data, base_dir=sample_path().parent))
        messages[x] = [w for w in result.warnings if "no edge found" in w]
    assert messages[on_line] == [
        # nothing at all in the front view: the part takes the side view's width, which the warning says (it had
        # said "interpolated")
        "part 'stub': no edge found for 100% of its front boundary; it takes the side view's width (add an addition "
        "stroke or an edge mark); 100% of its skeleton samples stand on a drawn line there, from which a ray "
        "measures nothing: move the skeleton off the line"
    ]
    assert messages[280.0] == []
