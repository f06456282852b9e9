"""The studio of ``notebooks/01_quickstart.ipynb`` as a browser test sees it: its canvases, its preview, its kernel."""

from __future__ import annotations

import time

import numpy as np
from browser_harness import TIMEOUT, Lab, foreground

QUICKSTART = "01_quickstart.ipynb"
#: the front and side drawing canvases (in this order) and the 3D preview's WebGL canvas
CANVASES = ".ortho-studio .ortho-view canvas.ortho-canvas"
WEBGL = ".ortho-studio .ortho-preview canvas"
#: a canvas shows the drawing when this share of its pixels is ink (the sample's lines cover ~3 %)
MIN_INK = 0.01
#: the preview shows the mesh when this share of its pixels differs from the background (Pip covers ~20 %)
MIN_MESH = 0.05


class StudioPage:
    """Drive the quickstart's ``studio`` through a :class:`Lab` tab (JupyterLab, Notebook 7 or Voila).

    Opening runs the notebook (not in Voila, which runs it itself) and waits until both canvases show the
    drawing and the preview shows a mesh; the kernel must hold the studio in a variable named ``studio``.
    """

    def __init__(self, lab: Lab, ui: str = "lab", path: str = QUICKSTART):
        self.lab = lab
        lab.open(path, ui=ui)
        if ui in ("lab", "notebook"):
            lab.run_all()
        self.page = lab.page
        self._locate()

    def _locate(self) -> None:
        scope = self.page if self.lab.ui in ("voila", "app") else self.lab.panel
        self.canvas = {"front": scope.locator(CANVASES).nth(0), "side": scope.locator(CANVASES).nth(1)}
        self.webgl = scope.locator(WEBGL).first
        self.webgl.wait_for()
        self.wait_drawn()

    def reload(self) -> None:
        """Reload the page (the kernel and its widgets live on) and wait until the studio is drawn again."""
        self.page.reload()
        self._locate()

    # -- what the page shows ---------------------------------------------------------------------------
    def ink(self, view: str) -> float:
        """The share of ``view``'s canvas pixels that are ink (read with ``getImageData`` in the page)."""
        counts = self.lab.canvas_ink(self.canvas[view])
        return counts["ink"] / (counts["width"] * counts["height"])

    def preview(self, step: str) -> np.ndarray:
        """The WebGL preview as an (h, w, 3) uint8 image, saved as ``<step>.png``."""
        return self.lab.element_pixels(self.webgl, step)

    def wait_drawn(self, timeout: float = TIMEOUT) -> None:
        """Wait until both canvases show their drawing and the preview shows a mesh."""
        deadline = time.monotonic() + timeout
        while True:
            ink = {view: self.ink(view) for view in self.canvas}
            image = self.preview("preview-latest")
            mesh = foreground(image) / _area(image)
            if min(ink.values()) > MIN_INK and mesh > MIN_MESH:
                return
            if time.monotonic() > deadline:
                raise AssertionError(f"studio not drawn after {timeout} s: ink {ink}, mesh {mesh:.3f}")
            self.page.wait_for_timeout(250)

    def wait_preview_change(self, before: np.ndarray, step: str, *, min_pixels: int = 200) -> np.ndarray:
        """Wait until the preview differs from ``before`` in at least ``min_pixels`` pixels; returns it."""
        deadline = time.monotonic() + 20
        while True:
            after = self.preview(step)
            changed = changed_pixels(before, after)
            if changed >= min_pixels:
                return after
            if time.monotonic() > deadline:
                raise AssertionError(f"the 3D preview did not change ({changed} pixels) for {step}")
            self.page.wait_for_timeout(200)

    # -- where things are ----------------------------------------------------------------------------------
    def page_point(self, view: str, x: float, y: float) -> tuple[float, float]:
        """The page position (CSS pixels) of the image pixel ``(x, y)`` of ``view``, through the canvas's zoom."""
        cx, cy = self.lab.kernel_eval(f"studio.{view}.to_canvas({float(x)}, {float(y)})")
        width, height, box = self.canvas[view].evaluate(
            "c => { const r = c.getBoundingClientRect(); return [c.width, c.height, [r.x, r.y, r.width, r.height]]; }"
        )
        return box[0] + cx * box[2] / width, box[1] + cy * box[3] / height

    def css_pixel(self, view: str) -> float:
        """How many image pixels of ``view`` one CSS pixel spans (mouse events land on whole CSS pixels)."""
        zoom = self.lab.kernel_eval(f"studio.{view}.zoom")
        width, css_width = self.canvas[view].evaluate("c => [c.width, c.getBoundingClientRect().width]")
        return width / css_width / zoom

    def click(self, view: str, x: float, y: float) -> None:
        """Click the image pixel ``(x, y)`` of ``view``."""
        self.page.mouse.click(*self.page_point(view, x, y))

    def drag(self, view: str, start, end, steps: int = 6) -> None:
        """Drag from image pixel ``start`` to ``end`` of ``view``."""
        self.page.mouse.move(*self.page_point(view, *start))
        self.page.mouse.down()
        self.page.mouse.move(*self.page_point(view, *end), steps=steps)
        self.page.mouse.up()

    def focus(self, view: str = "front") -> None:
        """Give ``view``'s canvas the keyboard focus the way a user does (a click), without drawing: Escape drops
        the key point the click added."""
        box = self.canvas[view].bounding_box()
        self.page.mouse.click(box["x"] + 5, box["y"] + 5)
        self.page.keyboard.press("Escape")
        self.wait("studio.state.pending is None", lambda pending: pending)

    def wait(self, expression: str, predicate, timeout: float = 30):
        """Wait until ``predicate(value of expression in the kernel)`` holds; returns the value."""
        return self.lab.wait_kernel(expression, predicate, timeout=timeout)


def mesh_inside(image: np.ndarray, *, border: int = 2) -> bool:
    """True when no foreground pixel of an (h, w, 3) preview touches its ``border``-pixel frame (nothing cut).

    Uniform rows and columns at the edges (a sub-pixel sliver of the page under the element) are trimmed first.
    """
    ink = np.abs(image.astype(int) - image[0, 0].astype(int)).max(axis=2) > 12
    bottom, right = ink.shape
    while bottom > 0 and ink[bottom - 1].all() and (image[bottom - 1] == image[bottom - 1, 0]).all():
        bottom -= 1
    while right > 0 and ink[:bottom, right - 1].all() and (image[:bottom, right - 1] == image[0, right - 1]).all():
        right -= 1
    ink = ink[:bottom, :right]
    frame = np.ones(ink.shape, bool)
    frame[border:-border, border:-border] = False
    return not bool((ink & frame).any())


def changed_pixels(before: np.ndarray, after: np.ndarray, *, tolerance: int = 24) -> int:
    """Pixels that differ by more than ``tolerance`` in some channel between two same-size images."""
    if before.shape != after.shape:
        return int(before.shape[0] * before.shape[1])
    return int((np.abs(before.astype(int) - after.astype(int)).max(axis=2) > tolerance).sum())


def _area(image: np.ndarray) -> int:
    return int(image.shape[0] * image.shape[1])
