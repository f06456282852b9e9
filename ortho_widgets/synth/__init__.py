"""Synthetic orthographic line drawings of meshes: ground truth for tests and benchmarks, practice input."""

from .drawings import DEFAULTS, DrawingDefaults, Drawings, draw_views
from .normalize import normalize_mesh
from .pencil import PencilStyle

__all__ = ["DEFAULTS", "DrawingDefaults", "Drawings", "PencilStyle", "draw_views", "normalize_mesh"]
