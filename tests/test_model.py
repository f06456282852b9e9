"""The reactive model: every action, undo/redo exactness, the error path, notifications and mesh identity."""

from __future__ import annotations

import ast
import copy
import inspect
import json
import os
from pathlib import Path
from unittest import mock

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from traitlets import TraitError

from ortho_widgets.base_mesh.boundaries import EdgeField
from ortho_widgets.document import Document, Part
from ortho_widgets.model import STROKE_KINDS, TOOLS, Model, edits
from ortho_widgets.model import model as model_module
from ortho_widgets.synth import draw_views

SIZE = 128
PIXELS_PER_UNIT = 50.0
#: a small character: name -> (skeleton start, end, radius), world units
PARTS = {
    "torso": ([0.0, 0.85, 0.0], [0.0, 1.5, 0.0], 0.2),
    "head": ([0.0, 1.75, 0.0], [0.0, 2.05, 0.0], 0.15),
    "arm_r": ([-0.3, 1.42, 0.0], [-0.58, 0.95, 0.0], 0.06),
}
#: low resolution; the model's mechanics do not need the refinement, the tests of re-run sets do
FAST = {"samples": 8, "ring": 8, "refine": False}
REFINED = {"samples": 8, "ring": 8}


def _drawings(radius_scale: float = 1.0):
    meshes = [trimesh.creation.cylinder(r * radius_scale, segment=[a, b], sections=32) for a, b, r in PARTS.values()]
    return draw_views(trimesh.util.concatenate(meshes), size=(SIZE, SIZE), pixels_per_unit=PIXELS_PER_UNIT)


@pytest.fixture(scope="module")
def drawings():
    return _drawings()


@pytest.fixture(scope="module")
def fatter():
    """The same character drawn with thicker parts on the same cameras (a replacement drawing)."""
    return _drawings(1.3)


def character(drawings) -> Document:
    doc = Document.from_images(
        drawings.front, drawings.side, origin=drawings.origin, pixels_per_unit=drawings.pixels_per_unit
    )
    for name, (start, end, _) in PARTS.items():
        ends = np.array([start, end])
        skeleton = np.array([ends[0], ends.mean(axis=0), ends[1]])
        doc.parts.append(Part(name, {view: drawings.cameras[view].project(skeleton) for view in ("front", "side")}))
    return doc


@pytest.fixture
def doc(drawings):
    return character(drawings)


@pytest.fixture
def model(doc):
    return Model(doc, **FAST)


class Counter:
    """Counts trait notifications by name."""

    def __init__(self, model, names):
        self.counts = dict.fromkeys(names, 0)
        model.observe(self, names=list(names))

    def __call__(self, change):
        self.counts[change.name] += 1


# -- construction and reading ------------------------------------------------------------------------
def test_model_builds_every_part_and_owns_its_document(doc):
    model = Model(doc, **FAST)
    assert list(model.parts) == ["torso", "head", "arm_r"]
    assert all(mesh.is_volume for mesh in model.parts.values())
    assert len(model.mesh.vertices) == sum(len(m.vertices) for m in model.parts.values())
    assert (model.error, model.revision, model.can_undo, model.can_redo) == ("", 0, False, False)
    assert model.document == doc and model.document is not doc
    doc.parts[0].alignment["front"][0, 0] += 5.0  # the caller's document is theirs
    assert model.document != doc
    with pytest.raises(ValueError, match="read-only"):
        model.document.parts[0].alignment["front"][0, 0] = 1.0
    assert "torso" in repr(model)


def test_model_refuses_an_invalid_document(doc):
    doc.parts[1].name = "torso"
    with pytest.raises(ValueError, match="used twice"):
        Model(doc)
    with pytest.raises(TypeError, match="Document"):
        Model({"parts": []})


@pytest.mark.parametrize(
    "option, message",
    [
        ({"samples": "x"}, "samples must be an integer, got 'x'"),  # was int()'s "invalid literal"
        ({"ring": 7.5}, "ring must be an integer, got 7.5"),  # was taken as 7
        ({"refine": "no"}, "refine must be True or False, got 'no'"),  # was taken as True
        ({"follow_overlaps": None}, "follow_overlaps must be True or False, got None"),
        ({"refine": False, "follow_overlaps": "no"}, "follow_overlaps must be True or False, got 'no'"),
    ],
)
def test_model_options_are_checked_and_named(option, message):
    with pytest.raises(TypeError, match=message):
        Model.sample(**option)


def test_every_trait_has_a_doc_comment():
    source = inspect.getsource(model_module.Model).splitlines()
    traits = set(Model.class_own_traits())
    assert {
        "document",
        "parts",
        "mesh",
        "selection",
        "tool",
        "lock",
        "warnings",
        "error",
        "last_update_ms",
        "revision",
    } <= traits
    for name in traits:
        line = next(i for i, text in enumerate(source) if text.strip().startswith(f"{name} = "))
        assert source[line - 1].strip().startswith("#:"), name


def test_model_imports_no_ipywidgets():
    tree = ast.parse(Path(model_module.__file__).read_text())
    imported = {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    imported |= {alias.name for node in ast.walk(tree) if isinstance(node, ast.Import) for alias in node.names}
    assert not any(name and name.startswith(("ipywidgets", "ipycanvas", "pythreejs")) for name in imported)


def test_from_images_load_save_and_sample(drawings, doc, tmp_path):
    empty = Model.from_images(
        drawings.front,
        drawings.side,
        origin=drawings.origin,
        pixels_per_unit=drawings.pixels_per_unit,
        flip=True,
        **FAST,
    )
    assert empty.parts == {} and len(empty.mesh.faces) == 0 and empty.document.views["side"].flip
    with pytest.raises(ValueError, match='views.side.flip: expected true or false, got "no"'):
        Model.from_images(drawings.front, drawings.side, flip="no", **FAST)
    model = Model(doc, **FAST)
    model.add_stroke("torso", "edge", "front", [[60.0, 70.0], [62.0, 90.0]], width=3.0)
    path = tmp_path / "character.json"
    model.save(path)
    loaded = Model.load(path, **FAST)
    assert loaded.document == model.document
    data = pytest.importorskip("ortho_widgets.data")
    if not hasattr(data, "sample_document"):
        pytest.skip("ortho_widgets.data.sample_document is not there yet")
    sample = Model.sample(**FAST)
    assert sample.parts and not sample.error


# -- parts ----------------------------------------------------------------------------------------
def test_add_part_from_one_view_generates_the_other_on_the_same_rows(model, doc):
    front = doc.part("torso").alignment["front"]
    assert model.add_part("body", front=front) == "body"
    part = model.document.part("body")
    np.testing.assert_allclose(part.alignment["side"][:, 1], front[:, 1])
    # the side drawing's torso is centred on the origin column: the guess lands inside it
    side = doc.part("torso").alignment["side"]
    np.testing.assert_allclose(part.alignment["side"][:, 0], side[:, 0], atol=2.0)
    assert model.selection == "body" and "body" in model.parts
    assert model.add_part(None, side=side) == "part"
    np.testing.assert_allclose(model.document.part("part").alignment["front"][:, 1], side[:, 1])


def test_add_part_with_both_views_checks_their_correspondence(model, doc):
    front, side = doc.part("head").alignment["front"], doc.part("head").alignment["side"]
    assert model.add_part("hat", front=front, side=side) == "hat"
    assert model.document.part("hat").alignment["side"].tolist() == side.tolist()
    revision = model.revision
    assert model.add_part("bad", front=front, side=side + [0.0, 4.0]) is None
    assert "epipolar" in model.error and "bad" not in model.document.part_names
    assert model.add_part("bad", front=front, side=side[:2]) is None and "correspond" in model.error
    assert model.add_part("head", front=front) is None and "already called 'head'" in model.error
    assert model.add_part("bad") is None and "give the key points" in model.error
    assert model.add_part("bad", front=[["60", "40"], ["60", "20"]]) is None
    assert model.error.startswith("add part 'bad': front: expected (n, 2) pixel points [[x, y], ...] of numbers")
    assert model.revision == revision


def test_guess_columns_takes_the_centre_between_the_lines_around_the_origin_column():
    mask = np.zeros((20, 100), bool)
    mask[:10, 40] = mask[:10, 60] = True  # rows 0..9: a part between x = 40 and 60
    mask[12, 10] = mask[12, 30] = True  # row 12: ink to the left of the origin column only
    field = EdgeField.from_mask(mask)
    columns = edits.guess_columns(field, 50.0, [5.0, 12.0, 15.0, -3.0])
    np.testing.assert_allclose(columns, [50.5, 20.5, 50.0, 50.0], atol=0.6)
    assert edits.guess_columns(field, 45.0, [5.0])[0] == pytest.approx(50.5, abs=0.6)


def test_set_alignment_moves_the_other_views_rows_or_regenerates_it(model, doc):
    front = doc.part("torso").alignment["front"] + [0.0, -2.0]
    side_columns = doc.part("torso").alignment["side"][:, 0]
    assert model.set_alignment("torso", "front", front)
    side = model.document.part("torso").alignment["side"]
    np.testing.assert_allclose(side, np.column_stack((side_columns, front[:, 1])))
    longer = np.array([front[0], front[1], (front[1] + front[2]) / 2, front[2]])
    assert model.set_alignment("torso", "front", longer)
    assert model.document.part("torso").alignment["side"].shape == (4, 2)
    assert not model.set_alignment("torso", "front", front[:1]) and "at least 2" in model.error
    with pytest.raises(ValueError, match="view"):
        model.set_alignment("torso", "top", front)


def test_move_point_with_the_lock_keeps_the_row(model, doc):
    before = model.document.part("torso")
    x, y = before.alignment["side"][1]
    assert model.move_point("torso", "side", 1, (x + 3.0, y + 7.0), lock=True)
    after = model.document.part("torso")
    assert after.alignment["side"][1].tolist() == [x + 3.0, y]
    assert after.alignment["front"].tolist() == before.alignment["front"].tolist()


def test_move_point_without_the_lock_moves_the_other_views_row(model):
    before = model.document.part("torso")
    x, y = before.alignment["front"][-1]
    assert model.move_point("torso", "front", -1, (x + 1.0, y - 4.0), lock=False)
    after = model.document.part("torso")
    assert after.alignment["front"][-1].tolist() == [x + 1.0, y - 4.0]
    assert after.alignment["side"][-1].tolist() == [before.alignment["side"][-1, 0], y - 4.0]
    assert model.document.validate() == []
    with pytest.raises(IndexError):
        model.move_point("torso", "front", 3, (x, y))
    with pytest.raises(KeyError, match="no part named"):
        model.move_point("tail", "front", 0, (x, y))


def test_remove_and_rename_parts(model):
    stroke = model.add_stroke("arm_r", "addition", "front", [[40.0, 70.0], [33.0, 85.0]])
    model.select("arm_r")
    assert model.rename_part("arm_r", "arm_right") == "arm_right"
    assert model.selection == "arm_right" and model.stroke(stroke).part == "arm_right"
    assert list(model.parts) == ["torso", "head", "arm_right"]
    assert model.rename_part("head", "torso") is None and "already called" in model.error
    assert model.rename_part("head", "") is None and "non-empty" in model.error
    assert model.remove_part("arm_right")
    assert list(model.parts) == ["torso", "head"] and model.selection is None
    with pytest.raises(KeyError):
        model.stroke(stroke)


def test_mirror_part_reflects_the_front_view_across_the_symmetry_plane(model):
    assert model.mirror_part("arm_r") == "arm_l"
    ox = model.document.views["front"].origin[0]
    arm, mirror = model.document.part("arm_r"), model.document.part("arm_l")
    np.testing.assert_allclose(mirror.alignment["front"][:, 0], 2 * ox - arm.alignment["front"][:, 0])
    np.testing.assert_allclose(mirror.alignment["front"][:, 1], arm.alignment["front"][:, 1])
    assert mirror.alignment["side"].tolist() == arm.alignment["side"].tolist()
    assert model.selection == "arm_l"
    # world X flips sign; Y and Z stay
    mine, theirs = model.geometry["arm_r"].positions, model.geometry["arm_l"].positions
    np.testing.assert_allclose(theirs * [-1, 1, 1], mine, atol=1e-9)
    assert model.mirror_part("torso") == "torso_mirror"
    assert model.mirror_part("arm_r") == "arm_l_2"


@pytest.mark.parametrize(
    ("name", "expected"),
    [
        ("arm_r", "arm_l"),
        ("Leg.L", "Leg.R"),
        ("left_arm", "right_arm"),
        ("RIGHT-ear", "LEFT-ear"),
        ("torso", "torso_mirror"),
        ("arm_l", "arm_r_2"),
    ],
)
def test_mirror_names(name, expected):
    assert edits.mirror_name(name, {"arm_r", "torso"}) == expected


# -- strokes --------------------------------------------------------------------------------------
def test_add_stroke_of_every_kind_returns_stable_ids(model):
    points = [[60.0, 60.0], [58.0, 70.0], [60.0, 80.0]]
    ids = [model.add_stroke("torso", kind, "front", points) for kind in STROKE_KINDS]
    assert len(set(ids)) == 4 and all(ids)
    part = model.document.part("torso")
    assert (len(part.additions), len(part.erosions), [m.kind for m in part.marks]) == (1, 1, ["edge", "background"])
    refs = model.strokes("torso")
    assert [ref.id for ref in refs] == ids and [ref.kind for ref in refs] == list(STROKE_KINDS)
    assert refs[2].width == 6.0 and refs[0].width is None
    assert model.remove_stroke(ids[1])
    assert [ref.id for ref in model.strokes()] == [ids[0], ids[2], ids[3]]  # the others keep their ids
    model.undo()
    assert [ref.id for ref in model.strokes()] == ids
    model.redo()
    assert [ref.id for ref in model.strokes()] == [ids[0], ids[2], ids[3]]
    with pytest.raises(ValueError, match="kind"):
        model.add_stroke("torso", "alignment", "front", points)
    with pytest.raises(KeyError, match="no stroke"):
        model.remove_stroke("addition-999")
    assert "addition" in ids[0] and not any("id" in s.extra for s in model.document.part("torso").additions)


def test_move_stroke_point_keeps_the_id(model):
    stroke = model.add_stroke("torso", "addition", "front", [[60.0, 60.0], [60.0, 80.0]])
    assert model.move_stroke_point(stroke, 1, (62.0, 81.0))
    assert model.stroke(stroke).points.tolist() == [[60.0, 60.0], [62.0, 81.0]]
    assert not model.move_stroke_point(stroke, 0, (-5.0, 81.0)) and "outside the front image" in model.error


def test_relocate_keeps_rows_and_the_offset_from_the_skeleton(model):
    part = model.document.part("torso")
    front_x, side_x = part.alignment["front"][1, 0], part.alignment["side"][1, 0]
    rows = part.alignment["front"][:, 1]
    stroke = model.add_stroke("torso", "addition", "front", np.column_stack((np.full(3, front_x - 9.0), rows)))
    model.select(stroke=stroke)
    assert model.relocate(stroke)
    ref = model.stroke(stroke)
    assert ref.view == "side" and model.selected_stroke == stroke and model.selection == "torso"
    np.testing.assert_allclose(ref.points, np.column_stack((np.full(3, side_x - 9.0), rows)), atol=1e-6)
    assert model.relocate(stroke)
    np.testing.assert_allclose(model.stroke(stroke).points[:, 0], front_x - 9.0, atol=1e-6)


def test_relocate_there_and_back_restores_the_stroke_exactly(model):
    # the arm runs diagonally in front and straight down in side: the mapping alone comes back 0.7 px off
    points = np.array([[64.0, 66.0], [50.0, 90.0]])
    part, cameras = model.document.part("arm_r"), model.document.cameras
    drift = edits.relocate_points(edits.relocate_points(points, "front", part, cameras), "side", part, cameras)
    assert np.abs(drift - points).max() > 0.5
    stroke = model.add_stroke("arm_r", "addition", "front", points)
    added = model.document
    assert model.relocate(stroke) and model.stroke(stroke).view == "side"
    assert model.relocate(stroke) and model.document == added
    assert model.relocate(stroke) and model.relocate(stroke)  # again and again: the same two places
    assert model.document == added
    assert model.relocate(stroke)
    moved = model.stroke(stroke).points
    assert model.move_stroke_point(stroke, 0, (moved[0, 0] + 1.0, moved[0, 1]))  # edited there: mapped afresh
    assert model.relocate(stroke) and model.stroke(stroke).view == "front"
    assert not np.array_equal(model.stroke(stroke).points, points)


def test_renaming_a_part_to_its_own_name_does_nothing(model):
    before, revision = model.document, model.revision
    assert model.rename_part("head", "head") == "head"
    assert model.document is before and model.revision == revision and model.error == ""


# -- views ----------------------------------------------------------------------------------------
def test_set_images_rebuilds_every_part_and_undoes_exactly(model, fatter):
    before, meshes, radius = model.document, dict(model.parts), model.geometry["torso"].radii.mean()
    assert model.set_images(front=fatter.front, side=fatter.side)
    assert all(model.parts[name] is not meshes[name] for name in meshes)
    assert model.document.views["front"] != before.views["front"]
    assert model.geometry["torso"].radii.mean() > 1.1 * radius
    model.undo()
    assert model.document == before
    assert not model.set_images(side=Path("/nonexistent/side.png")) and "side" in model.error
    with pytest.raises(ValueError, match="give"):
        model.set_images()


def test_set_images_from_a_file_keeps_a_relative_reference(model, fatter, tmp_path):
    cv2 = pytest.importorskip("cv2")
    cv2.imwrite(str(tmp_path / "side.png"), np.ascontiguousarray(fatter.side[:, :, ::-1]))
    assert model.set_images(side=tmp_path / "side.png")
    model.save(tmp_path / "doc.json")
    assert Document.load(tmp_path / "doc.json").views["side"].image == "side.png"
    assert Model.load(tmp_path / "doc.json", **FAST).document == model.document


def test_load_allow_outside_accepts_an_image_outside_the_folder(model, fatter, tmp_path):
    cv2 = pytest.importorskip("cv2")
    cv2.imwrite(str(tmp_path / "side.png"), np.ascontiguousarray(fatter.side[:, :, ::-1]))
    path = tmp_path / "sub" / "doc.json"
    path.parent.mkdir()
    model.save(path)
    data = json.loads(path.read_text())
    data["views"]["side"]["image"] = "../side.png"
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match="leaves the document's folder; pass allow_outside=True"):
        Model.load(path, **FAST)
    loaded = Model.load(path, allow_outside=True, **FAST).document
    assert loaded.parts == model.document.parts and np.array_equal(loaded.views["side"].pixels, fatter.side)


def test_points_outside_a_new_image_are_rejected(model, doc):
    before, blank = model.document, np.full((50, 50, 3), 255, np.uint8)
    assert not model.set_images(front=blank)
    assert model.error.startswith("set images: parts[0].alignment.front: point 0 (74.79, 94) ")
    assert model.error.endswith("lies outside the front image (50 x 50 pixels)")
    assert model.document is before and not model.can_undo
    small = Document.from_images(
        blank, doc.views["side"].pixels, origin=doc.views["front"].origin, pixels_per_unit=PIXELS_PER_UNIT
    )
    small.parts = copy.deepcopy(doc.parts)
    assert not model.set_document(small) and "outside the front image (50 x 50 pixels)" in model.error
    assert model.document is before
    with pytest.raises(ValueError, match=r"parts\[0\].alignment.front: point 0 .* lies outside the front image"):
        Model(small, **FAST)


def test_set_calibration_keeps_the_epipolar_constraint(model):
    view = model.document.views["front"]
    assert model.set_calibration(pixels_per_unit=view.pixels_per_unit * 1.1)
    assert model.document.views["side"].pixels_per_unit == pytest.approx(view.pixels_per_unit * 1.1)
    assert not model.set_calibration(pixels_per_unit={"front": 40.0, "side": 60.0})
    assert "epipolar" in model.error
    assert model.set_calibration(flip=True) and model.document.views["side"].flip
    assert not model.set_calibration(origin=(float("nan"), 3.0)) and "finite" in model.error
    model.undo()
    model.undo()
    assert model.document.views["front"] == view


def test_set_document_replaces_everything_undoably(model, doc):
    other = doc.copy()
    other.parts = other.parts[:1]
    assert model.set_document(other)
    assert list(model.parts) == ["torso"]
    model.undo()
    assert model.document == doc


# -- selection and tools --------------------------------------------------------------------------
def test_selection_and_tool_are_validated(model):
    model.select("head")
    assert model.selection == "head"
    with pytest.raises(TraitError, match="no part named"):
        model.selection = "tail"
    with pytest.raises(TraitError):
        model.selected_stroke = "addition-7"
    for tool in TOOLS:
        model.tool = tool
    with pytest.raises(TraitError):
        model.tool = "lasso"
    with pytest.raises(TraitError):
        model.document = None
    model.select(None)
    assert model.selection is None


# -- the error path -------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "points",
    [
        [[60.0, 60.0]],
        [[60.0, 60.0], [np.nan, 3.0]],
        [[60.0, 60.0], [500.0, 3.0]],
        "zigzag",
        [[1.0, 2.0, 3.0]],
        [["60", "60"], ["60", "70"]],
        [[True, 60.0], [False, 70.0]],
        np.array([[True, True], [False, True]]),
    ],
)
def test_a_bad_stroke_sets_error_and_keeps_everything(model, points):
    document, mesh, parts, revision = model.document, model.mesh, dict(model.parts), model.revision
    counter = Counter(model, ["mesh", "error", "document"])
    assert model.add_stroke("torso", "erosion", "front", points) is None
    assert model.error.startswith("add erosion stroke to 'torso': points:")
    assert model.document is document and model.mesh is mesh and model.parts == parts
    assert model.revision == revision and not model.can_undo
    assert counter.counts == {"mesh": 0, "error": 1, "document": 0}
    model.add_stroke("torso", "erosion", "front", [[60.0, 40.0], [64.0, 38.0]])
    assert model.error == ""


def test_a_failed_reconstruction_keeps_the_last_good_mesh(model):
    document, mesh = model.document, model.mesh
    with mock.patch.object(model_module, "reconstruct", side_effect=RuntimeError("boom")):
        assert not model.move_point("head", "front", 0, (70.0, 40.0))
    assert "reconstruction failed" in model.error and "boom" in model.error
    assert model.document is document and model.mesh is mesh and not model.can_undo
    assert model.move_point("head", "front", 0, (70.0, 40.0)) and model.error == ""


def test_a_failed_reconstruction_at_the_end_of_a_hold_restores_the_document(model):
    document, mesh = model.document, model.mesh
    with mock.patch.object(model_module, "reconstruct", side_effect=RuntimeError("boom")):
        with model.hold():
            model.move_point("head", "front", 0, (70.0, 40.0))
            assert model.document is not document
    assert model.document is document and model.mesh is mesh and "boom" in model.error


# -- notifications, bursts and identity -----------------------------------------------------------
def test_observe_fires_once_per_settled_change(model):
    counter = Counter(model, ["mesh", "parts", "revision"])
    x, y = model.document.part("head").alignment["front"][1]
    stroke = model.add_stroke("torso", "addition", "side", [[50.0, 60.0], [50.0, 80.0]])
    steps = [
        lambda: model.move_point("head", "front", 1, (x + 1, y)),
        lambda: model.move_point("head", "front", 1, (x + 1, y - 1), lock=False),
        lambda: model.relocate(stroke),
        lambda: model.remove_stroke(stroke),
        lambda: model.mirror_part("arm_r"),
        lambda: model.rename_part("arm_l", "left"),
        lambda: model.remove_part("left"),
        lambda: model.set_calibration(flip=True),
        model.undo,
        model.redo,
    ]
    for done, step in enumerate(steps, start=1):
        assert step()
        assert counter.counts == {"mesh": done + 1, "parts": done + 1, "revision": done + 1}, done


def test_hold_coalesces_a_drag_into_one_update_and_one_undo_step(model):
    before = model.document
    counter = Counter(model, ["mesh", "revision", "document"])
    x, y = before.part("head").alignment["front"][1]
    with model.hold():
        for dx in range(1, 11):
            assert model.move_point("head", "front", 1, (x + dx, y))
        with model.hold():  # nested holds settle with the outermost
            model.move_point("head", "front", 1, (x + 12, y))
        assert counter.counts["mesh"] == 0 and model.document.part("head").alignment["front"][1, 0] == x + 12
        with pytest.raises(RuntimeError, match="hold"):
            model.undo()
    assert counter.counts == {"mesh": 1, "revision": 1, "document": 11}
    assert model.history.undo_labels == ["move key point 1 of 'head'"]
    model.undo()
    assert model.document is before and not model.can_undo and model.can_redo


def test_a_rejection_inside_a_hold_outlives_it(model, doc):
    front = doc.part("head").alignment["front"]
    counter = Counter(model, ["error"])
    with model.hold():
        assert model.add_part("hat", front=front) == "hat"
        assert model.add_part("hat", front=front) is None
    assert model.error == "add part 'hat': name: a part is already called 'hat'"
    assert "hat" in model.parts and counter.counts["error"] == 1
    assert model.move_point("head", "front", 0, (70.0, 40.0)) and model.error == ""  # the next action clears it
    with model.hold():  # as does a later action inside the hold
        assert model.add_part("hat", front=front) is None
        assert model.rename_part("hat", "cap") == "cap"
    assert model.error == "" and "cap" in model.parts


def test_untouched_parts_keep_their_mesh_objects(doc):
    model = Model(doc, **FAST)
    meshes = dict(model.parts)
    x, y = model.document.part("head").alignment["front"][1]
    model.move_point("head", "front", 1, (x + 2.0, y))
    assert model.parts["head"] is not meshes["head"]
    assert model.parts["torso"] is meshes["torso"] and model.parts["arm_r"] is meshes["arm_r"]
    model.add_stroke("arm_r", "addition", "front", [[40.0, 70.0], [33.0, 85.0]])
    assert model.parts["torso"] is meshes["torso"] and model.parts["arm_r"] is not meshes["arm_r"]


def test_a_change_re_runs_the_parts_it_may_hide_and_stays_exact(doc):
    model = Model(doc, **REFINED)
    meshes = dict(model.parts)
    # the right arm (X < 0) lies behind the torso in the side view (that camera stands on +X): it hides nothing
    x, y = model.document.part("arm_r").alignment["front"][1]
    model.move_point("arm_r", "front", 1, (x - 1.0, y))
    assert model.rerun == ["arm_r"] and model.parts["torso"] is meshes["torso"]
    assert model.timings["total"] > 0.0 and model.timings["model"] >= 0.0
    # the torso lies in front of the arm there: a move of one pixel changes nothing the arm's refinement
    # reads of it (no probe of the arm changes sides of the torso's silhouette) ...
    moved_arm = model.parts["arm_r"]
    tx, ty = model.document.part("torso").alignment["front"][1]
    model.move_point("torso", "front", 1, (tx + 1.0, ty))
    assert model.rerun == ["torso"] and model.parts["arm_r"] is moved_arm
    # ... one of 8 pixels across the side view does: the arm's hidden boundary is found again
    sx, sy = model.document.part("torso").alignment["side"][1]
    model.move_point("torso", "side", 1, (sx + 8.0, sy), lock=False)
    assert model.rerun == ["torso", "arm_r"] and model.parts["head"] is meshes["head"]
    # every mesh equals a full reconstruction of the same document: the others stood in as context
    fresh = Model(model.document, **REFINED)
    for name, mesh in fresh.parts.items():
        np.testing.assert_allclose(model.parts[name].vertices, mesh.vertices, atol=1e-9)
    unfollowed = Model(doc, follow_overlaps=False, **REFINED)
    unfollowed.move_point("torso", "front", 1, (tx + 1.0, ty))
    assert unfollowed.rerun == ["torso"]


def test_removing_a_part_re_runs_what_it_hid(doc):
    model = Model(doc, **REFINED)
    # the torso hides the right arm in the side view: without it the arm's own outline shows
    assert model.remove_part("torso")
    assert model.rerun == ["arm_r"]
    fresh = Model(model.document, **REFINED)
    for name, mesh in fresh.parts.items():
        np.testing.assert_allclose(model.parts[name].vertices, mesh.vertices, atol=1e-9)


def test_changed_parts_is_an_identity_test(doc):
    assert edits.changed_parts(doc, edits.with_parts(doc, doc.parts)) == ([], [])
    stroked = edits.replace_part(doc, "head", edits.part_with(doc.part("head"), additions=[]))
    assert edits.changed_parts(doc, stroked) == (["head"], [])
    assert edits.changed_parts(doc, edits.with_parts(doc, doc.parts[:2])) == ([], ["arm_r"])
    assert edits.changed_parts(doc, edits.with_views(doc, doc.views)) == ([], [])
    views = edits.with_views(doc, {**doc.views, "side": copy.copy(doc.views["side"])})
    assert edits.changed_parts(doc, views) == (doc.part_names, [])


def test_last_update_ms_and_undo_labels(model):
    model.move_point("head", "front", 0, (70.0, 40.0))
    assert 0.0 < model.last_update_ms < 10_000.0
    assert model.history.undo_labels == ["move key point 0 of 'head'"]
    assert model.undo() and not model.undo() and model.redo() and not model.redo()


# -- undo and redo over random action sequences ------------------------------------------------------
ACTIONS = st.one_of(
    st.tuples(
        st.just("move"),
        st.integers(0, 9),
        st.sampled_from(["front", "side"]),
        st.integers(0, 2),
        st.floats(-3, 3),
        st.floats(-3, 3),
        st.booleans(),
    ),
    st.tuples(
        st.just("stroke"),
        st.integers(0, 9),
        st.sampled_from(STROKE_KINDS),
        st.sampled_from(["front", "side"]),
        st.floats(-6, 6),
    ),
    st.tuples(st.just("move_stroke"), st.integers(0, 99), st.floats(-2, 2)),
    st.tuples(st.just("remove_stroke"), st.integers(0, 99)),
    st.tuples(st.just("relocate"), st.integers(0, 99)),
    st.tuples(st.just("add_part"), st.integers(0, 9), st.sampled_from(["front", "side"])),
    st.tuples(st.just("remove_part"), st.integers(0, 9)),
    st.tuples(st.just("rename"), st.integers(0, 9)),
    st.tuples(st.just("mirror"), st.integers(0, 9)),
    st.tuples(st.just("alignment"), st.integers(0, 9), st.sampled_from(["front", "side"]), st.floats(-2, 2)),
    st.tuples(st.just("calibration"), st.floats(0.98, 1.02), st.booleans()),
    st.tuples(st.just("images"), st.booleans()),
    st.tuples(st.just("drag"), st.integers(0, 9), st.integers(1, 4)),
    st.tuples(st.just("bad"), st.integers(0, 9)),
    st.tuples(st.just("undo")),
    st.tuples(st.just("redo")),
)


PART_ACTIONS = ("move", "stroke", "add_part", "remove_part", "rename", "mirror", "alignment", "drag", "bad")
STROKE_ACTIONS = ("move_stroke", "remove_stroke", "relocate")


def perform(model, action, drawings, fatter) -> bool:
    """Run one generated action on the model; True when it settled a change."""
    kind, *args = action
    doc = model.document
    strokes = model.strokes()
    if kind in PART_ACTIONS:
        if not doc.parts:
            return False
        part = doc.parts[args[0] % len(doc.parts)]
    if kind in STROKE_ACTIONS and not strokes:
        return False
    if kind == "move":
        _, view, index, dx, dy, lock = args
        x, y = part.alignment[view][index % len(part.alignment[view])]
        return model.move_point(part.name, view, index % len(part.alignment[view]), (x + dx, y + dy), lock=lock)
    if kind == "stroke":
        _, stroke_kind, view, offset = args
        points = part.alignment[view] + [offset, 0.0]
        return model.add_stroke(part.name, stroke_kind, view, points) is not None
    if kind == "move_stroke":
        ref = strokes[args[0] % len(strokes)]
        x, y = ref.points[0]
        return model.move_stroke_point(ref.id, 0, (x + args[1], y))
    if kind == "remove_stroke":
        return model.remove_stroke(strokes[args[0] % len(strokes)].id)
    if kind == "relocate":
        return model.relocate(strokes[args[0] % len(strokes)].id)
    if kind == "add_part":
        return model.add_part(model.unique_name(part.name), **{args[1]: part.alignment[args[1]]}) is not None
    if kind == "remove_part":
        return model.remove_part(part.name)
    if kind == "rename":
        return model.rename_part(part.name, model.unique_name(part.name + "x")) is not None
    if kind == "mirror":
        return model.mirror_part(part.name) is not None
    if kind == "alignment":
        _, view, dx = args
        return model.set_alignment(part.name, view, part.alignment[view] + [dx, 0.0])
    if kind == "calibration":
        scale, flip = args
        k = doc.views["front"].pixels_per_unit * scale
        return model.set_calibration(pixels_per_unit=k, flip=flip)
    if kind == "images":
        source = fatter if args[0] else drawings
        return model.set_images(front=source.front)
    if kind == "drag":
        _, steps = args
        x, y = part.alignment["front"][0]
        with model.hold():
            for step in range(steps):
                model.move_point(part.name, "front", 0, (x + step + 1.0, y))
        return True
    if kind == "bad":
        return model.add_stroke(part.name, "addition", "front", [[1.0, 1.0]]) is not None
    return model.undo() if kind == "undo" else model.redo()


#: ``ORTHO_HUNT=N`` turns the undo/redo property test into a hunt: N fresh random sequences, each state checked
#: against a full reconstruction (minutes per dozen); without it the test runs the same few sequences every time
HUNT = int(os.environ.get("ORTHO_HUNT", "0"))


def assert_equals_a_full_reconstruction(model):
    fresh = Model(model.document, **REFINED)
    assert list(model.parts) == list(fresh.parts)
    for name, mesh in fresh.parts.items():
        np.testing.assert_allclose(model.parts[name].vertices, mesh.vertices, atol=1e-9, err_msg=name)


@settings(
    max_examples=HUNT or 3,
    derandomize=not HUNT,  # CI sees the same sequences every run; hunts look for new ones
    deadline=None,
    phases=[Phase.explicit, Phase.reuse, Phase.generate],  # shrinking 200
    suppress_health_check=[
        HealthCheck.too_slow,
        HealthCheck.data_too_large,  # actions takes minutes
        HealthCheck.large_base_example,
        HealthCheck.function_scoped_fixture,
    ],
)
@given(actions=st.lists(ACTIONS, min_size=200, max_size=200))
def test_undo_and_redo_restore_every_document_exactly(drawings, fatter, actions):
    initial = character(drawings)
    model = Model(initial, **REFINED)
    done = [initial.copy()]  # the documents the undo stack leads back through, deep-copied
    undone = []
    for action in actions:
        revision = model.revision
        perform(model, action, drawings, fatter)
        if model.revision == revision:
            continue
        if action[0] == "undo":
            undone.append(done.pop())
        elif action[0] == "redo":
            done.append(undone.pop())
        else:
            done.append(model.document.copy())
            undone.clear()
        assert model.document == done[-1]
        if HUNT:
            assert_equals_a_full_reconstruction(model)
    for expected in reversed(done[:-1]):
        assert model.undo()
        assert model.document == expected
    assert not model.undo() and model.document == initial
    assert_equals_a_full_reconstruction(model)
    # redo runs through every change made and then through the undos still pending at the end
    for expected in done[1:] + undone[::-1]:
        assert model.redo()
        assert model.document == expected
    assert not model.redo()
    assert_equals_a_full_reconstruction(model)


def test_a_bad_per_view_calibration_or_point_is_rejected_not_raised(doc):
    model = Model(doc)
    before, revision = model.document, model.revision
    assert not model.set_calibration(origin={"front": (256.0, 480.0)})  # raised a DocumentError
    assert "a per-view mapping needs a 'side' entry" in model.error
    assert not model.set_calibration(pixels_per_unit={"front": 200.0, "side": 200.0, "top": 1.0})  # was accepted
    assert "keys 'front' and 'side' only" in model.error
    assert not model.move_point("head", "front", 0, 100.0)
    assert "xy: expected one pixel point [x, y], got 100.0" in model.error  # said "(n, 2) ... shape (1,)"
    assert model.document is before and model.revision == revision
    with pytest.raises(KeyError, match="no part named 3"):  # mirror_part made a name of it first: a TypeError
        model.mirror_part(3)
