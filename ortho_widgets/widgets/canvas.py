"""ViewCanvas: one view's drawing on ipycanvas ``MultiCanvas`` layers, and the annotation tools that act on it.

Layers, bottom to top: the drawing (and its detected edges), the reprojected silhouette of the current mesh,
the annotations, and an overlay with the epipolar guides, the cursor and the stroke being drawn. Each layer is
drawn from a list of :class:`Shape` (:meth:`ViewCanvas.scene`) computed from the model and the shared
:class:`~ortho_widgets.widgets.state.UIState`, so a redraw is complete (a page reload or Voila replays it,
see :meth:`ViewCanvas.redraw`) and tests can read what is drawn without a browser.

Every front-end message goes through :meth:`ViewCanvas.handle_event`, e.g. ``{"event": "mouse_down", "x": 3,
"y": 4}`` in canvas pixels. Points are pixels of the view's image: x right, y down, origin at the top-left
corner; the canvas shows them through a zoom and an offset (``canvas = zoom * image + offset``).
"""

from __future__ import annotations

import asyncio
import time
from dataclasses import dataclass, field

import cv2
import ipycanvas
import numpy as np
from ipycanvas import MultiCanvas, hold_canvas
from ipywidgets import HTML, CallbackDispatcher, Image, Layout, VBox

from ..document import MARK_WIDTH
from ..geometry.curves import SkeletonCurve, remove_coincident
from ..geometry.edges import edges_for
from .keys import CLICK_TOOLS, DRAG_TOOLS, TOOLS, action_for
from .state import Pending, UIState
from .theme import THEME, Theme

#: the layers of a canvas, bottom to top
LAYERS = ("drawing", "outline", "annotations", "overlay")
#: the largest canvas side in pixels; larger drawings start zoomed out
MAX_CANVAS_PX = 640
#: two clicks closer in time (seconds) and within the pick radius are a double click (ends a stroke)
DOUBLE_CLICK_S = 0.4
#: a drag must leave this many screen pixels between recorded mark points
MARK_STEP_PX = 2.0
#: zoom factor of one zoom action and of 100 units of wheel delta
ZOOM_STEP = 1.25
#: the canvas fraction one pan action moves
PAN_STEP = 0.1
#: points of a curve drawn per key-point segment ("curves" rendering)
CURVE_DENSITY = 16
#: seconds a redraw waits when a kernel's event loop runs: the requests of a burst of events (a drag's moves,
#: a release and its new meshes) go as one redraw per layer, and the 3D preview's update leaves the kernel first
REDRAW_DELAY_S = 0.02
#: fractional bits of the triangle corners the outline's rasteriser gets
_SUBPIXEL_BITS = 4


@dataclass(frozen=True, eq=False)
class Shape:
    """One thing drawn on a layer.

    Attributes
    ----------
    tag : what it is, e.g. ``"alignment:torso"``, ``"addition:addition-3"``, ``"guide:cursor"``, ``"outline"``
    kind : ``"line"`` (open polyline), ``"polygons"`` (closed, ``counts`` points each), ``"dots"`` (filled
        circles), ``"rings"`` (stroked circles) or ``"image"`` (``image`` drawn at the origin)
    points : (n, 2) float, pixels of the view's image
    colour : CSS colour
    width : line width or dot radius in screen pixels (image pixels with ``image_px``)
    dash : screen-pixel dash pattern, () for solid lines
    alpha : opacity
    counts : points per polygon of a ``"polygons"`` shape
    image_px : ``width`` is in image pixels (a mark's brush), so it scales with the zoom
    image : the ``ipywidgets.Image`` of an ``"image"`` shape
    """

    tag: str
    kind: str
    points: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    colour: str = "black"
    width: float = 2.0
    dash: tuple = ()
    alpha: float = 1.0
    counts: tuple = ()
    image_px: bool = False
    image: object = None


@dataclass
class _Drag:
    """A drag in progress: what it moves and where it started (canvas and image pixels)."""

    what: str  # "pan", "mark", "key point" or "stroke point"
    start_canvas: tuple
    start_offset: tuple = (0.0, 0.0)
    points: list = field(default_factory=list)
    part: str | None = None
    stroke: str | None = None
    index: int = 0
    row: float = 0.0
    hold: object = None


class ViewCanvas(VBox):
    """The drawing canvas of one view, with its tools.

    Parameters
    ----------
    model : :class:`ortho_widgets.model.Model`
    view : ``"front"`` or ``"side"``
    state : the :class:`UIState` shared with the other canvas and the toolbar (a new one by default)
    theme : colours and sizes
    clock : seconds, for double clicks (``time.monotonic``)

    Actions a canvas cannot do itself (``"save"``, ``"load"``) go to the callbacks of :meth:`on_action`.
    """

    def __init__(
        self, model, view: str, *, state: UIState | None = None, theme: Theme = THEME, clock=time.monotonic, **kwargs
    ) -> None:
        if view not in ("front", "side"):
            raise ValueError(f"view: expected 'front' or 'side', got {view!r}")
        self.model = model
        self.view = view
        self.state = UIState() if state is None else state
        self.theme = theme
        self._clock = clock
        self._action_callbacks = CallbackDispatcher()
        self._drag: _Drag | None = None
        self._last_click = (-np.inf, None)  # (time, (x, y) image pixels)
        self._last_canvas_xy = None
        self._deferred: set | None = None
        self._scheduled: set = set()  # layers waiting for the redraw timer
        self._timer = None  # the event loop's handle of that timer
        self._images: dict = {}  # "drawing" / "edges" -> (pixels array, Image widget)
        self._silhouettes: dict = {}  # part name -> (mesh, camera, mask, (points, counts))
        self._drawn: dict = {}  # layer -> (zoom, offset, shapes) last sent, so an unchanged layer is not resent
        height, width = self._image_shape()
        scale = min(1.0, MAX_CANVAS_PX / max(height, width))
        size = (max(1, round(width * scale)), max(1, round(height * scale)))
        self.canvas = MultiCanvas(
            len(LAYERS), width=size[0], height=size[1], layout=Layout(width=f"{size[0]}px", height="auto")
        )
        self.canvas.add_class("ortho-canvas")
        self.layers = dict(zip(LAYERS, (self.canvas[i] for i in range(len(LAYERS))), strict=True))
        self.zoom, self.offset = 1.0, (0.0, 0.0)
        self._fit()
        self.title = HTML(self._title())
        super().__init__([self.title, self.canvas], **kwargs)
        self.add_class("ortho-view")
        self.canvas.on_msg(lambda _, content, buffers: self.handle_event(content))
        for name, layer in self.layers.items():
            layer.on_client_ready(lambda name=name: self._client_ready(name))
        model.observe(self._document_changed, names="document")
        model.observe(self._parts_changed, names="parts")
        model.observe(lambda _: self.request("annotations", "overlay"), names=["selection", "selected_stroke"])
        model.observe(self._tool_changed, names="tool")
        self.state.observe(lambda _: self.request("drawing"), names="show_edges")
        self.state.observe(lambda _: self.request("outline"), names="show_outline")
        self.state.observe(lambda _: self.request("outline", "annotations"), names=["selected_only", "render_mode"])
        self.state.observe(lambda _: self.request("overlay"), names=["cursor", "focus", "pending"])
        self._last_views = dict(model.document.views)
        self.redraw()

    # -- the front end --------------------------------------------------------------------------------
    def handle_event(self, content: dict) -> None:
        """Act on one message of the front end (ipycanvas's event dict), then redraw what changed, once.

        ``content`` : ``{"event": "mouse_down" | "mouse_move" | "mouse_up" | "mouse_out", "x": float,
        "y": float}`` in canvas pixels; ``{"event": "mouse_wheel", "x": dx, "y": dy}``;
        ``{"event": "key_down", "key": str, "shift_key": bool, "ctrl_key": bool, "meta_key": bool}``;
        ``{"event": "client_ready"}``. Other messages are ignored.
        """
        event = content.get("event")
        outer = self._deferred is None
        if outer:
            self._deferred = set()
        try:
            if event in ("mouse_down", "mouse_move", "mouse_up", "mouse_out"):
                if event == "mouse_down":
                    self.begin_action()
                getattr(self, f"_{event}")(float(content["x"]), float(content["y"]))
            elif event == "mouse_wheel":
                self._wheel(float(content.get("y", 0.0)))
            elif event == "key_down":
                action = action_for(
                    content.get("key", ""),
                    bool(content.get("shift_key")),
                    bool(content.get("ctrl_key")),
                    bool(content.get("meta_key")),
                )
                if action is not None:
                    self.perform(action)
            elif event == "client_ready":
                self._client_ready(*LAYERS)
        finally:
            if outer:
                layers, self._deferred = self._deferred, None
                self._schedule(layers)

    def on_action(self, callback, remove: bool = False) -> None:
        """Register ``callback(action: str)`` for the actions this canvas passes on (``"save"``, ``"load"``)."""
        self._action_callbacks.register_callback(callback, remove=remove)

    # -- actions --------------------------------------------------------------------------------------
    def begin_action(self) -> None:
        """A new user action starts: the notice and the error the last one left are dropped from the status."""
        self.state.message = ""
        if self.model.error:
            self.model.dismiss_error()

    def perform(self, action: str) -> None:
        """Do ``action`` (a name of :data:`ortho_widgets.widgets.keys.ACTIONS`), from a key or a button."""
        model, state = self.model, self.state
        self.begin_action()
        if action == "cancel" and self._drag is not None:
            self._cancel_drag()
            return
        if self._drag is not None and not action.startswith(("zoom_", "pan_")):
            self._release()  # an action during a drag ends the drag first (undo cannot run inside its hold)
        if action in TOOLS:
            self._end_pending()
            if action == "pan":
                state.pan = True
            else:
                state.pan = False
                model.tool = action
        elif action == "undo":
            if state.pending is not None and state.pending.points:
                fewer = state.pending.dropping_last()
                state.pending = fewer if fewer.points else None
            else:
                model.undo()
        elif action == "redo":
            model.redo()
        elif action == "delete":
            self._delete()
        elif action == "finish":
            self.finish()
        elif action == "cancel":
            state.pending = None
        elif action == "relocate":
            if model.selected_stroke is not None:
                model.relocate(model.selected_stroke)
            else:
                state.message = "relocate: select an addition, erosion or mark stroke first (edit tool)"
        elif action == "mirror":
            if model.selection is not None:
                model.mirror_part(model.selection)
            else:
                state.message = "mirror: select a part first"
        elif action == "lock":
            model.lock = not model.lock
        elif action.startswith("view:"):
            state.view_mode = action.removeprefix("view:")
        elif action.startswith(("zoom_", "pan_")):
            self._navigate(action)
        elif self._action_callbacks.callbacks:
            self._action_callbacks(action)
        else:
            state.message = f"{action}: not available here (use the Studio)"

    def finish(self) -> bool:
        """End the stroke being drawn: a new part for an alignment stroke, else a stroke of the selected part.

        Returns True when the model took it. A stroke the model rejects stays pending (``Model.error`` says
        why), so it can be fixed or dropped with Escape.
        """
        pending = self.state.pending
        if pending is None or not pending.points:
            return False
        if len(pending.points) < 2:
            self.state.message = f"{pending.kind} stroke: click at least 2 points before ending it"
            return False
        points = np.array(pending.points)
        if pending.kind == "alignment":
            done = self.model.add_part(None, **{pending.view: points}) is not None
        elif self.model.selection is None:
            self.state.message = f"{pending.kind} stroke: select the part it belongs to first"
            return False
        else:
            done = self.model.add_stroke(self.model.selection, pending.kind, pending.view, points) is not None
        if done:
            self.state.pending = None
            self.state.message = ""
        return done

    def _end_pending(self) -> None:
        """A tool change ends the stroke being drawn if it has enough points, and drops it otherwise."""
        pending = self.state.pending
        if pending is not None and not (len(pending.points) >= 2 and self.finish()):
            self.state.pending = None

    def _delete(self) -> None:
        model, state = self.model, self.state
        if state.pending is not None:
            state.pending = None
        elif model.selected_stroke is not None:
            model.remove_stroke(model.selected_stroke)
        elif model.selection is not None:
            state.focus = None
            model.remove_part(model.selection)
        else:
            state.message = "delete: nothing is selected"

    # -- mouse ----------------------------------------------------------------------------------------
    def _mouse_down(self, cx: float, cy: float) -> None:
        x, y = self.to_image(cx, cy)
        self._last_canvas_xy = (cx, cy)
        self.state.cursor = (self.view, x, y)
        tool = self.model.tool
        if not self.state.pan and tool in CLICK_TOOLS + DRAG_TOOLS and not self._near_image(x, y):
            height, width = self._image_shape()
            self.state.message = (
                f"{tool}: ({x:.0f}, {y:.0f}) is off the {self.view} drawing ({width} x {height} pixels); "
                "click on the drawing"
            )
            return
        if self.state.pan:
            self._drag = _Drag("pan", (cx, cy), self.offset)
        elif tool in CLICK_TOOLS:
            self._click_point(tool, *self._inside(x, y))
        elif tool in DRAG_TOOLS:
            self._drag = _Drag("mark", (cx, cy), points=[self._inside(x, y)])
        elif tool == "edit":
            self._grab(x, y, cx, cy)
        elif tool == "eraser":
            self._erase(x, y)

    def _mouse_move(self, cx: float, cy: float) -> None:
        x, y = self.to_image(cx, cy)
        self._last_canvas_xy = (cx, cy)
        self.state.cursor = (self.view, x, y)
        drag = self._drag
        if drag is None:
            return
        if drag.what == "pan":
            self.offset = (
                drag.start_offset[0] + cx - drag.start_canvas[0],
                drag.start_offset[1] + cy - drag.start_canvas[1],
            )
            self.request(*LAYERS)
        elif drag.what == "mark":
            last = np.array(drag.points[-1])
            if np.hypot(*(np.array(self._inside(x, y)) - last)) * self.zoom >= MARK_STEP_PX:
                drag.points.append(self._inside(x, y))
                self.request("overlay")
        else:
            self._move_grabbed(drag, *self._inside(x, y))

    def _mouse_up(self, cx: float, cy: float) -> None:
        if self._drag is not None and self._drag.what != "pan":
            self._mouse_move(cx, cy)
        self._release()

    def _mouse_out(self, cx: float, cy: float) -> None:
        self._release()
        self.state.cursor = None

    def _release(self) -> None:
        """End the drag in progress: a mark becomes a stroke, a moved vertex settles (one undo step)."""
        drag, self._drag = self._drag, None
        if drag is None:
            return
        if drag.what == "mark" and len(drag.points) >= 2:
            if self.model.selection is None:
                self.state.message = f"{self.model.tool} mark: select the part it belongs to first"
            else:
                self.model.add_stroke(self.model.selection, self.model.tool, self.view, np.array(drag.points))
        elif drag.hold is not None:
            drag.hold.__exit__(None, None, None)
        self.request("overlay")

    def _cancel_drag(self) -> None:
        """Escape during a drag: a mark is dropped, a moved vertex goes back (no undo step)."""
        drag, self._drag = self._drag, None
        if drag.hold is not None:
            self.model.discard_held()
            drag.hold.__exit__(None, None, None)
        self.request("overlay")

    def _wheel(self, delta_y: float) -> None:
        centre = self._last_canvas_xy or (self.canvas.width / 2, self.canvas.height / 2)
        self.zoom_at(ZOOM_STEP ** (-delta_y / 100.0), *centre)

    def _click_point(self, tool: str, x: float, y: float) -> None:
        """Add a key point to the stroke being clicked, or end it on a double click."""
        now = self._clock()
        pending = self.state.pending
        last_time, last_xy = self._last_click
        self._last_click = (now, (x, y))
        if (
            pending is not None
            and pending.view == self.view
            and pending.kind == tool
            and pending.points
            and now - last_time < DOUBLE_CLICK_S
            and last_xy is not None
            and np.hypot(x - last_xy[0], y - last_xy[1]) * self.zoom <= self.theme.pick_radius
        ):
            self.finish()
            return
        if pending is None or pending.view != self.view or pending.kind != tool:
            self._end_pending()
            pending = Pending(self.view, tool)
        self.state.pending = pending.adding(x, y)

    def _grab(self, x: float, y: float, cx: float, cy: float) -> None:
        """Edit tool: grab the nearest visible vertex, or else select the stroke or part under the cursor."""
        hit = self._pick_vertex(x, y)
        model = self.model
        if hit is not None:
            kind, owner, index, (vx, vy) = hit
            if kind == "key point":
                model.select(owner)
                self.state.focus = (owner, index)
                self._drag = _Drag("key point", (cx, cy), part=owner, index=index, row=vy)
            else:
                model.select(stroke=owner)
                self._drag = _Drag("stroke point", (cx, cy), stroke=owner, index=index, row=vy)
            self._drag.hold = model.hold()
            self._drag.hold.__enter__()
            return
        stroke = self._pick_stroke(x, y)
        if stroke is None:
            model.select(None)
            self.state.focus = None
        elif stroke[0] == "alignment":
            model.select(stroke[1])
        else:
            model.select(stroke=stroke[1])

    def _move_grabbed(self, drag: _Drag, x: float, y: float) -> None:
        lock = self.model.lock
        if drag.what == "key point":
            self.model.move_point(drag.part, self.view, drag.index, (x, y), lock=lock)
        else:
            self.model.move_stroke_point(drag.stroke, drag.index, (x, drag.row if lock else y))

    def _erase(self, x: float, y: float) -> None:
        """Eraser: delete the stroke under the cursor (an alignment stroke deletes its part)."""
        hit = self._pick_stroke(x, y)
        if hit is None:
            self.state.message = "eraser: no stroke under the cursor"
        elif hit[0] == "alignment":
            self.model.remove_part(hit[1])
        else:
            self.model.remove_stroke(hit[1])

    # -- picking --------------------------------------------------------------------------------------
    def _pick_vertex(self, x: float, y: float):
        """(kind, part name or stroke id, index, (x, y)) of the nearest visible vertex within the pick radius."""
        best, best_d = None, self.theme.pick_radius / self.zoom
        for name in self._visible_parts():
            points = self.model.document.part(name).alignment[self.view]
            best, best_d = _nearer(points, x, y, ("key point", name), best, best_d)
        for ref in self._visible_strokes():
            best, best_d = _nearer(ref.points, x, y, ("stroke point", ref.id), best, best_d)
        return best

    def _pick_stroke(self, x: float, y: float):
        """("alignment", part name) or (kind, stroke id) of the nearest visible stroke within the pick radius."""
        best, best_d = None, self.theme.pick_radius / self.zoom
        candidates = [(("alignment", name), self._alignment_line(name)) for name in self._visible_parts()]
        candidates += [  # as drawn: marks as their brush's points, other strokes as segments or curves
            ((ref.kind, ref.id), ref.points if ref.width is not None else self._line(ref.points))
            for ref in self._visible_strokes()
        ]
        for key, line in candidates:
            distance = _distance_to_polyline(np.array([x, y]), line)
            if distance <= best_d:
                best, best_d = key, distance
        return best

    # -- view -----------------------------------------------------------------------------------------
    def to_image(self, cx: float, cy: float) -> tuple[float, float]:
        """Canvas pixels -> image pixels of the view."""
        return (cx - self.offset[0]) / self.zoom, (cy - self.offset[1]) / self.zoom

    def to_canvas(self, x: float, y: float) -> tuple[float, float]:
        """Image pixels of the view -> canvas pixels."""
        return x * self.zoom + self.offset[0], y * self.zoom + self.offset[1]

    def zoom_at(self, factor: float, cx: float, cy: float) -> None:
        """Zoom by ``factor`` keeping the image point under the canvas pixel ``(cx, cy)`` in place."""
        zoom = float(np.clip(self.zoom * factor, 0.05, 64.0))
        x, y = self.to_image(cx, cy)
        self.zoom = zoom
        self.offset = (cx - x * zoom, cy - y * zoom)
        self.request(*LAYERS)

    def _navigate(self, action: str) -> None:
        width, height = self.canvas.width, self.canvas.height
        if action == "zoom_reset":
            self._fit()
            self.request(*LAYERS)
        elif action in ("zoom_in", "zoom_out"):
            self.zoom_at(ZOOM_STEP if action == "zoom_in" else 1 / ZOOM_STEP, width / 2, height / 2)
        else:
            dx, dy = {"pan_left": (1, 0), "pan_right": (-1, 0), "pan_up": (0, 1), "pan_down": (0, -1)}[action]
            self.offset = (self.offset[0] + dx * PAN_STEP * width, self.offset[1] + dy * PAN_STEP * height)
            self.request(*LAYERS)

    def _fit(self) -> None:
        height, width = self._image_shape()
        self.zoom = min(self.canvas.width / width, self.canvas.height / height)
        self.offset = ((self.canvas.width - width * self.zoom) / 2, (self.canvas.height - height * self.zoom) / 2)

    def _image_shape(self) -> tuple[int, int]:
        return self.model.document.views[self.view].shape

    def _near_image(self, x: float, y: float) -> bool:
        """True when image point (x, y) lies on the image or within the pick radius of its border."""
        height, width = self._image_shape()
        reach = self.theme.pick_radius / self.zoom
        return -reach <= x <= width + reach and -reach <= y <= height + reach

    def _inside(self, x: float, y: float) -> tuple[float, float]:
        """The point clamped into the image (the model refuses points outside it)."""
        height, width = self._image_shape()
        return float(np.clip(x, 0.0, width)), float(np.clip(y, 0.0, height))

    def _title(self) -> str:
        label = {"front": "Front view (V1)", "side": "Side view (V2)"}[self.view]
        return f"<b>{label}</b>"

    # -- model changes --------------------------------------------------------------------------------
    def _document_changed(self, change) -> None:
        views = dict(change["new"].views)
        if views[self.view] is not self._last_views.get(self.view):
            if views[self.view].shape != self._last_views[self.view].shape:
                self._fit()
            self.request(*LAYERS)
        elif any(views[v] is not self._last_views.get(v) for v in views):
            self.request("outline", "annotations", "overlay")  # the other view's calibration moves the guides
        else:
            self.request("annotations", "overlay")
        self._last_views = views
        focus = self.state.focus
        if focus is not None and focus[0] not in change["new"].part_names:
            self.state.focus = None

    def _parts_changed(self, change) -> None:
        if self._timer is not None:  # new meshes: let the preview's update (queued already) leave first
            self._timer.cancel()
            self._timer = None
        cylinders = self.state.render_mode == "cylinders"
        self.request(*(("outline", "annotations") if cylinders else ("outline",)))

    def _tool_changed(self, change) -> None:
        pending = self.state.pending
        if pending is not None and pending.kind != change["new"]:
            self._end_pending()
        self.request("overlay")

    # -- drawing --------------------------------------------------------------------------------------
    def request(self, *layers: str) -> None:
        """Redraw ``layers``: once at the end of the event being handled, and, in a running kernel, once per
        :data:`REDRAW_DELAY_S` (without an event loop, e.g. in a script or a test, at once)."""
        if self._deferred is not None:
            self._deferred.update(layers)
        else:
            self._schedule(layers)

    def _schedule(self, layers) -> None:
        if not layers:
            return
        try:
            loop = asyncio.get_running_loop()
        except RuntimeError:  # no event loop in this thread: draw now
            self._render(*(name for name in LAYERS if name in layers))
            return
        self._scheduled.update(layers)
        if self._timer is None:
            self._timer = loop.call_later(REDRAW_DELAY_S, self._flush)

    def _flush(self) -> None:
        """The redraw timer: draw what was requested since it started."""
        layers, self._scheduled, self._timer = self._scheduled, set(), None
        self._render(*(name for name in LAYERS if name in layers))

    def redraw(self) -> None:
        """Draw every layer from the model and the shared state (after a reload, a new image...)."""
        self._drawn.clear()
        self.request(*LAYERS)

    def _client_ready(self, *layers: str) -> None:
        """A front end (a reloaded page, Voila) shows the canvas: replay the layers it has not seen.

        The Python side of ipycanvas remembers which canvas its last command went to and skips the "switch
        canvas" command when it is the same, so a new front end would draw on the wrong layer; forgetting it
        makes the next command name its canvas (ipycanvas issue #322).
        """
        ipycanvas.canvas._CANVAS_MANAGER._current_canvas = None
        for name in layers:
            self._drawn.pop(name, None)
        self.request(*layers)

    def scene(self, layer: str) -> list[Shape]:
        """What ``layer`` (one of :data:`LAYERS`) shows now, as a list of :class:`Shape`, bottom first."""
        if layer not in LAYERS:
            raise ValueError(f"layer: expected one of {', '.join(LAYERS)}, got {layer!r}")
        return getattr(self, f"_scene_{layer}")()

    def _render(self, *layers: str) -> None:
        """Send the layers whose shapes or transform differ from what they last sent, in one batch."""
        z, (tx, ty) = self.zoom, self.offset
        changed = []
        for name in layers:
            drawn = (z, (tx, ty), self.scene(name))
            if not _same_drawing(self._drawn.get(name), drawn):
                self._drawn[name] = drawn
                changed.append(name)
        if not changed:
            return
        with hold_canvas():
            for name in changed:
                canvas = self.layers[name]
                canvas.reset_transform()
                canvas.clear()
                canvas.set_transform(z, 0, 0, z, tx, ty)
                canvas.line_cap = "round"
                canvas.line_join = "round"
                for shape in self._drawn[name][2]:
                    _draw(canvas, shape, z)

    def _scene_drawing(self) -> list[Shape]:
        pixels = self.model.document.views[self.view].pixels
        shapes = [Shape("drawing", "image", image=self._image("drawing", pixels, _rgba))]
        if self.state.show_edges:
            shapes.append(Shape("edges", "image", image=self._image("edges", pixels, self._edges_rgba)))
        return shapes

    def _scene_outline(self) -> list[Shape]:
        if not self.state.show_outline:
            return []
        masks = [self._silhouette(name)[0] for name in self._visible_parts()]
        if not masks:
            return []
        points, counts = _contours(np.logical_or.reduce(masks))
        return [Shape("outline", "polygons", points, self.theme.outline, 1.5, counts=counts)] if counts else []

    def _scene_annotations(self) -> list[Shape]:
        theme, model, shapes = self.theme, self.model, []
        doc = model.document
        names = doc.part_names
        for name in self._visible_parts():
            selected = name == model.selection
            width = theme.selected_width if selected else theme.line_width
            if self.state.render_mode == "cylinders":
                points, counts = self._silhouette(name)[1]
                if counts:
                    colour = theme.part_colour(names.index(name))
                    shapes.append(Shape(f"cylinder:{name}", "polygons", points, colour, width, counts=counts))
            key_points = doc.part(name).alignment[self.view]
            shapes.append(
                Shape(f"alignment:{name}", "line", self._alignment_line(name), theme.kinds["alignment"], width)
            )
            shapes.append(
                Shape(
                    f"keypoints:{name}",
                    "dots",
                    key_points,
                    theme.kinds["alignment"],
                    theme.point_radius * (1.25 if selected else 1.0),
                )
            )
        for ref in self._visible_strokes():
            colour = theme.kinds[ref.kind]
            if ref.id == model.selected_stroke:
                shapes.append(
                    Shape(
                        f"selected:{ref.id}", "line", self._line(ref.points), theme.selection, theme.selected_width + 4
                    )
                )
            if ref.width is not None:  # a mark: a brush reaching its width either side, in image pixels
                shapes.append(
                    Shape(f"{ref.kind}:{ref.id}", "line", ref.points, colour, 2 * ref.width, alpha=0.5, image_px=True)
                )
            else:
                shapes.append(Shape(f"{ref.kind}:{ref.id}", "line", self._line(ref.points), colour, theme.line_width))
            shapes.append(Shape(f"points:{ref.id}", "dots", ref.points, colour, theme.point_radius * 0.75))
        return shapes

    def _scene_overlay(self) -> list[Shape]:
        theme, state, shapes = self.theme, self.state, []
        width = self._image_shape()[1]
        cameras = self.model.document.cameras

        def row_of(view: str, points) -> np.ndarray:
            points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
            return points[:, 1] if view == self.view else cameras.epipolar_row(view, points)

        def guides(tag: str, rows, colour: str, dash: tuple) -> None:
            for row in np.atleast_1d(rows):
                shapes.append(Shape(tag, "line", np.array([[0.0, row], [width, row]]), colour, 1.0, dash))

        focus = state.focus
        if focus is not None and focus[0] in self.model.document.part_names:
            part = self.model.document.part(focus[0])
            if -len(part.alignment[self.view]) <= focus[1] < len(part.alignment[self.view]):
                guides("guide:focus", part.alignment[self.view][focus[1], 1], theme.focus_guide, (8, 4))
        pending = state.pending
        if pending is not None and pending.points:
            colour = theme.kinds[pending.kind]
            if pending.view == self.view:
                line = np.array(pending.points)
                if state.cursor is not None and state.cursor[0] == self.view:
                    line = np.vstack((line, state.cursor[1:]))
                shapes.append(Shape("pending", "line", line, colour, theme.line_width, (6, 4)))
                shapes.append(Shape("pending:points", "dots", np.array(pending.points), colour, theme.point_radius))
            else:
                guides("guide:pending", row_of(pending.view, pending.points), colour, (2, 4))
        drag = self._drag
        if drag is not None and drag.what == "mark" and len(drag.points) >= 2:
            shapes.append(
                Shape(
                    "mark",
                    "line",
                    np.array(drag.points),
                    theme.kinds[self.model.tool],
                    2 * MARK_WIDTH,
                    alpha=0.5,
                    image_px=True,
                )
            )
        if state.cursor is not None:
            view, x, y = state.cursor
            guides("guide:cursor", row_of(view, [(x, y)]), theme.cursor_guide, (6, 4))
            if view == self.view:
                radius = 3.0 if self.model.tool in DRAG_TOOLS else theme.pick_radius
                shapes.append(Shape("cursor", "rings", np.array([[x, y]]), theme.cursor_guide, radius))
        return shapes

    # -- what is visible ------------------------------------------------------------------------------
    def _visible_parts(self) -> list[str]:
        names = self.model.document.part_names
        selection = self.model.selection
        if self.state.selected_only and selection is not None:
            return [selection]
        return names

    def _visible_strokes(self) -> list:
        visible = set(self._visible_parts())
        return [ref for ref in self.model.strokes() if ref.view == self.view and ref.part in visible]

    def _alignment_line(self, name: str) -> np.ndarray:
        return self._line(self.model.document.part(name).alignment[self.view])

    def _line(self, points: np.ndarray) -> np.ndarray:
        """The polyline a stroke is drawn as: its points (segments), or the Catmull-Rom curve through them."""
        if self.state.render_mode == "segments":
            return points
        distinct = remove_coincident(points, 1e-6)
        if len(distinct) < 3:
            return points
        curve, _ = SkeletonCurve(distinct).evaluate(np.linspace(0.0, 1.0, CURVE_DENSITY * (len(distinct) - 1) + 1))
        return curve

    def _silhouette(self, name: str):
        """(mask (H, W) bool, (contour points, counts)) of part ``name``'s mesh in this view, cached per mesh."""
        mesh = self.model.parts[name]
        camera = self.model.document.cameras[self.view]
        shape = self._image_shape()
        cached = self._silhouettes.get(name)
        if cached is None or cached[0] is not mesh or cached[1] != camera or cached[2].shape != shape:
            mask = _silhouette_mask(mesh, camera, shape)
            cached = (mesh, camera, mask, _contours(mask))
            self._silhouettes[name] = cached
        for stale in set(self._silhouettes) - set(self.model.parts):
            del self._silhouettes[stale]
        return cached[2], cached[3]

    def _image(self, key: str, pixels: np.ndarray, to_rgba) -> Image:
        """The PNG ``Image`` widget of ``to_rgba(pixels)``, made once per image array (RGBA: lossless PNG)."""
        cached = self._images.get(key)
        if cached is None or cached[0] is not pixels:
            ok, png = cv2.imencode(".png", cv2.cvtColor(to_rgba(pixels), cv2.COLOR_RGBA2BGRA))
            if not ok:  # pragma: no cover - OpenCV encodes every uint8 image as PNG
                raise RuntimeError(f"cannot encode the {self.view} {key} image as PNG")
            if cached is None:
                cached = (pixels, Image(value=png.tobytes(), format="png"))
            else:
                cached[1].value = png.tobytes()
                cached = (pixels, cached[1])
            self._images[key] = cached
        return cached[1]

    def _edges_rgba(self, pixels: np.ndarray) -> np.ndarray:
        mask = edges_for(pixels)
        rgba = np.zeros((*mask.shape, 4), np.uint8)
        rgba[mask] = (*self.theme.edges, 220)
        return rgba


# -- helpers ----------------------------------------------------------------------------------------------
def _rgba(pixels: np.ndarray) -> np.ndarray:
    """(H, W, 3) uint8 RGB -> (H, W, 4) opaque RGBA."""
    return np.dstack((pixels, np.full(pixels.shape[:2], 255, np.uint8)))


def _silhouette_mask(mesh, camera, shape) -> np.ndarray:
    """The (H, W) bool silhouette of a closed ``trimesh.Trimesh`` seen by ``camera``: OpenCV fills its projected
    triangles of one orientation (every pixel of a closed surface's projection is covered by a triangle facing
    the camera and by one facing away, so one half of the triangles covers it; ~2 ms for 2 560 faces).

    OpenCV fills the pixels a triangle touches, so the mask can reach one pixel beyond
    :func:`~ortho_widgets.geometry.raster.silhouette_mask` (pixel centres inside).
    """
    corners = camera.project(np.asarray(mesh.vertices, dtype=np.float64))[np.asarray(mesh.faces)]  # (m, 3, 2)
    u, v = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    one_side = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0] > 0
    # OpenCV puts pixel i's centre at i (ours is at i + 0.5); 4 fractional bits
    triangles = np.round((corners[one_side] - 0.5) * (1 << _SUBPIXEL_BITS)).astype(np.int32)
    mask = np.zeros((int(shape[0]), int(shape[1])), np.uint8)
    for triangle in triangles:
        cv2.fillConvexPoly(mask, triangle, 1, lineType=cv2.LINE_8, shift=_SUBPIXEL_BITS)
    return mask.view(bool)


def _same_drawing(a, b) -> bool:
    """Two (zoom, offset, shapes) of a layer draw the same: same transform, same shapes in the same order."""
    if a is None or a[:2] != b[:2] or len(a[2]) != len(b[2]):
        return False
    return all(_same_shape(p, q) for p, q in zip(a[2], b[2], strict=True))


def _same_shape(a: Shape, b: Shape) -> bool:
    if (a.tag, a.kind, a.colour, a.width, a.dash, a.alpha, a.counts, a.image_px) != (
        b.tag,
        b.kind,
        b.colour,
        b.width,
        b.dash,
        b.alpha,
        b.counts,
        b.image_px,
    ):
        return False
    if a.kind == "image":  # an image widget's value is replaced when its pixels change
        return a.image is b.image and a.image.value is b.image.value
    return a.points is b.points or np.array_equal(a.points, b.points)


def _contours(mask: np.ndarray) -> tuple[np.ndarray, tuple]:
    """The boundary curves of a (H, W) bool mask: ((k, 2) float32 pixel points, points per closed curve).

    Outer boundaries and holes, through the centres of the boundary pixels (OpenCV's border following).
    """
    found, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_LIST, cv2.CHAIN_APPROX_SIMPLE)
    found = [c.reshape(-1, 2) for c in found if len(c) >= 3]
    if not found:
        return np.zeros((0, 2), np.float32), ()
    return (np.concatenate(found).astype(np.float32) + 0.5), tuple(len(c) for c in found)


def _nearer(points, x: float, y: float, owner: tuple, best, best_d: float):
    """The nearest of ``points`` to (x, y) if nearer than ``best_d``: ((kind, owner, index, point), distance)."""
    points = np.asarray(points, dtype=np.float64)
    if not len(points):
        return best, best_d
    distance = np.hypot(points[:, 0] - x, points[:, 1] - y)
    i = int(np.argmin(distance))
    if distance[i] <= best_d:
        return (owner[0], owner[1], i, (float(points[i, 0]), float(points[i, 1]))), float(distance[i])
    return best, best_d


def _distance_to_polyline(point: np.ndarray, line) -> float:
    """Distance from a (2,) point to an (m, 2) polyline (to its vertex when m == 1)."""
    line = np.asarray(line, dtype=np.float64)
    if len(line) == 1:
        return float(np.hypot(*(line[0] - point)))
    start, step = line[:-1], np.diff(line, axis=0)
    u = np.clip(((point - start) * step).sum(axis=1) / np.maximum((step**2).sum(axis=1), 1e-24), 0.0, 1.0)
    return float(np.min(np.hypot(*(start + u[:, None] * step - point).T)))


def _draw(canvas, shape: Shape, zoom: float) -> None:
    """Send one :class:`Shape` to an ipycanvas ``Canvas`` whose transform is ``zoom`` and an offset."""
    if shape.kind == "image":
        canvas.global_alpha = shape.alpha
        canvas.draw_image(shape.image, 0, 0)
        return
    if not len(shape.points):
        return
    scale = 1.0 if shape.image_px else 1.0 / zoom
    points = np.asarray(shape.points, dtype=np.float32)
    canvas.global_alpha = shape.alpha
    if shape.kind in ("dots", "rings"):
        radius = shape.width * scale
        if shape.kind == "dots":
            canvas.fill_style = shape.colour
            canvas.fill_circles(points[:, 0], points[:, 1], radius)
        else:
            canvas.stroke_style = shape.colour
            canvas.line_width = 1.5 / zoom
            canvas.set_line_dash([])
            canvas.stroke_circles(points[:, 0], points[:, 1], radius)
        return
    canvas.stroke_style = shape.colour
    canvas.line_width = shape.width * scale
    canvas.set_line_dash([d / zoom for d in shape.dash])
    if shape.kind == "polygons":
        canvas.stroke_polygons(points, points_per_polygon=list(shape.counts))
    elif len(points) == 1:
        canvas.stroke_lines(np.vstack((points, points)))
    else:
        canvas.stroke_lines(points)
