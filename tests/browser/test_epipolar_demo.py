"""Notebook 03's teaching demo in a real browser: a slider moves the point in both drawings and in 3D."""

from __future__ import annotations

from browser_harness import foreground
from studio_page import changed_pixels

NOTEBOOK = "03_epipolar_geometry.ipynb"


def test_the_front_x_slider_moves_the_3d_point(lab):
    lab.open(NOTEBOOK)
    lab.run_all()
    lab.wait_output("3D point X")
    lab.wait_idle_after_run()
    demo = lab.panel.locator(".widget-vbox", has=lab.page.locator(".noUi-handle")).first
    drawing = demo.locator("canvas").first
    webgl = demo.locator(".jupyter-threejs canvas").first
    webgl.wait_for()
    lab.page.wait_for_timeout(500)
    ink = lab.canvas_ink(drawing)
    assert ink["ink"] > 0.01 * ink["width"] * ink["height"], "the drawings are not shown"
    before = lab.element_pixels(webgl, "01-preview")
    assert foreground(before) > 0.05 * before.shape[0] * before.shape[1], "the preview is empty"
    lab.shot("01-demo", demo)
    start = lab.kernel_eval("sliders['front_x'].value")
    y_and_z = lab.kernel_eval("readout.value").split("Y =")[1]

    # the keyboard drives the slider as a user would: its handle, then the arrow keys
    demo.locator(".noUi-handle").first.click()
    for _ in range(30):
        lab.page.keyboard.press("ArrowRight")
    moved = lab.wait_kernel("sliders['front_x'].value", lambda value: value >= start + 20)
    x = lab.kernel_eval(f"float(cameras.front.pixels_to_plane([[{moved}, 0]])[0, 0])")
    readout = lab.wait_kernel("readout.value", lambda text: f"X = {x:+.3f}" in text)
    assert readout.split("Y =")[1] == y_and_z  # only X moves with the front column
    changed = 0
    for _ in range(50):
        changed = changed_pixels(before, lab.element_pixels(webgl, "02-preview-moved"))
        if changed > 50:
            break
        lab.page.wait_for_timeout(100)
    assert changed > 50, "the 3D point did not move in the preview"
    lab.shot("02-demo-moved", demo)
