"""What the canvases, the toolbar and the preview share beyond the model: view options, the cursor, the stroke
being drawn. Plain traitlets (no ipywidgets), one object per studio, so nothing lives in module globals.

The document, the selection, the tool and the epipolar lock are the model's (:class:`ortho_widgets.model.Model`);
this object holds only what a user sees and would not save. Points are pixels of their own view's image: x right,
y down, origin at the top-left corner.
"""

from __future__ import annotations

from dataclasses import dataclass

from traitlets import Bool, Enum, HasTraits, Instance, Tuple, Unicode

from .keys import RENDER_MODES, VIEW_MODES


@dataclass(frozen=True)
class Pending:
    """A stroke being drawn by clicking key points, before Enter (or a double click) ends it.

    Attributes
    ----------
    view : ``"front"`` or ``"side"``
    kind : ``"alignment"``, ``"addition"`` or ``"erosion"``
    points : ((x, y), ...) pixels of that view, in click order
    """

    view: str
    kind: str
    points: tuple = ()

    def adding(self, x: float, y: float) -> Pending:
        """This stroke with one more key point."""
        return Pending(self.view, self.kind, (*self.points, (float(x), float(y))))

    def dropping_last(self) -> Pending:
        """This stroke without its last key point."""
        return Pending(self.view, self.kind, self.points[:-1])


class UIState(HasTraits):
    """The studio's view state, shared by both canvases (guide lines cross them), the toolbar and the preview."""

    #: (str) what the studio shows: ``"V1"`` front, ``"V2"`` side, ``"V3D"`` the 3D preview, ``"all"``
    view_mode = Enum(VIEW_MODES, default_value="all")
    #: (str) how annotations are drawn: ``"segments"``, ``"curves"`` (Catmull-Rom), ``"cylinders"`` (each part's
    #: projected boundary)
    render_mode = Enum(RENDER_MODES, default_value="segments")
    #: (bool) draw only the selected part's annotations, outline and mesh (all parts when none is selected)
    selected_only = Bool(False)
    #: (bool) draw the detected edges of the drawings over them
    show_edges = Bool(False)
    #: (bool) draw the reprojected silhouette of the current mesh
    show_outline = Bool(True)
    #: (bool) the pan tool: drags move the view whatever the model's tool
    pan = Bool(False)
    #: ((view, x, y) or None) the cursor, in pixels of the view it is over; its row is a guide in both views
    cursor = Tuple(default_value=None, allow_none=True)
    #: ((part, index) or None) the selected key point; its rows are guides in both views
    focus = Tuple(default_value=None, allow_none=True)
    #: (Pending or None) the stroke being clicked
    pending = Instance(Pending, allow_none=True)
    #: (str) the last notice of the widgets themselves (the model's errors are ``Model.error``)
    message = Unicode("")
