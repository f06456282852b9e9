"""The studio's toolbar: the paper's four groups (annotation mode, view mode, rendering mode, other options) as
ipywidgets toggles and buttons, each tooltip naming its key (:mod:`ortho_widgets.widgets.keys`)."""

from __future__ import annotations

from ipywidgets import Button, HBox, Layout, ToggleButton, ToggleButtons, VBox
from traitlets import link

from .keys import ACTIONS, RENDER_MODES, TOOLS, VIEW_MODES

_BUTTON = Layout(width="auto")
#: the one-shot actions of the "other options" group, in order
BUTTONS = ("undo", "redo", "delete", "relocate", "mirror", "save", "load", "zoom_reset")


class Toolbar(VBox):
    """Toggles bound to the model (tool, lock) and to the shared :class:`UIState`, and action buttons.

    Parameters
    ----------
    model : :class:`ortho_widgets.model.Model`
    state : the studio's :class:`~ortho_widgets.widgets.state.UIState`
    perform : ``perform(action: str)``, called by the buttons (the studio's :meth:`Studio.perform`)
    preview : the studio's :class:`~ortho_widgets.widgets.preview.Preview3D`, for its shading and wireframe toggles
    """

    def __init__(self, model, state, perform, *, preview=None, **kwargs) -> None:
        self.model, self.state = model, state
        self.tools = ToggleButtons(
            options=[(ACTIONS[t].label, t) for t in TOOLS],
            tooltips=[ACTIONS[t].tooltip for t in TOOLS],
            value=self._tool(),
            style={"button_width": "auto"},
        )
        self.tools.observe(
            lambda change: perform(change["new"]) if change["new"] != self._tool() else None, names="value"
        )
        model.observe(self._sync_tool, names="tool")
        state.observe(self._sync_tool, names="pan")
        self.view_mode = ToggleButtons(
            options=[(ACTIONS[f"view:{v}"].label, v) for v in VIEW_MODES],
            tooltips=[ACTIONS[f"view:{v}"].tooltip for v in VIEW_MODES],
            style={"button_width": "auto"},
        )
        self.render_mode = ToggleButtons(
            options=[(m.capitalize(), m) for m in RENDER_MODES],
            tooltips=[
                "Draw annotations as segments between their points",
                "Draw annotations as Catmull-Rom curves",
                "Draw each part as its generated cylinder's outline",
            ],
            style={"button_width": "auto"},
        )
        link((state, "render_mode"), (self.render_mode, "value"))
        link((state, "view_mode"), (self.view_mode, "value"))
        self.selected_only = self._toggle("Selected only", "Show only the selected part's annotations and mesh")
        link((state, "selected_only"), (self.selected_only, "value"))
        self.lock = self._toggle("Lock", ACTIONS["lock"].tooltip)
        link((model, "lock"), (self.lock, "value"))
        self.edges = self._toggle("Edges", "Show the edges detected in the drawings")
        link((state, "show_edges"), (self.edges, "value"))
        self.outline = self._toggle("Outline", "Show the silhouette of the current 3D model over the drawings")
        link((state, "show_outline"), (self.outline, "value"))
        self.buttons = {}
        for name in BUTTONS:
            button = Button(description=ACTIONS[name].label, tooltip=ACTIONS[name].tooltip, layout=_BUTTON)
            button.on_click(lambda _, name=name: perform(name))
            self.buttons[name] = button
        model.observe(self._sync_history, names=["can_undo", "can_redo"])
        self._sync_history()
        options = [self.lock, self.edges, self.outline, *self.buttons.values()]
        if preview is not None:
            self.smooth = self._toggle("Smooth", "Smooth shading in the 3D view (off: flat)")
            self.smooth.value = preview.shading == "smooth"
            self.smooth.observe(
                lambda change: setattr(preview, "shading", "smooth" if change["new"] else "flat"), names="value"
            )
            self.wireframe = self._toggle("Wireframe", "Show the 3D model's triangles")
            link((preview, "wireframe"), (self.wireframe, "value"))
            options += [self.smooth, self.wireframe]
        rows = [HBox([self.tools]), HBox([self.view_mode, self.selected_only, self.render_mode]), HBox(options)]
        super().__init__(rows, **kwargs)
        self.add_class("ortho-toolbar")

    def _tool(self) -> str:
        return "pan" if self.state.pan else self.model.tool

    def _sync_tool(self, change=None) -> None:
        self.tools.value = self._tool()

    def _sync_history(self, change=None) -> None:
        self.buttons["undo"].disabled = not self.model.can_undo
        self.buttons["redo"].disabled = not self.model.can_redo

    @staticmethod
    def _toggle(label: str, tooltip: str) -> ToggleButton:
        return ToggleButton(description=label, tooltip=tooltip, layout=_BUTTON)
