"""The reactive model behind the widgets: a document, its meshes, editing actions and undo (traitlets only)."""

from .history import History
from .model import STROKE_KINDS, TOOLS, Model, StrokeRef

__all__ = ["STROKE_KINDS", "TOOLS", "History", "Model", "StrokeRef"]
