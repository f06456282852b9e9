"""Synthetic drawings: silhouettes of analytic shapes, occluding contours, creases, pencil, calibration."""

from __future__ import annotations

import base64

import cv2
import numpy as np
import pytest
import trimesh

from ortho_widgets.geometry.cameras import Camera
from ortho_widgets.geometry.raster import iou, triangle_fragments
from ortho_widgets.metrics import silhouette_iou
from ortho_widgets.synth import PencilStyle, draw_views, normalize_mesh

SIZE = (256, 320)  # (height, width)


def pixel_centres(shape):
    rows, cols = np.mgrid[0 : shape[0], 0 : shape[1]]
    return cols + 0.5, rows + 0.5


def near_line(lines: np.ndarray, points: np.ndarray, radius: float) -> np.ndarray:
    """(n,) bool: whether each (n, 2) pixel point has a line pixel within ``radius``."""
    distance = cv2.distanceTransform((~lines).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    cols = np.clip(np.floor(points[:, 0]).astype(int), 0, lines.shape[1] - 1)
    rows = np.clip(np.floor(points[:, 1]).astype(int), 0, lines.shape[0] - 1)
    return distance[rows, cols] <= radius


def circle(centre, radius, n=360):
    angle = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack((centre[0] + radius * np.cos(angle), centre[1] + radius * np.sin(angle)))


# -- the rasteriser under the z-buffer ---------------------------------------------------------------
def test_fragments_cover_a_tiling_exactly_once():
    # a 20 x 20 grid of squares, each split in two, with every vertex on a pixel centre (the worst case)
    n, step = 20, 3
    xs, ys = np.meshgrid(np.arange(n + 1) * step + 0.5, np.arange(n + 1) * step + 0.5)
    points = np.column_stack((xs.ravel(), ys.ravel()))
    index = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b, c, d = (
        index[:-1, :-1].ravel(),
        index[1:, :-1].ravel(),
        index[1:, 1:].ravel(),
        index[:-1, 1:].ravel(),
    )
    faces = np.concatenate([np.column_stack((a, b, c)), np.column_stack((a, c, d))])
    hits = np.zeros(100 * 100, int)
    for _, pixel, weights in triangle_fragments(points, faces, (100, 100), budget=500):
        np.add.at(hits, pixel, 1)
        assert np.allclose(weights.sum(axis=1), 1.0) and weights.min() >= 0
    hits = hits.reshape(100, 100)
    assert set(np.unique(hits)) == {0, 1}
    assert hits.sum() == (n * step) ** 2  # half-open: the far boundary row and column stay empty


# -- silhouettes ------------------------------------------------------------------------------------
def test_sphere_silhouettes_are_discs():
    radius = 0.4
    sphere = trimesh.creation.icosphere(subdivisions=5, radius=radius)
    sphere.apply_translation([0.1, 0.5, -0.2])
    drawings = draw_views(sphere, size=SIZE)
    x, y = pixel_centres(SIZE)
    for name, centre in (("front", [0.1, 0.5, -0.2]), ("side", [0.1, 0.5, -0.2])):
        camera = drawings.cameras[name]
        cx, cy = camera.project(centre)[0]
        disc = (x - cx) ** 2 + (y - cy) ** 2 < (radius * camera.pixels_per_unit) ** 2
        assert iou(drawings.silhouettes[name], disc) > 0.98
        # the outline is drawn on the disc's boundary
        assert near_line(drawings.lines[name], circle((cx, cy), radius * camera.pixels_per_unit), 1.0).all()


def test_box_silhouettes_are_rectangles():
    extents = np.array([0.6, 1.0, 0.3])
    box = trimesh.creation.box(extents=extents)
    box.apply_translation([0.0, 0.5, 0.0])
    drawings = draw_views(box, size=SIZE)
    x, y = pixel_centres(SIZE)
    for name, h_extent in (("front", extents[0]), ("side", extents[2])):
        camera = drawings.cameras[name]
        k = camera.pixels_per_unit
        ox, oy = camera.origin
        rectangle = (np.abs(x - ox) < h_extent * k / 2) & (y > oy - extents[1] * k) & (y < oy)
        assert iou(drawings.silhouettes[name], rectangle) > 0.98


def test_silhouettes_match_the_metric_rasteriser():
    mesh = trimesh.creation.capsule(height=0.6, radius=0.2)
    drawings = draw_views(mesh, size=SIZE)
    for name in ("front", "side"):
        assert silhouette_iou(mesh, drawings.cameras[name], drawings.silhouettes[name]) == 1.0


# -- inner lines ------------------------------------------------------------------------------------
def sphere_in_front_of_box():
    box = trimesh.creation.box(extents=[1.0, 1.0, 0.4])
    box.apply_translation([0.0, 0.5, 0.0])
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=0.2)
    sphere.apply_translation([0.1, 0.5, 0.45])  # wholly in front of the box (z from 0.25 to 0.65)
    return box, sphere


def test_sphere_in_front_of_box_shows_an_occluding_contour():
    box, sphere = sphere_in_front_of_box()
    scene = trimesh.util.concatenate([box, sphere])
    drawings = draw_views(scene, size=SIZE)
    front = drawings.cameras.front
    centre = front.project([0.1, 0.5, 0.45])[0]
    ring = circle(centre, 0.2 * front.pixels_per_unit)
    silhouette = drawings.silhouettes["front"]
    # the sphere's outline lies inside the box's silhouette, away from its outline ...
    inner = cv2.erode(silhouette.astype(np.uint8), np.ones((9, 9), np.uint8)).astype(bool)
    assert inner[ring[:, 1].astype(int), ring[:, 0].astype(int)].all()
    # ... and is drawn all round
    assert near_line(drawings.lines["front"], ring, 1.0).mean() > 0.98
    # the box alone has no line there
    alone = draw_views(box, size=SIZE, pixels_per_unit=front.pixels_per_unit)
    assert not near_line(alone.lines["front"], ring, 2.0).any()


def test_sharp_creases_are_drawn_and_smooth_surfaces_are_not():
    box = trimesh.creation.box(extents=[0.5, 1.0, 0.5])
    box.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 4, [0, 1, 0]))
    box.apply_translation([0.0, 0.5, 0.0])
    drawings = draw_views(box, size=SIZE)
    front = drawings.cameras.front
    # the vertical edge at X = 0 facing the camera is a 90-degree crease
    edge = front.project(np.column_stack((np.zeros(50), np.linspace(0.05, 0.95, 50), np.full(50, 0.35))))
    assert near_line(drawings.lines["front"], edge, 1.0).all()
    assert not near_line(draw_views(box, size=SIZE, crease_angle=95.0).lines["front"], edge, 2.0).any()
    # a fine sphere has no line inside its outline
    sphere = draw_views(trimesh.creation.icosphere(subdivisions=5, radius=0.4), size=SIZE)
    for name in ("front", "side"):
        inside = cv2.erode(sphere.silhouettes[name].astype(np.uint8), np.ones((7, 7), np.uint8)).astype(bool)
        assert not (sphere.lines[name] & inside).any()


def test_line_width_sets_the_stroke_width():
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=0.4)
    thin = draw_views(sphere, size=SIZE, line_width=2).front
    thick = draw_views(sphere, size=SIZE, line_width=6).front
    dark_thin, dark_thick = np.count_nonzero(thin[..., 0] < 128), np.count_nonzero(thick[..., 0] < 128)
    assert 2.5 < dark_thick / dark_thin < 3.5


# -- pencil -----------------------------------------------------------------------------------------
def test_pencil_differs_from_ink_but_keeps_the_lines():
    box, sphere = sphere_in_front_of_box()
    scene = trimesh.util.concatenate([box, sphere])
    ink = draw_views(scene, size=SIZE)
    pencil = draw_views(scene, size=SIZE, style="pencil", seed=3)
    assert not np.array_equal(ink.front, pencil.front)
    assert np.array_equal(ink.lines["front"], pencil.lines["front"])
    gray = pencil.front.astype(float).mean(axis=2)
    lines = ink.lines["front"]
    distance = cv2.distanceTransform((~lines).astype(np.uint8), cv2.DIST_L2, 3)
    paper = gray[distance > 8]
    assert paper.std() > 2.0  # uneven, grainy paper
    assert paper.mean() > 190
    darkest_nearby = cv2.erode(gray, np.ones((7, 7), np.uint8))  # minimum within 3 pixels
    assert np.mean(darkest_nearby[lines] < paper.mean() - 60) > 0.95
    assert np.mean(gray[distance > 8] > paper.mean() - 40) > 0.999
    # strokes are grey, not black
    assert np.percentile(gray[lines], 5) > 40


def test_pencil_is_deterministic_for_a_seed():
    sphere = trimesh.creation.icosphere(subdivisions=3, radius=0.4)
    first = draw_views(sphere, size=SIZE, style="pencil", seed=7)
    assert np.array_equal(first.front, draw_views(sphere, size=SIZE, style="pencil", seed=7).front)
    assert not np.array_equal(first.front, draw_views(sphere, size=SIZE, style="pencil", seed=8).front)
    custom = draw_views(sphere, size=SIZE, style=PencilStyle(wobble=0.0, second_pass=0.0), seed=7)
    assert not np.array_equal(first.front, custom.front)


# -- calibration ------------------------------------------------------------------------------------
def test_views_share_row_and_scale_and_fit_the_mesh():
    mesh = trimesh.creation.box(extents=[2.0, 1.0, 0.5])
    mesh.apply_translation([3.0, 1.0, -1.0])
    drawings = draw_views(mesh, size={"front": (200, 300), "side": (240, 160)}, margin=0.1)
    front, side = drawings.cameras.front, drawings.cameras.side
    assert drawings.front.shape == (200, 300, 3) and drawings.side.shape == (240, 160, 3)
    assert front.origin[1] == side.origin[1]
    assert drawings.pixels_per_unit["front"] == drawings.pixels_per_unit["side"]
    assert drawings.origin == {"front": front.origin, "side": side.origin}
    for camera, width in ((front, 300), (side, 160)):
        pixels = camera.project(mesh.vertices)
        assert pixels[:, 0].min() >= 0.1 * width - 1e-6 and pixels[:, 0].max() <= 0.9 * width + 1e-6
        assert pixels[:, 1].min() >= 0.1 * 200 - 1e-6 and pixels[:, 1].max() <= 0.9 * 200 + 1e-6
    # the widest view (front: 2 units across 240 free pixels) sets the scale
    assert np.isclose(front.pixels_per_unit, 120.0)
    # a point is on the same row in both views
    point = mesh.vertices[:1]
    assert np.isclose(front.project(point)[0, 1], side.project(point)[0, 1])


def test_side_view_orientation_and_flip():
    nose = trimesh.creation.icosphere(subdivisions=2, radius=0.1)
    nose.apply_translation([0.0, 0.5, 0.5])  # in front (+Z) of the body
    body = trimesh.creation.box(extents=[0.4, 1.0, 0.4])
    body.apply_translation([0.0, 0.5, 0.0])
    mesh = trimesh.util.concatenate([body, nose])
    for flip, nose_left in ((False, True), (True, False)):
        drawings = draw_views(mesh, size=SIZE, flip=flip)
        assert drawings.cameras.side.flip is flip
        cols = np.flatnonzero(drawings.silhouettes["side"].any(axis=0))
        centre_col = drawings.cameras.side.origin[0]
        nose_col = cols.min() if nose_left else cols.max()
        assert abs(nose_col + 0.5 - centre_col) > 0.55 * drawings.pixels_per_unit["side"]


def test_document_dict_follows_the_spec(tmp_path):
    sphere = trimesh.creation.icosphere(subdivisions=3, radius=0.4)
    drawings = draw_views(sphere, size=SIZE)
    document = drawings.document_dict()
    assert document["format"] == "ortho-widgets" and document["version"] == 1 and document["parts"] == []
    for name in ("front", "side"):
        view = document["views"][name]
        assert view["origin"] == list(drawings.cameras[name].origin)
        assert view["pixels_per_unit"] == drawings.cameras[name].pixels_per_unit
        prefix = "data:image/png;base64,"
        assert view["image"].startswith(prefix)
        png = np.frombuffer(base64.b64decode(view["image"][len(prefix) :]), np.uint8)
        decoded = cv2.cvtColor(cv2.imdecode(png, cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
        assert np.array_equal(decoded, drawings.image(name))
        camera = Camera.from_spec(name, type("Spec", (), {k: v for k, v in view.items() if k != "image"}))
        assert camera == drawings.cameras[name]
    assert document["views"]["side"]["flip"] is False and "flip" not in document["views"]["front"]
    saved = drawings.save_images(tmp_path)
    assert saved["views"]["front"]["image"] == "front.png"
    on_disk = cv2.cvtColor(cv2.imread(str(tmp_path / "side.png")), cv2.COLOR_BGR2RGB)
    assert np.array_equal(on_disk, drawings.side)


def test_to_document_loads_through_the_document_module(tmp_path):
    document_module = pytest.importorskip("ortho_widgets.document")
    drawings = draw_views(trimesh.creation.icosphere(subdivisions=3, radius=0.4), size=SIZE, flip=True)
    paths = {name: view["image"] for name, view in drawings.save_images(tmp_path)["views"].items()}
    for document in (drawings.to_document(), drawings.to_document(image_paths=paths, base_dir=tmp_path)):
        assert isinstance(document, document_module.Document)
        assert document.cameras == drawings.cameras
        assert document.parts == []
        for name in ("front", "side"):
            assert np.array_equal(document.views[name].pixels, drawings.image(name))


def test_draw_views_rejects_bad_arguments():
    sphere = trimesh.creation.icosphere(subdivisions=1)
    with pytest.raises(ValueError, match="style"):
        draw_views(sphere, style="charcoal")
    with pytest.raises(ValueError, match="line_width"):
        draw_views(sphere, line_width=0)
    with pytest.raises(ValueError, match="size of front"):
        draw_views(sphere, size=(10.5, 20))
    with pytest.raises(ValueError, match="missing"):
        draw_views(sphere, size={"front": (10, 10)})
    broken = sphere.copy()
    broken.vertices[0] = np.nan
    with pytest.raises(ValueError, match="the faces use vertices that hold NaN or infinite values"):
        draw_views(broken)
    with pytest.raises(ValueError, match=r"mesh.faces index vertices 0..2, got 0..9"):
        draw_views(trimesh.Trimesh(np.eye(3), [[0, 1, 9]], process=False))
    with pytest.raises(TypeError, match=r"trimesh.load\(path, force='mesh'\)\), got Scene"):
        draw_views(trimesh.Scene(sphere))


def test_a_pair_from_a_20k_triangle_mesh_draws_the_whole_sphere():
    # its speed is measured by benchmarks/core.py (docs/benchmarks.md), not here
    mesh = normalize_mesh(trimesh.creation.icosphere(subdivisions=5, radius=0.5))  # 20480 triangles
    drawings = draw_views(mesh, size=(512, 512), style="pencil")
    for view in ("front", "side"):
        silhouette = drawings.silhouettes[view]
        height = np.ptp(np.flatnonzero(silhouette.any(axis=1))) + 1
        width = np.ptp(np.flatnonzero(silhouette.any(axis=0))) + 1
        assert abs(height - width) <= 2 and height > 300  # a disc filling the drawing, margin aside


# -- normalize_mesh ---------------------------------------------------------------------------------
@pytest.mark.parametrize("front_axis", ["Z", "-Z", "X", "-X"])
def test_normalize_mesh_turns_the_character_to_face_the_front_camera(front_axis):
    sign = -1.0 if front_axis.startswith("-") else 1.0
    axis = {"X": 0, "Z": 2}[front_axis[-1]]
    nose = trimesh.creation.icosphere(subdivisions=2, radius=0.5)
    offset = np.array([0.0, 3.0, 0.0])
    offset[axis] = 2.0 * sign
    nose.apply_translation(offset)
    body = trimesh.creation.box(extents=[2.0, 6.0, 2.0])
    body.apply_translation([5.0, 4.0, -7.0])
    nose.apply_translation([5.0, 4.0, -7.0])
    character = trimesh.util.concatenate([body, nose])
    before = character.vertices.copy()
    result = normalize_mesh(character, front_axis=front_axis, height=1.5)
    low, high = result.bounds
    assert np.isclose(low[1], 0.0) and np.isclose(high[1], 1.5)
    assert np.allclose((low + high)[[0, 2]], 0.0)
    tip = result.vertices[np.argmax(result.vertices[:, 2])]
    assert np.isclose(tip[0], 0.0, atol=1e-9)  # the nose is the front-most point, on the centre line
    scale = 1.5 / 6.5  # the nose's top is half a unit above the body's
    assert np.isclose(high[2], (2.5 - (2.5 - 1.0) / 2) * scale)  # depth from -1 to 2.5 about the body centre
    assert np.isclose(high[0] - low[0], 2.0 * scale)
    assert np.array_equal(character.vertices, before)  # the input is not modified


def test_normalize_mesh_drops_unreferenced_vertices_and_checks_arguments():
    box = trimesh.creation.box()
    mesh = trimesh.Trimesh(np.vstack((box.vertices, [[0.0, 100.0, 0.0]])), box.faces, process=False)
    assert np.isclose(normalize_mesh(mesh).bounds[1, 1], 1.0)
    with pytest.raises(ValueError, match="front_axis"):
        normalize_mesh(box, front_axis="Y")
    with pytest.raises(ValueError, match="height"):
        normalize_mesh(box, height=-1)
    with pytest.raises(TypeError, match="force='mesh'"):
        normalize_mesh(trimesh.Scene(box))
