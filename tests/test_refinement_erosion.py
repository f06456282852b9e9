"""Erosion strokes: end caps deformed by Laplacian surface editing to follow the stroke."""

import numpy as np
import pytest
import trimesh
from refinement_scenes import (
    band_iou,
    bevelled_front,
    bevelled_side,
    capped_tube,
    document,
    dome_outline,
    face_problems,
    part,
    polygon_mask,
)
from shapes import cameras

from ortho_widgets import reconstruct
from ortho_widgets.base_mesh.boundaries import Source
from ortho_widgets.base_mesh.sweep import tube_faces, tube_vertices
from ortho_widgets.refinement.erosion import capped_tube_faces, laplacian_edit

WIDTH, DEPTH = 0.25, 0.18  # the tube's half width (X) and half depth (Z)
BOTTOM, RIM, DOME = 0.3, 1.5, 0.22  # the dome rises DOME above the rim
RING, SAMPLES = 32, 40
HALF = {"front": WIDTH, "side": DEPTH}


def dome_masks():
    pair = cameras()
    return {view: polygon_mask(capped_tube(HALF[view], BOTTOM, RIM, DOME), pair[view]) for view in HALF}


def check_mesh(mesh):
    assert mesh.is_volume and mesh.volume > 0
    assert face_problems(mesh, [0.0, 1.0, 0.0]) == (0, 0)  # no degenerate face, none facing inward


def unchanged_far_half(mesh, plain, far):
    """The rings of the far half (indices ``far``) are exactly those of the part without the stroke."""
    rings = mesh.vertices[: SAMPLES * RING].reshape(SAMPLES, RING, 3)[far]
    reference = plain.vertices[: SAMPLES * RING].reshape(SAMPLES, RING, 3)[far]
    np.testing.assert_allclose(rings, reference, atol=1e-9)


@pytest.mark.parametrize("views", [("front",), ("side",), ("front", "side")])
def test_rounded_tip_beyond_a_short_skeleton(views):
    masks = dome_masks()
    keys = [[0.0, BOTTOM, 0.0], [0.0, 0.9, 0.0], [0.0, RIM, 0.0]]  # the skeleton stops at the dome's rim
    erosions = [(view, dome_outline(HALF[view], RIM, DOME)) for view in views]
    plain = reconstruct(document(masks, [part("p", keys)])).parts["p"]
    result = reconstruct(document(masks, [part("p", keys, erosions=erosions)]))
    mesh = result.parts["p"]
    assert result.warnings == []
    for view in HALF:  # the stroke's view follows the stroke; the other sees a dome too, not a fin
        assert band_iou(plain, masks[view], view, RIM - 0.02, RIM + DOME + 0.05) < 0.2
        assert band_iou(mesh, masks[view], view, RIM - 0.02, RIM + DOME + 0.05) >= 0.95, view
    assert mesh.vertices[:, 1].max() == pytest.approx(RIM + DOME, abs=0.01)
    check_mesh(mesh)
    unchanged_far_half(mesh, plain, slice(0, SAMPLES // 2))
    # the planar end at the bottom is still the base mesh's fan
    assert len(mesh.vertices) > len(plain.vertices)


@pytest.mark.parametrize("skeleton_top, below", [(RIM + DOME, 0.0), (RIM + DOME, 0.15), (RIM - 0.2, 0.0)])
def test_the_stroke_sets_the_cap_wherever_the_skeleton_ends(skeleton_top, below):
    # a skeleton drawn tip to tip, or stopping well short of the rim; a stroke that starts down the sides
    masks = dome_masks()
    keys = [[0.0, BOTTOM, 0.0], [0.0, 0.9, 0.0], [0.0, skeleton_top, 0.0]]
    stroke = dome_outline(WIDTH, RIM, DOME, below=below)
    result = reconstruct(document(masks, [part("p", keys, erosions=[("front", stroke)])]))
    mesh = result.parts["p"]
    for view in HALF:
        assert band_iou(mesh, masks[view], view, RIM - 0.02, RIM + DOME + 0.05) >= 0.95, view
    check_mesh(mesh)


def test_samples_a_cap_redraws_are_its_and_not_missing_edges():
    """A part mostly inside its erosion caps: those samples say CAPPED, and no warning asks for the edges
    the stroke replaces (the stroke's own warnings still come)."""
    masks = dome_masks()
    keys = [[0.0, RIM - 0.1, 0.0], [0.0, RIM + DOME - 0.01, 0.0]]  # 70 % of the skeleton under the dome
    erosions = [(view, dome_outline(HALF[view], RIM, DOME)) for view in HALF]
    result = reconstruct(document(masks, [part("p", keys, erosions=erosions)]))
    assert not [w for w in result.warnings if "no edge found" in w]
    assert any("deeper than half" in w for w in result.warnings)
    for view in HALF:
        sources = result.geometry["p"].sources[view]
        assert (sources[-20:] == Source.CAPPED).all()
        assert (sources[:10] == Source.EDGE).all()
        assert 0.5 < (sources == Source.CAPPED).mean() < 0.8


def test_a_stroke_drawn_past_the_outline_is_followed():
    # both drawings end flat at the rim; the user draws a dome above it: the stroke, not the drawing's
    # outline (refinement/hull.py), sets the cap in both views
    pair = cameras()
    masks = {view: polygon_mask(capped_tube(HALF[view], BOTTOM, RIM, 0.0), pair[view]) for view in HALF}
    keys = [[0.0, BOTTOM, 0.0], [0.0, 0.9, 0.0], [0.0, RIM, 0.0]]
    result = reconstruct(document(masks, [part("p", keys, erosions=[("front", dome_outline(WIDTH, RIM, DOME))])]))
    mesh = result.parts["p"]
    assert mesh.vertices[:, 1].max() == pytest.approx(RIM + DOME, abs=0.01)
    check_mesh(mesh)


def test_a_jittery_stroke_of_many_points():
    masks = dome_masks()
    keys = [[0.0, BOTTOM, 0.0], [0.0, 0.9, 0.0], [0.0, RIM, 0.0]]
    stroke = dome_outline(WIDTH, RIM, DOME, n=200) + np.random.default_rng(1).normal(0.0, 0.003, (200, 2))
    result = reconstruct(document(masks, [part("p", keys, erosions=[("front", stroke)])]))
    mesh = result.parts["p"]
    assert result.warnings == []
    assert band_iou(mesh, masks["front"], "front", RIM - 0.02, RIM + DOME + 0.05) >= 0.95
    check_mesh(mesh)


@pytest.mark.parametrize("slope, end", [(0.4, "top"), (0.8, "top"), (0.4, "bottom")])
def test_bevelled_end(slope, end):
    # the tube is cut by the plane Y = middle + slope * X: a slanted line in front, an arch in the side view
    pair = cameras()
    middle = RIM
    front, side = bevelled_front(WIDTH, BOTTOM, middle, slope), bevelled_side(DEPTH, WIDTH, BOTTOM, middle, slope)
    keys = np.array([[0.0, BOTTOM, 0.0], [0.0, 0.9, 0.0], [0.0, middle, 0.0]])
    stroke = np.array([[-WIDTH, middle - slope * WIDTH], [WIDTH, middle + slope * WIDTH]])
    low, high = middle - slope * WIDTH - 0.05, middle + slope * WIDTH + 0.05
    if end == "bottom":  # mirror the scene upside down about Y = 1: the cut is now at the first end
        for outline in (front, side, stroke):
            outline[:, 1] = 2.0 - outline[:, 1]
        keys[:, 1] = 2.0 - keys[:, 1]
        keys = keys[::-1]
        low, high = 2.0 - high, 2.0 - low
    masks = {"front": polygon_mask(front, pair.front), "side": polygon_mask(side, pair.side)}
    plain = reconstruct(document(masks, [part("p", keys)])).parts["p"]
    result = reconstruct(document(masks, [part("p", keys, erosions=[("front", stroke)])]))
    mesh = result.parts["p"]
    assert result.warnings == []
    for view in HALF:
        assert band_iou(mesh, masks[view], view, low, high) >= 0.95, view
        assert band_iou(mesh, masks[view], view, low, high) > band_iou(plain, masks[view], view, low, high)
    check_mesh(mesh)
    far = slice(0, SAMPLES // 2) if end == "top" else slice(SAMPLES // 2, SAMPLES)
    rings = mesh.vertices[: SAMPLES * RING].reshape(SAMPLES, RING, 3)[far]
    np.testing.assert_allclose(rings, plain.vertices[: SAMPLES * RING].reshape(SAMPLES, RING, 3)[far], atol=1e-4)


@pytest.mark.parametrize("steps", [(1, 1), (1, 5), (4, 2)])
def test_cap_grids_close_the_tube_outward(steps):
    samples, ring = 6, 12
    t = np.linspace(0.0, 1.0, samples)
    angle = np.linspace(0.0, 2.0 * np.pi, ring, endpoint=False)
    # rings run counter-clockwise about the tangent +Y (from the normal +X toward the binormal -Z)
    offsets = 0.3 * np.stack((np.cos(angle), np.zeros(ring), -np.sin(angle)), axis=-1)
    centres = np.column_stack((np.zeros(samples), t, np.zeros(samples)))
    rings = tube_vertices(centres, np.broadcast_to(offsets, (samples, ring, 3)))[: samples * ring]
    caps = []
    for count, centre, direction in ((steps[0], centres[0], -1.0), (steps[1], centres[-1], 1.0)):
        scale = np.linspace(1.0, 0.0, count + 1)[1:-1]
        caps += [(centre + s * offsets + direction * 0.1 * (1 - s) * np.array([0, 1, 0])) for s in scale]
        caps.append(centre[None] + direction * np.array([[0.0, 0.1, 0.0]]))
    vertices = np.concatenate([rings] + [c.reshape(-1, 3) for c in caps])
    mesh = trimesh.Trimesh(vertices, capped_tube_faces(samples, ring, *steps), process=False)
    assert mesh.is_volume and mesh.volume > 0


def test_laplacian_editing_moves_only_the_free_vertices_along_their_normals():
    # a flat square grid: lifting its centre makes a smooth bump; the border is fixed
    n = 11
    x, y = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n))
    vertices = np.column_stack((x.ravel(), y.ravel(), np.zeros(n * n)))
    index = np.arange(n * n).reshape(n, n)
    a, b, c, d = index[:-1, :-1].ravel(), index[:-1, 1:].ravel(), index[1:, :-1].ravel(), index[1:, 1:].ravel()
    faces = np.concatenate((np.column_stack((a, b, d)), np.column_stack((a, d, c))))
    border = np.zeros((n, n), bool)
    border[[0, -1], :] = border[:, [0, -1]] = True
    region = np.flatnonzero(~border.ravel())
    centre = index[n // 2, n // 2]
    edited = laplacian_edit(vertices, faces, region, np.array([centre]), np.array([[0.0, 0.0, 1.0]]), flat=region)
    np.testing.assert_array_equal(edited[border.ravel()], vertices[border.ravel()])
    np.testing.assert_allclose(edited[centre], [0.0, 0.0, 1.0])
    np.testing.assert_allclose(edited[:, :2], vertices[:, :2])  # moved along the normals (z) only
    height = edited[:, 2].reshape(n, n)[n // 2]  # the middle row: rises to the centre, smoothly
    assert np.all(np.diff(height[: n // 2 + 1]) > 0) and np.allclose(height, height[::-1], atol=1e-9)


def test_laplacian_editing_of_a_degenerate_surface_returns_its_free_vertices_as_nan():
    """Faces of zero area (a grid folded onto a line) leave the normal equations singular: the free
    vertices come back NaN, for the caller's check to reject, and the fixed ones as they were."""
    xs = np.tile(np.arange(4.0), 4)
    vertices = np.column_stack([xs, np.zeros(16), np.zeros(16)])
    quads = [(i * 4 + j, i * 4 + j + 1, (i + 1) * 4 + j + 1, (i + 1) * 4 + j) for i in range(3) for j in range(3)]
    faces = np.array([tri for a, b, c, d in quads for tri in ((a, b, c), (a, c, d))])
    region, handles = np.array([5, 6, 9, 10]), np.array([5])
    edited = laplacian_edit(
        vertices, faces, region, handles, vertices[handles] + [0.0, 0.0, 0.5], flat=np.array([], int)
    )
    assert np.isnan(edited[[6, 9, 10]]).all()
    fixed = np.setdiff1d(np.arange(16), region)
    np.testing.assert_array_equal(edited[fixed], vertices[fixed])


def test_planar_caps_are_the_base_mesh_fans():
    np.testing.assert_array_equal(capped_tube_faces(7, 9, 1, 1), tube_faces(7, 9))
