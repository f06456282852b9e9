"""The notebook widgets: linked front and side canvases, a live 3D preview and the studio that holds them.

Thin views over :class:`ortho_widgets.model.Model`: the geometry is the core's, the document and the selection
are the model's, and what only the screen needs (view options, the cursor, the stroke being clicked) is the
shared :class:`UIState`.
"""

from .canvas import LAYERS, Shape, ViewCanvas
from .keys import ACTIONS, RENDER_MODES, TOOLS, VIEW_MODES, action_for
from .preview import Preview3D
from .state import Pending, UIState
from .studio import Studio, studio
from .theme import THEME, Theme
from .toolbar import Toolbar

__all__ = [
    "ACTIONS",
    "LAYERS",
    "RENDER_MODES",
    "THEME",
    "TOOLS",
    "VIEW_MODES",
    "Pending",
    "Preview3D",
    "Shape",
    "Studio",
    "Theme",
    "Toolbar",
    "UIState",
    "ViewCanvas",
    "action_for",
    "studio",
]
