"""Studio: the whole application in one widget, a thin layout over a :class:`~ortho_widgets.model.Model`.

Toolbar, the front and side canvases, the 3D preview, the part list, the drawings and their calibration,
save and load, the mesh download and a status line. Every action goes through :meth:`Studio.perform`, which
the toolbar's buttons and the canvases' keys share.
"""

from __future__ import annotations

import base64
import html
from pathlib import Path

import trimesh
from ipywidgets import HTML, Button, Checkbox, Dropdown, FileUpload, FloatText, HBox, Layout, Select, Text, VBox

from ..document import Document, DocumentError
from ..document.images import OUTSIDE_ADVICE, decode
from .canvas import ViewCanvas
from .preview import Preview3D
from .shortcuts import ShortcutGuard
from .state import UIState
from .theme import THEME, Theme
from .toolbar import Toolbar

#: canvas display width (CSS pixels) when a view is shown alone, and beside the other view and the preview
CANVAS_WIDTH = {"alone": 640, "beside": 360}
#: 3D preview size (CSS pixels) alone (V3D) and beside the views
PREVIEW_SIZE = {"alone": 640, "beside": 360}
#: decimals the calibration boxes show
CALIBRATION_DECIMALS = 2
#: mesh formats of the download, with their MIME types
EXPORTS = {"glb": "model/gltf-binary", "obj": "model/obj", "stl": "model/stl"}
_WIDE = Layout(width="auto")


class Studio(VBox):
    """Toolbar, canvases, 3D preview, part list, drawings, files and status over one model.

    Parameters
    ----------
    model : a :class:`ortho_widgets.model.Model`, a :class:`~ortho_widgets.document.Document`, or the path of
        a document file (``Model.sample()`` when None)
    path : the document file that Save (S) writes and Load (L) reads; default: the file ``model`` was given
        as, else ``ortho-document.json``
    theme : colours and sizes
    """

    def __init__(self, model=None, *, path=None, theme: Theme = THEME, **kwargs) -> None:
        from ..model import Model

        if path is None:
            path = model if isinstance(model, (str, Path)) else "ortho-document.json"
        if model is None:
            model = Model.sample()
        elif isinstance(model, (str, Path)):
            model = Model.load(model)
        elif isinstance(model, Document):
            model = Model(model)
        elif not isinstance(model, Model):
            raise TypeError(
                f"Studio needs a Model, a Document or the path of a document file, got {type(model).__name__}"
            )
        self.model = model
        self.state = UIState()
        # the preview observes the model first: a settled change reaches the 3D view before the canvases redraw
        self.preview = Preview3D(
            model, state=self.state, theme=theme, width=PREVIEW_SIZE["beside"], height=PREVIEW_SIZE["beside"]
        )
        self.front = ViewCanvas(model, "front", state=self.state, theme=theme)
        self.side = ViewCanvas(model, "side", state=self.state, theme=theme)
        self.canvases = {"front": self.front, "side": self.side}
        self._active = self.front
        for canvas in self.canvases.values():
            canvas.on_action(self.perform)
            canvas.canvas.on_msg(lambda _, content, buffers, canvas=canvas: self._used(canvas, content))
        self.toolbar = Toolbar(model, self.state, self.perform, preview=self.preview)
        self.status = HTML()
        self.path = Text(value=str(path), description="File", layout=Layout(width="320px"))
        self.allow_outside = Checkbox(
            value=False,
            description="Images outside its folder",
            tooltip="Load a file whose image paths leave its folder (.., absolute)",
            indent=False,
        )
        self.views = HBox(
            [self.front, self.side, self.preview], layout=Layout(align_items="flex-start", flex_flow="row wrap")
        )
        panels = [self._parts_panel(), self._drawings_panel(), self._files_panel()]
        for panel in panels:
            panel.layout.margin = "0 24px 0 0"
        panels = HBox(panels, layout=Layout(align_items="flex-start", flex_flow="row wrap"))
        super().__init__([self.toolbar, self.views, panels, self.status, ShortcutGuard()], **kwargs)
        self.add_class("ortho-studio")
        self.state.observe(self._layout, names="view_mode")
        model.observe(self._show_status, names=["revision", "error", "warnings", "last_update_ms"])
        self.state.observe(self._show_status, names="message")
        self._layout()
        self._show_status()

    # -- actions --------------------------------------------------------------------------------------
    def perform(self, action: str) -> None:
        """Do ``action`` (:data:`ortho_widgets.widgets.keys.ACTIONS`): files here, Fit on every shown canvas,
        the rest on the active canvas (the one last used, or a shown one)."""
        if action in ("save", "load"):
            self._active.begin_action()
            getattr(self, action)()
        elif action == "zoom_reset":
            for canvas in self._shown_canvases() or [self._active]:
                canvas.perform(action)
        else:
            self._active.perform(action)

    def _used(self, canvas, content) -> None:
        """The canvas the user clicked, scrolled or typed on gets the toolbar's actions (a pointer passing
        over one does not)."""
        if isinstance(content, dict) and content.get("event") in ("mouse_down", "mouse_wheel", "key_down"):
            self._active = canvas

    def _shown_canvases(self) -> list:
        return [canvas for canvas in self.canvases.values() if canvas.layout.display != "none"]

    def save(self) -> bool:
        """Write the document to :attr:`path`; False (and the status says why) when it cannot be written."""
        path = Path(self.path.value)
        try:
            self.model.save(path)
        except (ValueError, OSError) as problem:  # (a DocumentError, or a mesh file's name)
            self.state.message = f"save: {problem}"
            return False
        self.state.message = f"saved {path}"
        return True

    def load(self) -> bool:
        """Replace the document with the file :attr:`path` (undoable); False when it cannot be read."""
        path = Path(self.path.value)
        try:
            doc = Document.load(path, allow_outside=self.allow_outside.value)
        except (DocumentError, OSError) as problem:
            advice = f"tick '{self.allow_outside.description}' to allow it"
            self.state.message = f"load: {problem}".replace(OUTSIDE_ADVICE, advice)
            return False
        if self.model.set_document(doc):
            self.state.message = f"loaded {path}"
            return True
        self.state.message = f"load: {path} was not loaded (see the error above)"
        return False

    def export(self, file_type: str = "glb") -> bytes:
        """The current mesh as ``"glb"`` or ``"obj"`` (one object per part) or ``"stl"`` (one shell per part)."""
        if file_type not in EXPORTS:
            raise ValueError(f"file_type: expected one of {', '.join(EXPORTS)}, got {file_type!r}")
        if not self.model.parts:
            raise ValueError("export: the model has no parts")
        if file_type == "stl":
            return self.model.mesh.export(file_type="stl")
        scene = trimesh.Scene()
        for name, mesh in self.model.parts.items():
            scene.add_geometry(mesh, node_name=name, geom_name=name)
        data = scene.export(file_type=file_type)
        return data.encode("utf-8") if isinstance(data, str) else data

    # -- panels ---------------------------------------------------------------------------------------
    def _parts_panel(self) -> VBox:
        model = self.model
        self._syncing = False
        self.part_list = Select(
            options=model.document.part_names,
            value=model.selection,
            rows=8,
            description="Parts",
            layout=Layout(width="260px"),
        )
        self.part_list.observe(self._pick_part, names="value")
        model.observe(self._sync_parts, names=["document", "selection"])
        self.new_name = Text(placeholder="new name", layout=Layout(width="150px"))
        rename = Button(description="Rename", tooltip="Rename the selected part", layout=_WIDE)
        rename.on_click(lambda _: self._rename())
        delete = Button(description="Delete", tooltip="Delete the selected part (Delete)", layout=_WIDE)
        delete.on_click(lambda _: model.remove_part(model.selection) if model.selection else None)
        mirror = Button(description="Mirror", tooltip="Add the selected part's mirror image", layout=_WIDE)
        mirror.on_click(lambda _: self.perform("mirror"))
        return VBox([self.part_list, HBox([self.new_name, rename]), HBox([delete, mirror])])

    def _drawings_panel(self) -> VBox:
        self.uploads = {}
        rows = [HTML("<b>Drawings</b>")]
        for view in ("front", "side"):
            upload = FileUpload(
                accept="image/*", multiple=False, description=f"{view.capitalize()} image", layout=_WIDE
            )
            upload.observe(lambda change, view=view: self._upload(view, change["new"]), names="value")
            self.uploads[view] = upload
            rows.append(upload)
        self.calibration = {
            "row": FloatText(description="Origin row", tooltip="pixel row of Y = 0 in both views"),
            "front_x": FloatText(description="Front x", tooltip="front pixel column of X = 0"),
            "side_x": FloatText(description="Side x", tooltip="side pixel column of Z = 0"),
            "scale": FloatText(description="Px / unit", tooltip="pixels per world unit, both views"),
            "flip": Checkbox(
                description="Flip side", tooltip="the side drawing faces the other way (h = +Z)", indent=False
            ),
        }
        for widget in self.calibration.values():
            widget.layout = Layout(width="220px")
        apply = Button(description="Apply calibration", layout=_WIDE)
        apply.on_click(lambda _: self._calibrate())
        self.model.observe(self._sync_calibration, names="document")
        self._sync_calibration()
        return VBox([*rows, *self.calibration.values(), apply])

    def _files_panel(self) -> VBox:
        save = Button(description="Save", tooltip="Save the document (S)", layout=_WIDE)
        save.on_click(lambda _: self.perform("save"))
        load = Button(description="Load", tooltip="Load the document (L)", layout=_WIDE)
        load.on_click(lambda _: self.perform("load"))
        self.export_format = Dropdown(options=[(f.upper(), f) for f in EXPORTS], value="glb", layout=_WIDE)
        prepare = Button(description="Export mesh", tooltip="Make a download link of the current mesh", layout=_WIDE)
        prepare.on_click(lambda _: self._offer_download())
        self.download = HTML()
        return VBox(
            [
                HTML("<b>Files</b>"),
                self.path,
                HBox([save, load]),
                self.allow_outside,
                HBox([self.export_format, prepare]),
                self.download,
            ]
        )

    # -- reactions ------------------------------------------------------------------------------------
    def _pick_part(self, change) -> None:
        if not self._syncing and change["new"] != self.model.selection:
            self.model.select(change["new"])

    def _sync_parts(self, change=None) -> None:
        """Show the model's parts and selection (new options reset a Select's value: that is not a pick)."""
        self._syncing = True
        try:
            names = self.model.document.part_names
            if list(self.part_list.options) != names:
                self.part_list.options = names
            self.part_list.value = self.model.selection
        finally:
            self._syncing = False

    def _rename(self) -> None:
        self._active.begin_action()
        name = self.new_name.value.strip()
        if self.model.selection is None or not name:
            self.state.message = "rename: select a part and type its new name"
        elif self.model.rename_part(self.model.selection, name) is not None:
            self.new_name.value = ""

    def _upload(self, view: str, files) -> None:
        if not files:
            return
        self._active.begin_action()
        item = files[0]
        try:
            pixels = decode(bytes(item["content"]), f"{view} upload {item.get('name', '')!r}")
        except DocumentError as problem:
            self.state.message = str(problem)
            return
        self.model.set_images(**{view: pixels})

    def _calibration_values(self) -> dict:
        """The document's calibration, full precision, keyed like :attr:`calibration`'s number boxes."""
        views = self.model.document.views
        return {
            "row": views["front"].origin[1],
            "front_x": views["front"].origin[0],
            "side_x": views["side"].origin[0],
            "scale": views["front"].pixels_per_unit,
        }

    def _sync_calibration(self, change=None) -> None:
        """Show the calibration rounded to :data:`CALIBRATION_DECIMALS` (the document keeps its precision)."""
        c = self.calibration
        for key, value in self._calibration_values().items():
            c[key].value = round(float(value), CALIBRATION_DECIMALS)
        c["flip"].value = self.model.document.views["side"].flip

    def _calibrate(self) -> None:
        """Apply the boxes; a box the user left as shown keeps the document's full-precision value."""
        self._active.begin_action()
        c = self.calibration
        value = {
            key: full if c[key].value == round(float(full), CALIBRATION_DECIMALS) else c[key].value
            for key, full in self._calibration_values().items()
        }
        row = value["row"]
        self.model.set_calibration(
            origin={"front": (value["front_x"], row), "side": (value["side_x"], row)},
            pixels_per_unit=value["scale"],
            flip=c["flip"].value,
        )

    def _offer_download(self) -> None:
        self._active.begin_action()
        if not self.model.parts:
            self.download.value = ""
            self.state.message = "export: there are no parts to export yet"
            return
        file_type = self.export_format.value
        data = self.export(file_type)
        name = f"ortho-model.{file_type}"
        uri = f"data:{EXPORTS[file_type]};base64,{base64.b64encode(data).decode('ascii')}"
        self.download.value = (
            f'<a download="{name}" href="{uri}">Download {html.escape(name)} ({len(data) / 1024:.0f} kB)</a>'
        )

    def _layout(self, change=None) -> None:
        mode = self.state.view_mode
        shown = {"V1": ("front",), "V2": ("side",), "V3D": (), "all": ("front", "side")}[mode]
        width = CANVAS_WIDTH["alone" if len(shown) == 1 else "beside"]
        for view, canvas in self.canvases.items():
            canvas.layout.display = None if view in shown else "none"
            canvas.canvas.layout.width = f"{width}px"
        if shown and self._active.view not in shown:
            self._active = self.canvases[shown[0]]  # toolbar actions go to a canvas the user sees
        self.preview.layout.display = None if mode in ("V3D", "all") else "none"
        size = PREVIEW_SIZE["alone" if mode == "V3D" else "beside"]
        self.preview.renderer.width = self.preview.renderer.height = size

    def _show_status(self, change=None) -> None:
        model = self.model
        parts = len(model.document.parts)
        text = [f"{parts} part{'s' if parts != 1 else ''} · last update {model.last_update_ms:.1f} ms"]
        if model.error:
            text.append(f'<span style="color:#cf222e">error: {html.escape(model.error)}</span>')
        text += [f'<span style="color:#9a6700">warning: {html.escape(w)}</span>' for w in model.warnings]
        if self.state.message:
            text.append(html.escape(self.state.message))
        self.status.value = "<br>".join(text)


def studio(model=None, **kwargs) -> Studio:
    """A :class:`Studio` over ``model`` (a Model, a Document or a document file's path), or over the bundled
    sample character when None."""
    return Studio(model, **kwargs)
