"""The outline bound (refinement/hull.py): no ring vertex reaches past the drawn outline in either view."""

import cv2
import numpy as np
import pytest
import trimesh
from shapes import SIZE, cameras, document_for

from ortho_widgets import reconstruct
from ortho_widgets.config import Resolution
from ortho_widgets.document import Part, Stroke
from ortho_widgets.geometry.cameras import Camera, StereoPair
from ortho_widgets.geometry.raster import iou, mesh_silhouette
from ortho_widgets.metrics import volume_iou
from ortho_widgets.refinement.hull import bound_rings
from ortho_widgets.refinement.regions import RegionMap


def circle_map(radius: float = 40.0, centre=(100.0, 100.0)) -> RegionMap:
    """The region map of a circle outline 3 px wide, centred on the pixel point ``centre``."""
    mask = np.zeros((200, 200), np.uint8)
    cv2.circle(mask, (int(centre[0] * 16), int(centre[1] * 16)), int(radius * 16), 1, 3, cv2.LINE_8, 4)
    return RegionMap.from_mask(mask.astype(bool))


def bound_circle(offsets, *, centre=(100.0, 100.0), held=True):
    """``offsets`` (n, 3) bounded around a section centred on pixel ``centre`` in both views (x = X = -Z,
    y = 200 - Y), whose drawings are both the circle of :func:`circle_map`."""
    regions = circle_map()
    pair = StereoPair(Camera("front", (0.0, 200.0), 1.0), Camera("side", (0.0, 200.0), 1.0))
    centres = np.array([[[centre[0], 200.0 - centre[1], -centre[0]]]])
    held_sides = np.full((1, 1, 2), held)
    rays = np.array([[[1.0, 0.0]]])
    return bound_rings(
        pair,
        {"front": [regions], "side": [regions]},
        {"front": held_sides, "side": held_sides},
        {"front": rays, "side": rays},
        centres,
        offsets[None, None],
    )[0, 0]


def ring_offsets(radius: float, n: int = 24) -> np.ndarray:
    angle = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return np.column_stack((radius * np.cos(angle), radius * np.sin(angle), np.zeros(n)))


def test_vertices_past_the_outline_end_on_its_middle_and_the_others_stay():
    outside = ring_offsets(70.0)
    bounded = bound_circle(outside)
    # the outline is 3 px wide around radius 40: its middle, within the march's pixel steps
    np.testing.assert_allclose(np.linalg.norm(bounded, axis=1), 40.0, atol=1.5)
    np.testing.assert_allclose(bounded / np.linalg.norm(bounded, axis=1, keepdims=True), outside / 70.0, atol=1e-12)
    inside = ring_offsets(30.0)
    np.testing.assert_array_equal(bound_circle(inside), inside)


def test_vertices_are_left_alone_where_the_drawing_does_not_bound_them():
    outside = ring_offsets(70.0)
    # a section centred off the drawing (a skeleton drawn in the air, an outline with a gap)
    np.testing.assert_array_equal(bound_circle(outside, centre=(5.0, 5.0)), outside)
    # a side whose boundary an addition stroke or an erosion cap sets
    np.testing.assert_array_equal(bound_circle(outside, held=False), outside)


def wedge_prism(length: float = 0.8) -> trimesh.Trimesh:
    """A prism along Z whose section is a pentagon pointing down (a chest between the front legs)."""
    section = np.array([[-0.25, 1.2], [0.25, 1.2], [0.25, 0.85], [0.0, 0.6], [-0.25, 0.85]])
    n = len(section)
    ends = [np.column_stack((section, np.full(n, z))) for z in (-length / 2, length / 2)]
    k = np.arange(n)
    sides = np.concatenate(
        (np.column_stack((k, (k + 1) % n, n + k)), np.column_stack(((k + 1) % n, n + (k + 1) % n, n + k)))
    )
    fan = np.column_stack((np.zeros(n - 2, int), k[1:-1], k[2:]))  # the pentagon is convex
    faces = np.concatenate((sides, fan[:, ::-1], fan + n))
    prism = trimesh.Trimesh(np.concatenate(ends), faces, process=False)
    if prism.volume < 0:
        prism.invert()
    assert prism.is_volume
    return prism


@pytest.mark.parametrize("view", ["front", "side"])
def test_a_part_seen_end_on_keeps_to_its_drawn_outline(view):
    truth = wedge_prism()
    skeleton = np.array([[0.0, 0.95, 0.38], [0.0, 0.95, 0.0], [0.0, 0.95, -0.38]])
    if view == "side":  # along X, seen end-on from the side
        turn = trimesh.transformations.rotation_matrix(np.pi / 2, [0.0, 1.0, 0.0])
        truth.apply_transform(turn)
        skeleton = trimesh.transform_points(skeleton, turn)
    doc, masks = document_for(truth, skeleton)
    base = reconstruct(doc, refine=False).parts["part"]
    refined = reconstruct(doc).parts["part"]
    pair = cameras()
    seen = {name: mesh_silhouette(mesh, pair[view], SIZE) for name, mesh in (("base", base), ("refined", refined))}
    # the elliptic sections bulge past the pointed bottom; bounded, they keep inside the outline
    drawn = masks[view]
    assert (seen["base"] & ~drawn).sum() / drawn.sum() > 0.05
    assert (seen["refined"] & ~drawn).sum() / drawn.sum() < 0.01
    # (measured: IoU 0.80 -> 0.88; the ellipses cannot fill the pentagon's upper corners)
    assert iou(seen["refined"], drawn) > max(0.86, iou(seen["base"], drawn) + 0.05)
    other = "side" if view == "front" else "front"
    assert iou(mesh_silhouette(refined, pair[other], SIZE), masks[other]) > 0.94
    assert volume_iou([refined], truth) > volume_iou([base], truth) + 0.05  # (measured: 0.76 -> 0.83)
    assert refined.is_volume


def test_the_tube_next_to_an_erosion_cap_is_bounded_in_the_other_view():
    # the pentagon prism seen end-on in front, one end redrawn by an erosion stroke in the side view: the
    # stroke sets that cap, but the tube beside it still keeps to the front outline
    truth = wedge_prism()
    doc, masks = document_for(truth, [[0.0, 0.95, 0.38], [0.0, 0.95, 0.0], [0.0, 0.95, -0.38]])
    angle = np.linspace(np.pi / 2, -np.pi / 2, 24)  # around the front end, from the top to the bottom
    cap = np.column_stack((-0.32 - 0.08 * np.cos(angle), 0.9 + 0.3 * np.sin(angle)))  # side plane (h = -Z, Y)
    doc.parts[0] = Part(
        doc.parts[0].name, doc.parts[0].alignment, erosions=[Stroke("side", cameras().side.plane_to_pixels(cap))]
    )
    mesh = reconstruct(doc).parts["part"]
    samples, ring = Resolution.samples, Resolution.ring
    x, y = cameras().front.pixel_coordinates(mesh.vertices[: samples * ring])
    drawn = cv2.dilate(masks["front"].astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)  # the line's width
    inside = drawn[np.clip(y.astype(int), 0, SIZE[0] - 1), np.clip(x.astype(int), 0, SIZE[1] - 1)]
    assert inside.all()
    assert mesh.is_volume
