"""Metrics against shapes with known answers: lens volumes, concentric spheres, shifted silhouettes."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from ortho_widgets.geometry.cameras import Camera, StereoPair
from ortho_widgets.geometry.raster import silhouette_mask
from ortho_widgets.metrics import chamfer_distance, inside_grid, silhouette_iou, volume_iou, volume_losses

METHODS = ["boolean", "voxel"]


def sphere(radius=1.0, centre=(0.0, 0.0, 0.0), subdivisions=4):
    mesh = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    mesh.apply_translation(centre)
    return mesh


def lens_iou(radius, distance):
    """Exact IoU of two balls of one radius whose centres are ``distance`` apart."""
    lens = np.pi * (4 * radius + distance) * (2 * radius - distance) ** 2 / 12
    ball = 4 / 3 * np.pi * radius**3
    return lens / (2 * ball - lens)


@pytest.fixture(params=METHODS)
def method(request):
    if request.param == "boolean" and "manifold" not in trimesh.boolean.engines_available:
        pytest.skip("manifold3d is not installed")
    return request.param


@pytest.mark.parametrize("distance", [0.3, 0.8, 1.5])
def test_volume_iou_of_shifted_spheres_is_the_lens(method, distance):
    a = sphere()
    b = sphere(centre=(distance * 0.6, distance * 0.8, 0.0))
    assert volume_iou(a, b, method=method) == pytest.approx(lens_iou(1.0, distance), rel=0.02)


def test_volume_iou_of_identical_meshes_is_one(method):
    a = sphere(subdivisions=3)
    assert volume_iou(a, a.copy(), method=method) == pytest.approx(1.0, abs=1e-6)


def test_volume_iou_of_disjoint_meshes_is_zero(method):
    assert volume_iou(sphere(), sphere(centre=(3.0, 0.0, 0.0)), method=method) == 0.0


def test_volume_iou_counts_overlapping_parts_once(method):
    a, b = sphere(), sphere(centre=(0.8, 0.0, 0.0))
    ball, lens = 4 / 3 * np.pi, lens_iou(1.0, 0.8)
    union = 2 * ball / (1 + lens)  # from lens = L / (2 ball - L)
    assert volume_iou([a, b], a, method=method) == pytest.approx(ball / union, rel=0.02)
    # the same parts as one mesh with two overlapping components
    merged = trimesh.util.concatenate([a, b])
    assert volume_iou(merged, [a, b], method=method) == pytest.approx(1.0, abs=1e-6)


def test_volume_iou_of_nested_boxes():
    outer = trimesh.creation.box(extents=[2.0, 2.0, 2.0])
    inner = trimesh.creation.box(extents=[1.0, 2.0, 2.0])
    for method in ("auto", "voxel"):
        assert volume_iou(outer, inner, method=method) == pytest.approx(0.5, rel=0.01)


def test_volume_iou_voxel_resolution_and_pitch():
    a, b = sphere(), sphere(centre=(0.8, 0.0, 0.0))
    expected = lens_iou(1.0, 0.8)
    coarse = volume_iou(a, b, method="voxel", resolution=24)
    assert coarse == pytest.approx(expected, rel=0.05)
    assert volume_iou(a, b, method="voxel", pitch=0.02) == pytest.approx(expected, rel=0.01)
    with pytest.raises(ValueError, match="pitch"):
        volume_iou(a, b, method="voxel", pitch=-1.0)


def test_inside_grid_handles_inverted_meshes():
    box = trimesh.creation.box(extents=[1.0, 1.0, 1.0])
    inverted = box.copy()
    inverted.invert()
    counts = (10, 10, 10)
    assert inside_grid(box, (-1.0, -1.0, -1.0), 0.2, counts).sum() == 125
    assert np.array_equal(
        inside_grid(inverted, (-1.0, -1.0, -1.0), 0.2, counts),
        inside_grid(box, (-1.0, -1.0, -1.0), 0.2, counts),
    )


def test_open_meshes_fall_back_to_voxels():
    closed = sphere(subdivisions=3)
    holed = closed.copy()
    holed.update_faces(np.arange(len(holed.faces)) != 0)  # one face missing: no longer a volume
    assert not holed.is_volume
    assert volume_iou(holed, closed) == pytest.approx(1.0, abs=0.01)
    with pytest.raises(ValueError, match="closed volumes"):
        volume_iou(holed, closed, method="boolean")
    with pytest.raises(ValueError, match="method"):
        volume_iou(closed, closed, method="exact")


def test_a_shape_that_encloses_nothing_is_an_error_not_a_number():
    # rays along +Z leave an open-ended box, and a flat patch, with no cell inside: no IoU to give
    box = trimesh.creation.box((1.0, 1.0, 1.0))
    open_ends = box.copy()
    open_ends.update_faces(np.abs(open_ends.face_normals[:, 2]) < 0.5)
    patch = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    for shape in (open_ends, patch):
        with pytest.raises(ValueError, match="mesh_a encloses no cell of the voxel grid: it is open or flat"):
            volume_iou(shape, box)


def test_meshes_with_nan_vertices_are_named():
    bad = sphere(subdivisions=2)
    bad.vertices[3] = np.nan
    for call in (lambda: volume_iou(sphere(), bad), lambda: chamfer_distance(sphere(), bad)):
        with pytest.raises(ValueError, match="mesh_b: its vertices hold NaN or infinite values"):
            call()


def test_chamfer_of_identical_meshes_is_zero():
    mesh = sphere()
    assert chamfer_distance(mesh, mesh.copy()) == pytest.approx(0.0, abs=1e-12)
    # another triangulation of the same surface: only the sampling gap (~ half the sample spacing) is left
    spacing = np.sqrt(4 * np.pi / 5000) / (2 * np.sqrt(3))
    assert chamfer_distance(sphere(subdivisions=5), mesh, samples=5000, seed=1) < 0.5 * spacing


@pytest.mark.parametrize("scale", [1.2, 0.8])
def test_chamfer_of_a_scaled_sphere(scale):
    a = sphere(radius=1.0, subdivisions=5)
    b = sphere(radius=scale, subdivisions=5)
    # every point of one sphere is |scale - 1| from the other; normalised by b's box diagonal
    expected = abs(scale - 1.0) / (2 * np.sqrt(3) * scale)
    assert chamfer_distance(a, b) == pytest.approx(expected, rel=0.02)


def test_chamfer_is_symmetric_up_to_normalisation():
    a, b = sphere(), trimesh.creation.box(extents=[1.5, 1.5, 1.5])
    ab, ba = chamfer_distance(a, b), chamfer_distance(b, a)
    diagonal_a, diagonal_b = np.linalg.norm(a.extents), np.linalg.norm(b.extents)
    assert ab * diagonal_b == pytest.approx(ba * diagonal_a, rel=0.05)


def test_silhouette_iou_of_a_shifted_disc():
    camera = Camera("front", (64.0, 64.0), 40.0)
    ball = sphere()
    target = silhouette_mask(ball.vertices, ball.faces, camera, (128, 128))
    assert silhouette_iou(ball, camera, target) == 1.0
    shifted = sphere(centre=(0.5, 0.0, 0.0))
    # two unit discs half a radius apart
    d = 0.5
    lens = 2 * np.arccos(d / 2) - d / 2 * np.sqrt(4 - d**2)
    assert silhouette_iou(shifted, camera, target) == pytest.approx(lens / (2 * np.pi - lens), rel=0.02)
    assert silhouette_iou([ball, shifted], camera, target) == pytest.approx(np.pi / (2 * np.pi - lens), rel=0.02)
    with pytest.raises(ValueError, match="target_mask"):
        silhouette_iou(ball, camera, target[0])
    with pytest.raises(ValueError, match=r"target_mask must have shape \(H, W\) with H, W >= 1"):
        silhouette_iou(ball, camera, np.zeros((0, 0), bool))
    drawing = np.where(target, 0, 255).astype(np.uint8)  # the drawing passed instead of its silhouette
    with pytest.raises(ValueError, match="a drawing is not a silhouette"):
        silhouette_iou(ball, camera, drawing)
    assert silhouette_iou(ball, camera, target.astype(np.uint8)) == 1.0  # 0 and 1 are a mask
    with pytest.raises(
        TypeError, match=r"camera must be one view's Camera \(e.g. cameras\['front'\]\), got StereoPair"
    ):
        silhouette_iou(ball, StereoPair(camera, Camera("side", (64.0, 64.0), 40.0)), target)


#: two 128-pixel views of 40 px per unit, the ground on row 100
TWO_VIEWS = StereoPair(Camera("front", (64.0, 100.0), 40.0), Camera("side", (64.0, 100.0), 40.0))


def _losses(made, reference):
    """:func:`volume_losses` in :data:`TWO_VIEWS`, with the five shares checked to add up."""
    losses = volume_losses(made, reference, TWO_VIEWS, {"front": (128, 128), "side": (128, 128)})
    shares = (losses.extra_inside, losses.extra_outside, losses.missed_sections, losses.missed_junctions)
    assert sum(shares) + losses.missed_outside == pytest.approx(1.0 - losses.iou, abs=1e-12)
    return losses


def _only(losses, name: str) -> float:
    """The share ``name`` of ``losses``, after checking that the other four are (nearly) empty."""
    names = ("extra_inside", "extra_outside", "missed_sections", "missed_junctions", "missed_outside")
    assert sum(getattr(losses, other) for other in names if other != name) < 0.002
    return getattr(losses, name)


def test_volume_losses_put_each_shortfall_where_it_lies():
    # a unit box (40 px across) on the ground, the cylinder along Y inscribed in it, a box twice as wide in X, and
    # the box's two halves in X, each filling one half in Z
    def placed(mesh, offset=(0.0, 0.0, 0.0)):
        mesh.apply_translation(np.add([0.0, 0.5, 0.0], offset))
        return mesh

    box = placed(trimesh.creation.box(extents=[1.0, 1.0, 1.0]))
    cylinder = trimesh.creation.cylinder(radius=0.5, height=1.0, sections=128)
    cylinder.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    cylinder = placed(cylinder)
    wide = placed(trimesh.creation.box(extents=[2.0, 1.0, 1.0]))
    halves = [
        placed(trimesh.creation.box(extents=[0.5, 1.0, 0.5]), (-0.25, 0.0, -0.25)),
        placed(trimesh.creation.box(extents=[0.5, 1.0, 0.5]), (0.25, 0.0, 0.25)),
    ]
    assert _losses(box, box).iou == 1.0
    # the same silhouettes: a cylinder misses the box's corners inside its own hull, a box adds them inside the
    # cylinder's (1 - pi / 4 of the box)
    assert _only(_losses(cylinder, box), "missed_sections") == pytest.approx(1 - np.pi / 4, abs=0.01)
    assert _only(_losses(box, cylinder), "extra_inside") == pytest.approx(1 - np.pi / 4, abs=0.01)
    # twice as wide: half of it outside the reference's silhouette; half as wide: half the reference outside its own
    assert _only(_losses(wide, box), "extra_outside") == pytest.approx(0.5, abs=0.01)
    assert _only(_losses(box, wide), "missed_outside") == pytest.approx(0.5, abs=0.01)
    # two parts whose silhouettes together cover the box's, but whose own hulls each cover only a quarter of it
    assert _only(_losses(halves, box), "missed_junctions") == pytest.approx(0.5, abs=0.01)
    with pytest.raises(ValueError, match="shapes must give"):
        volume_losses(box, box, TWO_VIEWS, {"front": (128, 128)})


def test_volume_losses_need_both_views_cameras():
    with pytest.raises(TypeError, match=r"cameras must give both views' Camera.*got Camera"):
        volume_losses(sphere(), sphere(), TWO_VIEWS.front, {"front": (128, 128), "side": (128, 128)})


def test_volume_losses_name_the_part_that_holds_the_extra_volume():
    box = trimesh.creation.box(extents=[1.0, 1.0, 1.0])
    wide = trimesh.creation.box(extents=[2.0, 1.0, 1.0])
    small = trimesh.creation.box(extents=[0.5, 0.5, 0.5])
    for mesh in (box, wide, small):
        mesh.apply_translation([0.0, 0.5, 0.0])
    # the box is the reference; the wide part alone adds its two wings (half of the union)
    by_part = _losses([small, wide], box).extra_by_part
    assert by_part[0] == 0.0
    assert by_part[1] == pytest.approx(0.5, abs=0.01)
    # two parts that both fill the wings: neither alone is to blame
    assert _losses([wide, wide.copy()], box).extra_by_part == (0.0, 0.0)
