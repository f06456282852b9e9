"""The quickstart notebook's studio in a real browser: drawing, annotating, editing, undoing, and its shortcuts
kept away from the notebook (issue 5). Screenshots of each step: ``test-artifacts/browser/<test>/``."""

from __future__ import annotations

import numpy as np
import pytest
from browser_harness import foreground
from studio_page import MIN_INK, MIN_MESH, StudioPage, changed_pixels, mesh_inside

#: the key points of the stroke being clicked, or None
PENDING = "studio.state.pending and studio.state.pending.points"


@pytest.mark.parametrize("ui", ["lab", "notebook"])
def test_both_canvases_show_the_drawing_and_the_preview_shows_the_mesh(lab, ui):
    studio = StudioPage(lab, ui)
    lab.shot("01-studio")
    for view in ("front", "side"):
        assert studio.ink(view) > MIN_INK, view
        lab.shot(f"02-{view}", studio.canvas[view])
    mesh = studio.preview("03-preview")
    assert foreground(mesh) > MIN_MESH * mesh.shape[0] * mesh.shape[1]
    assert mesh_inside(mesh), "the camera does not frame the whole character"


def test_clicks_add_key_points_enter_makes_a_part_drag_rerenders_and_z_undoes(lab):
    studio = StudioPage(lab)
    # take the left arm away from code, so the part the clicks make shows in the preview
    arm = lab.kernel_eval(
        "studio.model.document.part('arm_l').alignment['front'].tolist()",
    )
    before = studio.preview("00-before")
    lab.kernel_eval("studio.model.remove_part('arm_l')")
    studio.wait("studio.model.document.part_names", lambda names: "arm_l" not in names)
    without_arm = studio.wait_preview_change(before, "01-without-arm")
    lab.shot("01-without-arm-page")

    # alignment mode: each click adds a key point at the clicked pixel
    assert lab.kernel_eval("studio.model.tool") == "alignment"
    tolerance = studio.css_pixel("front")
    for count, (x, y) in enumerate(arm, start=1):
        studio.click("front", x, y)
        pending = studio.wait(PENDING, lambda points, count=count: points and len(points) == count)
        assert np.allclose(pending[-1], (x, y), atol=tolerance), (pending[-1], (x, y))
    lab.shot("02-key-points")

    # Enter ends the stroke: a new part, and the preview shows it
    lab.page.keyboard.press("Enter")
    names = studio.wait("studio.model.document.part_names", lambda names: len(names) == 8)
    new = names[-1]
    assert lab.kernel_eval("studio.state.pending") is None
    with_arm = studio.wait_preview_change(without_arm, "03-new-part")
    lab.shot("03-new-part-page")

    # the edit tool (V): drag the new part's elbow; the preview re-renders; Z undoes the drag
    lab.page.keyboard.press("v")
    studio.wait("studio.model.tool", lambda tool: tool == "edit")
    elbow = lab.kernel_eval(f"studio.model.document.part({new!r}).alignment['front'][1].tolist()")
    studio.drag("front", elbow, (elbow[0] + 40, elbow[1]))
    moved = studio.wait(
        f"studio.model.document.part({new!r}).alignment['front'][1].tolist()",
        lambda point: abs(point[0] - elbow[0] - 40) <= tolerance,
    )
    assert abs(moved[1] - elbow[1]) < 1e-6  # the epipolar lock keeps the row
    dragged = studio.wait_preview_change(with_arm, "04-dragged")
    lab.shot("04-dragged-page")
    lab.page.keyboard.press("z")
    studio.wait(
        f"studio.model.document.part({new!r}).alignment['front'][1].tolist()",
        lambda point: np.allclose(point, elbow, atol=1e-6),
    )
    undone = studio.wait_preview_change(dragged, "05-undone")
    assert changed_pixels(with_arm, undone) < changed_pixels(with_arm, dragged)
    lab.shot("05-undone-page")


#: each shortcut, the kernel expression that shows it acted, and the value expected after it
SHORTCUTS = [
    ("b", "studio.model.tool", "addition"),
    ("e", "studio.model.tool", "erosion"),
    ("Delete", "'head' in studio.model.document.part_names", False),
    ("z", "'head' in studio.model.document.part_names", True),
    ("y", "'head' in studio.model.document.part_names", False),
    ("s", "len(__import__('json').loads(open(studio.path.value).read())['parts'])", 7),
    ("z", "len(studio.model.document.parts)", 8),
    ("l", "len(studio.model.document.parts)", 7),
]


@pytest.mark.parametrize("ui", ["lab", "notebook"])
def test_single_key_shortcuts_act_in_the_studio_and_leave_the_notebook_untouched(lab, ui):
    studio = StudioPage(lab, ui)
    lab.kernel_eval("studio.model.select('head')", setup="import os; studio.path.value = 'shortcuts-test.json'")
    studio.focus("front")
    before = lab.notebook_state()
    lab.shot("00-focused")
    for step, (key, expression, expected) in enumerate(SHORTCUTS, start=1):
        lab.page.keyboard.press(key)
        studio.wait(expression, lambda value, expected=expected: value == expected)
        assert lab.notebook_state() == before, f"{key} changed the notebook"
        lab.shot(f"{step:02d}-{key}")
    assert lab.page.evaluate("() => document.activeElement.classList.contains('ortho-canvas')")


def test_the_studio_comes_back_after_a_page_reload(lab):
    # a copy: the saved outputs must not reach the other tests' quickstart
    path = lab.add_notebook(lab.server.root / "01_quickstart.ipynb", "browser-tests/reload.ipynb")
    studio = StudioPage(lab, path=path)
    lab.command("docmanager:save")
    lab.page.wait_for_function("() => !window.jupyterapp.shell.currentWidget.context.model.dirty")
    studio.reload()  # waits until both canvases show the drawing and the preview the mesh
    lab.shot("01-reloaded")
    height, width = lab.kernel_eval("studio.model.document.views['front'].shape")
    studio.click("front", width * 0.85, height * 0.2)
    studio.wait(PENDING, lambda points: points and len(points) == 1)
    lab.shot("02-clicked-after-reload")
