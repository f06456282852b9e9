"""The widgets without a browser: ipycanvas messages fed to the canvases' handler, what each layer draws, the
3D preview's buffers, the studio's actions and files, and the bytes an update sends to the front end."""

from __future__ import annotations

import asyncio
import base64
import io
import json
import sys
from pathlib import Path

import cv2
import ipycanvas
import numpy as np
import pytest
import trimesh

from ortho_widgets.data import sample_document
from ortho_widgets.document import Document
from ortho_widgets.geometry.raster import mesh_silhouette
from ortho_widgets.model import Model
from ortho_widgets.widgets import ACTIONS, LAYERS, Preview3D, Studio, UIState, ViewCanvas, action_for
from ortho_widgets.widgets.canvas import DOUBLE_CLICK_S, REDRAW_DELAY_S, _silhouette_mask
from ortho_widgets.widgets.shortcuts import ShortcutGuard
from ortho_widgets.widgets.theme import THEME

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from wire import install  # noqa: E402  (benchmarks/wire.py: the comm recorder the bytes benchmark uses too)

#: the sample's torso key point 1 in the front view (the sample's 560 x 560 drawing shows at zoom 1)
TORSO_1 = (280.0, 254.8)


@pytest.fixture
def wire(monkeypatch):
    """Record what every widget made in the test sends (and what the shared ipycanvas manager sends)."""
    return install(monkeypatch)


@pytest.fixture(scope="module")
def doc():
    return sample_document()


@pytest.fixture
def model(doc):
    return Model(doc)


@pytest.fixture
def pair(model):
    """The front and side canvases of one model, sharing a UIState."""
    state = UIState()
    return ViewCanvas(model, "front", state=state), ViewCanvas(model, "side", state=state)


def click(canvas, x, y):
    canvas.handle_event({"event": "mouse_down", "x": x, "y": y})
    canvas.handle_event({"event": "mouse_up", "x": x, "y": y})


def drag(canvas, start, end, steps=4):
    canvas.handle_event({"event": "mouse_down", "x": start[0], "y": start[1]})
    for t in np.linspace(0.0, 1.0, steps + 1)[1:]:
        x, y = (1 - t) * np.array(start) + t * np.array(end)
        canvas.handle_event({"event": "mouse_move", "x": float(x), "y": float(y)})
    canvas.handle_event({"event": "mouse_up", "x": end[0], "y": end[1]})


def key(canvas, name, shift=False):
    canvas.handle_event({"event": "key_down", "key": name, "shift_key": shift, "ctrl_key": False, "meta_key": False})


def shapes(canvas, layer, prefix):
    return [s for s in canvas.scene(layer) if s.tag.startswith(prefix)]


# -- keys ---------------------------------------------------------------------------------------------------
def test_keys_of_the_paper_and_their_tooltips():
    assert action_for("z") == "undo" and action_for("Z", shift=True) == "redo" and action_for("y") == "redo"
    assert action_for("s") == "save" and action_for("l") == "load"
    assert action_for("b") == "addition" and action_for("B", shift=True) == "addition" and action_for("e") == "erosion"
    assert action_for("Delete") == "delete" and action_for("Enter") == "finish"
    assert action_for("z", ctrl=True) == "undo" and action_for("b", ctrl=True) is None
    # Caps Lock: upper-case letters without Shift act as the lower-case ones
    assert action_for("Z") == "undo" and action_for("Z", ctrl=True) == "undo" and action_for("B") == "addition"
    assert action_for("q") is None and action_for("") is None
    assert ACTIONS["redo"].tooltip == "Redo (Y or Shift+Z)"
    assert "(B)" in ACTIONS["addition"].tooltip and "(E)" in ACTIONS["erosion"].tooltip


# -- tools: alignment, strokes, marks ------------------------------------------------------------------------
def test_a_click_in_alignment_mode_adds_a_key_point_at_that_pixel(pair, model):
    front, _ = pair
    assert model.tool == "alignment" and front.zoom == 1.0
    click(front, 100.0, 120.0)
    click(front, 104.0, 200.0)
    assert front.state.pending.view == "front"
    assert front.state.pending.points == ((100.0, 120.0), (104.0, 200.0))
    assert len(shapes(front, "overlay", "pending:points")[0].points) == 2


def test_clicks_map_through_zoom_and_pan(pair):
    front, _ = pair
    front.perform("zoom_in")
    front.perform("pan_left")
    x, y = front.to_image(200.0, 300.0)
    click(front, 200.0, 300.0)
    assert front.state.pending.points == ((pytest.approx(x), pytest.approx(y)),)
    assert front.to_canvas(x, y) == pytest.approx((200.0, 300.0))
    assert (x, y) != pytest.approx((200.0, 300.0))


def test_enter_ends_the_stroke_and_a_part_appears_in_both_views(pair, model):
    front, side = pair
    before = model.document.part_names
    for point in [(100.0, 120.0), (104.0, 160.0), (108.0, 200.0)]:
        click(front, *point)
    key(front, "Enter")
    (name,) = [n for n in model.document.part_names if n not in before]
    assert model.selection == name and front.state.pending is None
    part = model.document.part(name)
    np.testing.assert_allclose(part.alignment["front"], [(100, 120), (104, 160), (108, 200)])
    np.testing.assert_allclose(part.alignment["side"][:, 1], [120, 160, 200])  # generated on the same rows
    assert shapes(front, "annotations", f"alignment:{name}") and shapes(side, "annotations", f"alignment:{name}")


def test_a_double_click_ends_the_stroke(model):
    now = [0.0]
    front = ViewCanvas(model, "front", clock=lambda: now[0])
    click(front, 100.0, 120.0)
    now[0] += 1.0
    click(front, 104.0, 200.0)
    now[0] += DOUBLE_CLICK_S / 2
    click(front, 104.5, 200.5)
    assert front.state.pending is None
    assert model.document.part(model.selection).alignment["front"].shape == (2, 2)


def test_a_stroke_with_one_point_does_not_end(pair, model):
    front, _ = pair
    click(front, 100.0, 120.0)
    key(front, "Enter")
    assert front.state.pending is not None and "at least 2 points" in front.state.message
    click(front, 110.0, 120.0)
    key(front, "z")  # while drawing, Z takes back the last point
    assert front.state.pending.points == ((100.0, 120.0),)
    key(front, "z")  # and with the last one the stroke
    assert front.state.pending is None
    model.select("head")
    key(front, "Delete")  # so Delete acts on the selection again
    assert "head" not in model.document.part_names


def test_b_and_e_switch_tools_and_draw_strokes_of_the_selected_part(pair, model):
    front, side = pair
    model.select("torso")
    key(front, "b")
    assert model.tool == "addition"
    for point in [(250.0, 180.0), (246.0, 250.0), (250.0, 320.0)]:
        click(side, *point)
    key(side, "Enter")
    (stroke,) = model.strokes("torso")
    assert (stroke.kind, stroke.view) == ("addition", "side")
    assert shapes(side, "annotations", f"addition:{stroke.id}")[0].colour == THEME.kinds["addition"]
    assert not shapes(front, "annotations", f"addition:{stroke.id}")
    key(side, "E", shift=True)
    assert model.tool == "erosion"
    key(front, "a")
    assert model.tool == "alignment"


def test_a_stroke_needs_a_selected_part(pair, model):
    front, _ = pair
    model.select(None)
    front.perform("erosion")
    click(front, 250.0, 150.0)
    click(front, 270.0, 140.0)
    key(front, "Enter")
    assert model.strokes() == [] and "select the part" in front.state.message


def test_edge_and_background_marks_are_dragged(pair, model):
    front, _ = pair
    model.select("arm_r")
    front.perform("edge")
    drag(front, (200.0, 200.0), (180.0, 260.0))
    front.perform("background")
    drag(front, (160.0, 300.0), (170.0, 330.0))
    kinds = [(ref.kind, ref.view, ref.width) for ref in model.strokes("arm_r")]
    assert kinds == [("edge", "front", 6.0), ("background", "front", 6.0)]
    mark = model.strokes("arm_r")[0]
    np.testing.assert_allclose(mark.points[[0, -1]], [(200, 200), (180, 260)])
    drawn = shapes(front, "annotations", f"edge:{mark.id}")[0]
    # the brush covers what the mark erases or adds: its width either side of the stroke
    assert drawn.image_px and drawn.width == 12.0 and drawn.colour == THEME.kinds["edge"]


# -- edit, eraser, delete, undo -------------------------------------------------------------------------------
def test_a_drag_with_the_lock_on_keeps_the_row_and_z_undoes_it(pair, model):
    front, side = pair
    before = model.document
    revision = model.revision
    front.perform("edit")
    assert model.lock
    drag(front, TORSO_1, (TORSO_1[0] + 15.0, TORSO_1[1] + 20.0))
    torso = model.document.part("torso")
    np.testing.assert_allclose(torso.alignment["front"][1], (TORSO_1[0] + 15.0, TORSO_1[1]))
    np.testing.assert_allclose(torso.alignment["side"], before.part("torso").alignment["side"])
    assert model.revision == revision + 1 and model.can_undo  # one settled change, one undo step
    assert model.selection == "torso" and front.state.focus == ("torso", 1)
    key(front, "z")
    assert model.document is before
    key(side, "Z", shift=True)
    np.testing.assert_allclose(model.document.part("torso").alignment["front"][1], (TORSO_1[0] + 15.0, TORSO_1[1]))


def test_a_drag_without_the_lock_moves_the_row_in_both_views(pair, model):
    front, side = pair
    front.perform("edit")
    key(front, "k")
    assert not model.lock
    drag(front, TORSO_1, (TORSO_1[0], TORSO_1[1] - 10.0))
    torso = model.document.part("torso")
    assert torso.alignment["front"][1, 1] == pytest.approx(TORSO_1[1] - 10.0)
    assert torso.alignment["side"][1, 1] == pytest.approx(TORSO_1[1] - 10.0)


def test_dragging_a_stroke_vertex_with_the_lock_keeps_its_row(pair, model):
    front, _ = pair
    stroke_id = model.add_stroke("torso", "addition", "front", [(240, 180), (236, 250), (240, 320)])
    front.perform("edit")
    drag(front, (236.0, 250.0), (226.0, 262.0))
    np.testing.assert_allclose(model.stroke(stroke_id).points[1], (226.0, 250.0))
    assert model.selected_stroke == stroke_id


def test_edit_clicks_select_strokes_and_parts_and_delete_removes_the_selection(pair, model):
    front, _ = pair
    stroke_id = model.add_stroke("arm_l", "erosion", "front", [(395, 330), (415, 335), (425, 320)])
    front.perform("edit")
    click(front, 405.0, 332.5)  # on the stroke, between two vertices
    assert model.selected_stroke == stroke_id and model.selection == "arm_l"
    assert shapes(front, "annotations", f"selected:{stroke_id}")
    key(front, "Delete")
    assert model.strokes() == [] and "arm_l" in model.document.part_names
    click(front, 363.0, 215.0)  # on the arm's skeleton
    assert model.selection == "arm_l" and model.selected_stroke is None
    key(front, "Backspace")
    assert "arm_l" not in model.document.part_names
    click(front, 20.0, 20.0)
    assert model.selection is None


def test_the_eraser_deletes_the_clicked_stroke(pair, model):
    front, side = pair
    stroke_id = model.add_stroke("leg_r", "addition", "side", [(270, 320), (265, 400), (268, 480)])
    front.perform("eraser")
    click(side, 267.0, 360.0)
    assert stroke_id not in [ref.id for ref in model.strokes()]
    click(side, 5.0, 5.0)
    assert "no stroke" in side.state.message


def test_relocate_and_mirror_from_keys_and_actions(pair, model):
    front, _ = pair
    stroke_id = model.add_stroke("arm_r", "addition", "front", [(200, 190), (170, 250), (140, 310)])
    model.select(stroke=stroke_id)
    key(front, "r")
    assert model.stroke(stroke_id).view == "side"
    model.select("arm_r")
    front.perform("mirror")
    assert model.selection == "arm_l_2" or model.selection.startswith("arm_l")


# -- what is drawn ----------------------------------------------------------------------------------------------
def test_strokes_are_coloured_by_kind(pair, model):
    front, _ = pair
    ids = {
        kind: model.add_stroke("torso", kind, "front", [(230, 200), (228, 260), (231, 320)])
        for kind in ("addition", "erosion", "edge", "background")
    }
    for kind, stroke_id in ids.items():
        assert shapes(front, "annotations", f"{kind}:{stroke_id}")[0].colour == THEME.kinds[kind]
    assert shapes(front, "annotations", "alignment:torso")[0].colour == THEME.kinds["alignment"] == "#1f6feb"


def test_the_cursor_row_is_a_guide_in_both_canvases(pair, model):
    front, side = pair
    front.handle_event({"event": "mouse_move", "x": 100.0, "y": 222.0})
    expected = model.document.cameras.epipolar_row("front", [(100.0, 222.0)])[0]
    (guide,) = shapes(side, "overlay", "guide:cursor")
    np.testing.assert_allclose(guide.points[:, 1], expected)
    assert shapes(front, "overlay", "cursor")
    assert not shapes(side, "overlay", "cursor")
    front.handle_event({"event": "mouse_out", "x": -1.0, "y": 222.0})
    assert not shapes(side, "overlay", "guide:cursor")


def test_the_selected_key_point_row_is_a_guide_in_both_canvases(pair, model):
    front, side = pair
    front.perform("edit")
    click(front, *TORSO_1)
    for canvas in pair:
        (guide,) = shapes(canvas, "overlay", "guide:focus")
        np.testing.assert_allclose(guide.points[:, 1], TORSO_1[1])


def test_a_pending_stroke_shows_its_rows_in_the_other_view(pair):
    front, side = pair
    click(front, 100.0, 120.0)
    click(front, 104.0, 200.0)
    rows = sorted(s.points[0, 1] for s in shapes(side, "overlay", "guide:pending"))
    assert rows == pytest.approx([120.0, 200.0])


def test_render_modes_change_how_annotations_are_drawn(pair, model):
    front, _ = pair
    (segments,) = shapes(front, "annotations", "alignment:torso")
    assert len(segments.points) == 3
    front.state.render_mode = "curves"
    (curve,) = shapes(front, "annotations", "alignment:torso")
    assert len(curve.points) > 3
    np.testing.assert_allclose(curve.points[[0, -1]], segments.points[[0, -1]])
    assert not shapes(front, "annotations", "cylinder:")
    front.state.render_mode = "cylinders"
    cylinders = {s.tag: s for s in shapes(front, "annotations", "cylinder:")}
    assert set(cylinders) == {f"cylinder:{name}" for name in model.document.part_names}
    torso = cylinders["cylinder:torso"]
    assert torso.kind == "polygons" and torso.colour == THEME.part_colour(1)
    # the torso's outline encloses its skeleton
    inside = cv2.pointPolygonTest(torso.points[: torso.counts[0]].reshape(-1, 1, 2), TORSO_1, False)
    assert inside > 0


def test_selected_only_shows_one_part(pair, model):
    front, _ = pair
    model.select("head")
    full_outline = shapes(front, "outline", "outline")[0]
    front.state.selected_only = True
    tags = {s.tag.split(":")[0] + ":" + s.tag.split(":")[1] for s in front.scene("annotations")}
    assert tags == {"alignment:head", "keypoints:head"}
    (outline,) = shapes(front, "outline", "outline")
    assert len(outline.points) < len(full_outline.points)
    model.select(None)
    assert len(shapes(front, "annotations", "alignment:")) == len(model.document.parts)


def test_the_outline_is_the_reprojected_silhouette_of_the_current_mesh(pair, model):
    front, _ = pair
    (outline,) = shapes(front, "outline", "outline")
    x0, y0 = outline.points.min(axis=0)
    x1, y1 = outline.points.max(axis=0)
    projected = model.document.cameras.front.project(model.mesh.vertices)
    np.testing.assert_allclose([x0, y0], projected.min(axis=0), atol=2.0)
    np.testing.assert_allclose([x1, y1], projected.max(axis=0), atol=2.0)
    front.state.show_outline = False
    assert front.scene("outline") == []


def test_the_outline_mask_is_the_mesh_silhouette_to_within_its_boundary_pixels(model):
    for view in ("front", "side"):
        camera, shape = model.document.cameras[view], model.document.views[view].shape
        for name, mesh in model.parts.items():
            reference = mesh_silhouette(mesh, camera, shape)
            mask = _silhouette_mask(mesh, camera, shape)
            assert not (reference & ~mask).any(), (view, name)  # every covered pixel centre is in
            # OpenCV adds the pixels the triangles touch: along the boundary, or where a thin tip has no centre
            distance = cv2.distanceTransform((~reference).astype(np.uint8), cv2.DIST_L2, 3)
            assert distance[mask].max() <= 2.5 and mask.sum() < 1.1 * reference.sum(), (view, name)


def test_an_unchanged_layer_is_not_sent_again(wire, pair, model):
    front, side = pair
    wire.clear()
    front.request(*LAYERS)
    assert wire.canvas_commands() == []
    front.perform("edit")
    wire.clear()
    drag(front, TORSO_1, (TORSO_1[0] + 8, TORSO_1[1]))  # the lock keeps the row: the side's points stay
    sent = {name for name, _ in wire.canvas_commands()}
    assert "fillCircles" in sent  # the front's key points moved
    side_drawn = dict(side._drawn)
    wire.clear()
    side.request("annotations")
    assert wire.canvas_commands() == [] and side._drawn == side_drawn
    front.redraw()  # a full redraw (or a client_ready) sends everything again
    assert [name for name, _ in wire.canvas_commands()].count("clear") == len(LAYERS)


def test_in_a_running_kernel_a_drag_redraws_once_and_after_the_preview(wire, model):
    async def session():
        studio = Studio(model)
        await asyncio.sleep(2 * REDRAW_DELAY_S)
        studio.perform("edit")
        start = studio.front.to_canvas(*TORSO_1)
        wire.clear()
        drag(studio.front, start, (start[0] + 8, start[1]))
        positions = {v.position.model_id for v in studio.preview._parts.values()}
        sent_first = [m[0] for m in wire.messages]
        assert wire.canvas_commands() == []  # the canvases wait for the timer
        assert any(comm_id in positions for comm_id in sent_first)  # the preview did not wait
        await asyncio.sleep(2 * REDRAW_DELAY_S)
        return wire.canvas_commands()

    commands = asyncio.run(session())
    layers = [str(args) for name, args in commands if name == "switchCanvas"]
    # each layer that changed is drawn once: both outlines (new mesh), the front's annotations and overlay
    # (the moved point, the cursor), the side's annotations and overlay (the selection and its guide row)
    assert len(layers) == len(set(layers)) == [name for name, _ in commands].count("clear") == 6


def test_the_studio_updates_the_preview_before_the_canvases(wire, model):
    studio = Studio(model)
    with model.hold():  # a drag: the annotations follow the moves, the meshes settle at the release
        model.move_point("torso", "front", 1, (290.0, 254.8))
        wire.clear()
    positions = {v.position.model_id for v in studio.preview._parts.values()}
    manager = ipycanvas.canvas._CANVAS_MANAGER.model_id
    order = [m[0] for m in wire.messages]
    first_preview = min(i for i, comm_id in enumerate(order) if comm_id in positions)
    first_canvas = min(i for i, comm_id in enumerate(order) if comm_id == manager)
    assert first_preview < first_canvas


def test_the_drawing_and_its_edges_go_as_lossless_rgba_png(pair, model):
    front, _ = pair
    (drawing,) = front.scene("drawing")
    png = bytes(drawing.image.value)
    assert drawing.image.format == "png" and png.startswith(b"\x89PNG")
    decoded = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_UNCHANGED)
    assert decoded.shape == (560, 560, 4)
    np.testing.assert_array_equal(decoded[:, :, 2::-1], model.document.views["front"].pixels)  # BGRA -> RGB
    front.state.show_edges = True
    assert [s.tag for s in front.scene("drawing")] == ["drawing", "edges"]


def test_a_redraw_sends_every_layer_and_client_ready_replays_it(wire, model):
    front = ViewCanvas(model, "front")
    wire.clear()
    front.handle_event({"event": "client_ready"})
    commands = wire.canvas_commands()
    names = [name for name, _ in commands]
    assert names.count("switchCanvas") == len(LAYERS) and names.count("clear") == len(LAYERS)
    assert "drawImage" in names and "putImageData" not in names
    assert ipycanvas.canvas._CANVAS_MANAGER._current_canvas is front.layers["overlay"]
    # the stroke colour of the alignment strokes is among the attributes set
    colours = [args[1] for name, args in commands if name == "set" and args[0] == 1]
    assert THEME.kinds["alignment"] in colours
    # one layer's own client_ready (a new front end) forgets the cached canvas and replays that layer only
    wire.clear()
    front.layers["outline"]._handle_frontend_event(None, {"event": "client_ready"}, [])
    names = [name for name, _ in wire.canvas_commands()]
    assert names.count("switchCanvas") == 1 and "strokePolygons" in names


def test_messages_through_the_multicanvas_comm_reach_the_handler(pair, model):
    front, _ = pair
    message = {
        "content": {
            "data": {
                "method": "custom",
                "content": {"event": "key_down", "key": "b", "shift_key": False, "ctrl_key": False, "meta_key": False},
            }
        },
        "buffers": [],
    }
    front.canvas._handle_msg(message)
    assert model.tool == "addition"


def test_zoom_with_the_wheel_keeps_the_point_under_the_cursor(pair):
    front, _ = pair
    front.handle_event({"event": "mouse_move", "x": 150.0, "y": 250.0})
    before = front.to_image(150.0, 250.0)
    front.handle_event({"event": "mouse_wheel", "x": 0.0, "y": -100.0})
    assert front.zoom == pytest.approx(1.25)
    assert front.to_image(150.0, 250.0) == pytest.approx(before)
    key(front, "0")
    assert front.zoom == 1.0 and front.offset == (0.0, 0.0)


def test_the_pan_tool_drags_the_view(pair, model):
    front, _ = pair
    front.perform("pan")
    assert front.state.pan and model.tool == "alignment"
    drag(front, (100.0, 100.0), (130.0, 90.0))
    assert front.offset == pytest.approx((30.0, -10.0))
    assert model.document.part_names == sample_document().part_names  # nothing drawn
    front.perform("edit")
    assert not front.state.pan


# -- preview -----------------------------------------------------------------------------------------------------
def test_the_preview_shows_one_coloured_mesh_per_part(model):
    preview = Preview3D(model)
    assert list(preview.meshes) == model.document.part_names
    for i, (name, mesh) in enumerate(preview.meshes.items()):
        assert mesh.material.color == THEME.part_colour(i)
        attributes = mesh.geometry.attributes
        np.testing.assert_allclose(attributes["position"].array, model.parts[name].vertices, rtol=1e-6, atol=1e-6)
        assert attributes["position"].array.dtype == np.float32 and attributes["index"].array.dtype == np.uint32
    model.select("torso")
    assert preview.meshes["torso"].material.emissive == THEME.highlight
    assert preview.meshes["head"].material.emissive == "#000000"


def test_the_preview_sends_positions_only_for_the_touched_part(wire, doc):
    model = Model(doc, follow_overlaps=False)
    preview = Preview3D(model)
    meshes = preview.meshes
    wire.clear()
    model.move_point("torso", "front", 1, (290.0, 254.8))
    changed = {name for name, m in meshes.items() if wire.to(m.geometry.attributes["position"])}
    assert changed == {"torso"}
    torso = meshes["torso"].geometry
    (update,) = wire.to(torso.attributes["position"])
    assert update[2]["method"] == "update" and list(update[2]["state"]) == ["array"]
    assert wire.to(torso.attributes["index"]) == [] and wire.to(torso.attributes["normal"]) == []
    (normals,) = wire.to(torso)
    assert normals[2]["content"] == {"type": "exec_three_obj_method", "method_name": "computeVertexNormals", "args": []}
    assert preview.meshes["torso"].geometry is torso  # same topology: the geometry is reused
    # the kernel-side normals follow silently, so a reloaded page gets the right ones
    np.testing.assert_allclose(np.linalg.norm(torso.attributes["normal"].array, axis=1), 1.0, atol=1e-5)


def test_the_preview_rebuilds_a_geometry_when_faces_change_and_drops_removed_parts(model):
    preview = Preview3D()
    parts = dict(model.parts)
    preview.show(parts)
    old = preview.meshes["head"].geometry
    parts["head"] = trimesh.creation.icosphere(subdivisions=1)
    del parts["foot_l"]
    preview.show(parts)
    assert preview.meshes["head"].geometry is not old and "foot_l" not in preview.meshes
    assert len(preview.meshes["head"].geometry.attributes["index"].array) == 3 * len(parts["head"].faces)
    assert len(preview.group.children) == len(parts)


def test_preview_shading_wireframe_and_selected_only(model):
    state = UIState()
    preview = Preview3D(model, state=state)
    preview.shading = "flat"
    preview.wireframe = True
    assert all(m.material.flatShading and m.material.wireframe for m in preview.meshes.values())
    model.select("head")
    state.selected_only = True
    assert [name for name, m in preview.meshes.items() if m.visible] == ["head"]


def test_bytes_per_update_are_at_most_1_2_times_the_raw_part(wire, doc):
    """The issue's figure: moving one key point of one part of the 8-part character."""
    model = Model(doc, follow_overlaps=False)
    Preview3D(model)
    wire.clear()
    model.move_point("torso", "front", 1, (290.0, 254.8))
    torso = model.parts["torso"]
    raw = torso.vertices.size * 4 + torso.faces.size * 4
    assert wire.wire_bytes() <= 1.2 * raw


def test_widget_state_round_trips(model):
    preview = Preview3D(model)
    position = preview.meshes["torso"].geometry.attributes["position"]
    copy = type(position)(np.zeros((1, 3), np.float32), normalized=False)
    copy.set_state(position.get_state())
    np.testing.assert_array_equal(copy.array, position.array)
    studio = Studio(model)
    toolbar = studio.toolbar
    other = type(toolbar.view_mode)(options=toolbar.view_mode.options)
    studio.state.view_mode = "V2"
    other.set_state(toolbar.view_mode.get_state())
    assert other.value == "V2"


# -- studio ------------------------------------------------------------------------------------------------------
@pytest.fixture
def studio(model, tmp_path):
    return Studio(model, path=tmp_path / "doc.json")


def test_view_modes_show_and_hide_views(studio):
    shown = {}
    for mode in ("V1", "V2", "V3D", "all"):
        key(studio.front, "1234"["V1 V2 V3D all".split().index(mode)])
        assert studio.state.view_mode == mode == studio.toolbar.view_mode.value
        shown[mode] = [w.layout.display != "none" for w in (studio.front, studio.side, studio.preview)]
    assert shown == {
        "V1": [True, False, False],
        "V2": [False, True, False],
        "V3D": [False, False, True],
        "all": [True, True, True],
    }


def test_the_toolbar_mirrors_the_model_and_its_buttons_act(studio, model):
    toolbar = studio.toolbar
    key(studio.side, "e")
    assert toolbar.tools.value == "erosion"
    toolbar.tools.value = "edit"
    assert model.tool == "edit"
    toolbar.lock.value = False
    assert not model.lock
    assert toolbar.buttons["undo"].disabled
    model.remove_part("head")
    assert not toolbar.buttons["undo"].disabled
    toolbar.buttons["undo"].click()
    assert "head" in model.document.part_names
    for name in ("undo", "redo", "save", "load", "delete"):
        assert ACTIONS[name].tooltip == toolbar.buttons[name].tooltip
    assert all(tooltip.endswith(")") for tooltip in toolbar.tools.tooltips)


def test_s_saves_and_l_loads_the_document(studio, model, tmp_path):
    before = model.document
    key(studio.front, "s")
    assert (tmp_path / "doc.json").exists() and "saved" in studio.state.message
    model.remove_part("torso")
    key(studio.side, "l")
    assert model.document.parts == before.parts and model.document.part_names == before.part_names
    for view in ("front", "side"):  # the saved file embeds the drawings (they lie outside its folder)
        np.testing.assert_array_equal(model.document.views[view].pixels, before.views[view].pixels)
        assert model.document.views[view].origin == before.views[view].origin
    studio.path.value = str(tmp_path / "missing.json")
    assert not studio.load() and "load:" in studio.state.message


def test_save_to_a_mesh_file_name_says_what_to_do_and_writes_nothing(studio, tmp_path):
    studio.path.value = str(tmp_path / "character.glb")
    assert not studio.save()
    assert "save:" in studio.state.message and "Export" in studio.state.message
    assert not (tmp_path / "character.glb").exists()


def test_a_studio_opens_on_a_model_a_document_or_a_document_file(tmp_path):
    from ortho_widgets import studio as open_studio
    from ortho_widgets.data import sample_path

    on_file = open_studio(str(sample_path()))
    assert on_file.model.document.part_names == sample_document().part_names
    assert on_file.path.value == str(sample_path())  # Save writes back to the file it opened
    on_document = Studio(sample_document(), path=tmp_path / "doc.json")
    assert on_document.model.document.part_names == sample_document().part_names
    assert Studio(Model.sample()).path.value == "ortho-document.json"
    with pytest.raises(TypeError, match="Studio needs a Model, a Document or the path of a document file, got int"):
        open_studio(3)


def test_the_part_list_selects_renames_deletes_and_mirrors(studio, model):
    studio.part_list.value = "arm_r"
    assert model.selection == "arm_r"
    studio.new_name.value = "right_arm"
    studio._rename()
    assert model.selection == "right_arm" and "right_arm" in studio.part_list.options
    studio.perform("mirror")
    assert model.selection == "left_arm" and studio.part_list.value == "left_arm"
    studio.perform("delete")
    assert "left_arm" not in studio.part_list.options


def test_the_status_line_shows_timing_warnings_and_errors(studio, model):
    assert "8 parts" in studio.status.value and "ms" in studio.status.value
    model.add_stroke("torso", "addition", "front", [(-50, 10), (20, 30)])
    assert "error:" in studio.status.value and "outside" in studio.status.value


def _upload(studio, view: str, image: np.ndarray) -> None:
    png = cv2.imencode(".png", image)[1].tobytes()
    studio.uploads[view].set_state(
        {
            "value": [
                {"name": "d.png", "type": "image/png", "size": len(png), "content": memoryview(png), "last_modified": 0}
            ]
        }
    )


def test_an_uploaded_drawing_replaces_a_view(studio, model):
    height, width = model.document.views["side"].shape
    image = np.full((height + 40, width + 20, 3), 255, np.uint8)
    cv2.circle(image, (100, 150), 60, (0, 0, 0), 3)
    _upload(studio, "side", image)
    assert model.document.views["side"].shape == (height + 40, width + 20)
    assert bytes(studio.side.scene("drawing")[0].image.value).startswith(b"\x89PNG")


def test_an_uploaded_drawing_too_small_for_the_parts_is_refused_and_says_why(studio, model):
    before = model.document
    _upload(studio, "side", np.full((300, 200, 3), 255, np.uint8))
    assert model.document is before
    assert "error:" in studio.status.value and "lies outside the side image (200 x 300 pixels)" in studio.status.value


def test_calibration_is_applied_to_the_model(studio, model):
    c = studio.calibration
    c["flip"].value = True
    c["scale"].value = 365.0
    studio._calibrate()
    assert model.document.views["side"].flip and model.document.views["front"].pixels_per_unit == 365.0
    model.undo()
    assert not c["flip"].value and c["scale"].value == 360.0


def test_calibration_boxes_show_two_decimals_and_keep_the_document_precise(studio, model):
    c = studio.calibration
    row = model.document.views["front"].origin[1]  # 514.0000000000016 in the sample
    assert c["row"].value == round(row, 2) != row
    studio._calibrate()  # nothing edited: the document keeps its values
    assert model.document.views["front"].origin[1] == row
    c["front_x"].value = 281.5
    studio._calibrate()
    assert model.document.views["front"].origin == (281.5, row)
    assert model.document.views["side"].origin[1] == row


@pytest.mark.parametrize("file_type", ["glb", "obj", "stl"])
def test_the_mesh_downloads_as_glb_obj_and_stl(studio, model, file_type):
    data = studio.export(file_type)
    loaded = trimesh.load(io.BytesIO(data), file_type=file_type, force="mesh", process=False)
    assert len(loaded.faces) == len(model.mesh.faces)
    if file_type == "glb":
        scene = trimesh.load(io.BytesIO(data), file_type="glb", force="scene", process=False)
        assert sorted(scene.geometry) == sorted(model.parts)
    elif file_type == "obj":
        assert [line[2:] for line in data.decode().splitlines() if line.startswith("o ")] == list(model.parts)
    studio.export_format.value = file_type
    studio._offer_download()
    link = studio.download.value
    assert f'download="ortho-model.{file_type}"' in link
    encoded = link.split("base64,", 1)[1].split('"', 1)[0]
    assert base64.b64decode(encoded) == data


def test_the_studio_guards_its_canvases_from_notebook_shortcuts(studio):
    (guard,) = [w for w in studio.children if isinstance(w, ShortcutGuard)]
    assert guard.selector == ".ortho-studio" and "ortho-studio" in studio._dom_classes
    assert "data-lm-suppress-shortcuts" in guard._esm
    assert all("ortho-canvas" in c.canvas._dom_classes for c in studio.canvases.values())


def test_studio_of_the_bundled_sample():
    from ortho_widgets.widgets import studio

    app = studio()
    assert app.model.document.part_names == sample_document().part_names
    assert isinstance(app.model.document, Document)


# -- what the audit of the studio found ------------------------------------------------------------------------
def test_a_new_action_drops_the_last_notice_and_error(studio, model):
    front = studio.front
    key(front, "x")  # the eraser, on paper
    click(front, 5.0, 5.0)
    assert "no stroke under the cursor" in studio.status.value
    assert not model.rename_part("head", "torso") and "error:" in studio.status.value
    key(front, "v")
    assert "no stroke" not in studio.status.value and "error:" not in studio.status.value
    assert not model.rename_part("head", "torso")  # the same rejection again shows again
    assert "already called" in studio.status.value


def test_a_failed_load_names_the_file_and_replaces_an_earlier_notice(studio, model, tmp_path):
    assert studio.save() and "saved" in studio.status.value
    data = Path(studio.path.value).read_text().replace('"torso"', '"head"', 1)  # two parts called head
    Path(studio.path.value).write_text(data)
    assert not studio.load()
    assert "saved" not in studio.status.value and "load:" in studio.status.value


def test_escape_cancels_a_drag_without_an_undo_step(pair, model):
    front, _ = pair
    before, steps = model.document, model.can_undo
    key(front, "v")  # the edit tool
    front.handle_event({"event": "mouse_down", "x": TORSO_1[0], "y": TORSO_1[1]})
    front.handle_event({"event": "mouse_move", "x": TORSO_1[0] + 30.0, "y": TORSO_1[1]})
    assert model.document is not before  # the vertex follows the pointer during the drag
    key(front, "Escape")
    front.handle_event({"event": "mouse_up", "x": TORSO_1[0] + 30.0, "y": TORSO_1[1]})
    assert model.document is before and model.can_undo == steps
    model.select("arm_r")
    front.perform("edge")
    front.handle_event({"event": "mouse_down", "x": 200.0, "y": 200.0})
    front.handle_event({"event": "mouse_move", "x": 190.0, "y": 230.0})
    key(front, "Escape")
    front.handle_event({"event": "mouse_up", "x": 180.0, "y": 260.0})
    assert model.strokes("arm_r") == [] and model.document is before


def test_strokes_are_picked_by_the_curve_they_are_drawn_as(pair, model):
    front, _ = pair
    stroke = model.add_stroke("torso", "addition", "front", [[200.0, 200.0], [260.0, 210.0], [200.0, 320.0]])
    front.state.render_mode = "curves"
    curve = front._line(model.stroke(stroke).points)
    segments = model.stroke(stroke).points
    far = max(curve, key=lambda p: min(np.hypot(*(p - q)) for q in np.linspace(segments[1], segments[2], 200)))
    assert min(np.hypot(*(far - q)) for q in np.linspace(segments[1], segments[2], 200)) > 2 * THEME.pick_radius
    key(front, "x")
    click(front, *front.to_canvas(*far))
    assert model.strokes("torso") == []


def test_a_click_off_the_drawing_is_ignored_with_a_notice(pair, model):
    front, _ = pair
    key(front, "-")
    key(front, "-")
    cx, cy = front.to_canvas(-150.0, -150.0)
    click(front, cx, cy)
    assert front.state.pending is None and "off the front drawing (560 x 560 pixels)" in front.state.message
    cx, cy = front.to_canvas(-1.0, 100.0)  # just outside the border: on it
    click(front, cx, cy)
    assert front.state.pending.points == ((0.0, pytest.approx(100.0)),)


def test_export_without_parts_says_so(studio, model):
    with model.hold():
        for name in list(model.document.part_names):
            model.remove_part(name)
    studio._offer_download()
    assert studio.download.value == "" and "no parts to export" in studio.status.value
    with pytest.raises(ValueError, match="export: the model has no parts"):
        studio.export("glb")


def test_the_preview_is_framed_again_when_the_views_change(studio, model):
    distance = studio.preview.camera.position[2]
    scale = model.document.views["front"].pixels_per_unit
    assert model.set_calibration(pixels_per_unit=scale / 10)  # ten times taller in world units
    assert studio.preview.camera.position[2] == pytest.approx(10 * distance, rel=0.05)


def test_fit_reaches_every_shown_canvas_and_toolbar_actions_a_shown_one(studio):
    key(studio.front, "+")
    key(studio.side, "+")
    studio.perform("zoom_reset")
    assert studio.front.zoom == studio.side.zoom == pytest.approx(1.0, rel=0.01)
    studio.side.canvas._handle_custom_msg({"event": "mouse_down", "x": 5.0, "y": 5.0}, [])
    key(studio.front, "1")  # V1: the side canvas is hidden
    studio.perform("zoom_in")
    assert studio.front.zoom > 1.0


def test_load_of_a_file_whose_drawings_lie_outside_its_folder_needs_the_box_ticked(studio, model, tmp_path):
    drawings = tmp_path / "drawings"
    drawings.mkdir()
    data = model.document.to_dict()
    for view in ("front", "side"):
        cv2.imwrite(str(drawings / f"{view}.png"), model.document.views[view].pixels[:, :, ::-1])
        data["views"][view]["image"] = f"../drawings/{view}.png"
    (tmp_path / "docs").mkdir()
    path = tmp_path / "docs" / "doc.json"
    path.write_text(json.dumps(data))
    model.remove_part("torso")
    studio.path.value = str(path)
    assert not studio.load()
    assert "leaves the document's folder; tick 'Images outside its folder' to allow it" in studio.state.message
    assert "allow_outside" not in studio.state.message and "torso" not in model.document.part_names
    studio.allow_outside.value = True
    assert studio.load() and "loaded" in studio.state.message
    assert "torso" in model.document.part_names
    written = cv2.imread(str(drawings / "side.png"), cv2.IMREAD_COLOR)[:, :, ::-1]
    np.testing.assert_array_equal(model.document.views["side"].pixels, written)
