"""The studio as a Voila app: the quickstart rendered by Voila, and ``ortho-widgets studio`` (issue 5)."""

from __future__ import annotations

import numpy as np
from browser_harness import foreground
from studio_page import MIN_INK, MIN_MESH, StudioPage, mesh_inside

PENDING = "studio.state.pending and studio.state.pending.points"


def _check_drawn_and_clickable(lab, studio: StudioPage) -> None:
    lab.shot("01-page")
    for view in ("front", "side"):
        assert studio.ink(view) > MIN_INK, f"the {view} canvas is blank"
    mesh = studio.preview("02-preview")
    assert foreground(mesh) > MIN_MESH * mesh.shape[0] * mesh.shape[1]
    assert mesh_inside(mesh), "the camera does not frame the whole character"
    # a click in alignment mode reaches the kernel as a key point at the clicked pixel
    height, width = lab.kernel_eval("studio.model.document.views['front'].shape")
    target = (width * 0.85, height * 0.2)
    studio.click("front", *target)
    points = studio.wait(PENDING, lambda points: points and len(points) == 1)
    assert np.allclose(points[0], target, atol=studio.css_pixel("front"))
    lab.shot("03-clicked")
    # keys work without a notebook around: Escape drops the stroke
    lab.page.keyboard.press("Escape")
    studio.wait("studio.state.pending", lambda pending: pending is None)


def test_quickstart_as_a_voila_page(lab):
    _check_drawn_and_clickable(lab, StudioPage(lab, "voila"))


def test_ortho_widgets_studio_starts_voila_on_the_studio(app_tab):
    studio = StudioPage(app_tab, "app", path="")
    assert app_tab.page.locator(".cm-editor, .jp-InputArea-editor").count() == 0  # no code in sight
    _check_drawn_and_clickable(app_tab, studio)
