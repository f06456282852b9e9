"""The harness itself, on a small notebook: an ipycanvas drawing and a pythreejs mesh in JupyterLab."""

from __future__ import annotations

from pathlib import Path

from browser_harness import foreground

NOTEBOOKS = Path(__file__).parent / "notebooks"


def test_canvas_and_webgl_render_and_clicks_reach_the_kernel(lab):
    path = lab.add_notebook(NOTEBOOKS / "harness.ipynb", "browser-tests/harness.ipynb")
    lab.open(path)
    lab.shot("01-opened")
    lab.run_all()
    lab.wait_output("HARNESS-READY")
    canvas = lab.panel.locator("canvas.harness-canvas").first
    webgl = lab.panel.locator(".harness-renderer canvas").first
    canvas.wait_for()
    webgl.wait_for()
    lab.page.wait_for_timeout(500)  # one more frame for WebGL
    lab.shot("02-ran")

    # the 2D canvas, read in the page: the blue rectangle and the black line are there
    ink = lab.canvas_ink(canvas)
    assert (ink["width"], ink["height"]) == (320, 240)
    assert ink["ink"] > 140 * 90 * 0.9, ink

    # the WebGL canvas, from an element screenshot: the red triangle covers part of the white background
    pixels = lab.element_pixels(webgl, "03-webgl")
    assert foreground(pixels) > 0.05 * pixels.shape[0] * pixels.shape[1]

    # a click reaches on_mouse_down in the kernel, in canvas pixels
    box = canvas.bounding_box()
    canvas.click(position={"x": 100, "y": 70})
    clicks = lab.wait_kernel("clicks", lambda value: len(value) == 1)
    assert abs(clicks[0][0] - 100 * 320 / box["width"]) <= 1.5
    assert abs(clicks[0][1] - 70 * 240 / box["height"]) <= 1.5
    lab.shot("04-clicked")
