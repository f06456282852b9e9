"""Turn a front and a side drawing of a character into a 3D model, interactively, in a notebook.

The pipeline, in the order the folders run it:

* :mod:`ortho_widgets.document` - the file format: two drawings, their calibration, every annotation;
* :mod:`ortho_widgets.geometry` - the two orthographic cameras, curves, edges, rasterisation;
* :mod:`ortho_widgets.base_mesh` - the paper's global step: skeletons, Eq. 3, generalized cylinders;
* :mod:`ortho_widgets.refinement` - the local step: additions, erosions, marks, occlusion, Eq. 5;
* :mod:`ortho_widgets.model` - the reactive model (traitlets) the widgets are bound to;
* :mod:`ortho_widgets.widgets` - the notebook widgets (ipycanvas, pythreejs, ipywidgets).
"""

from .document import Document, DocumentError
from .reconstruct import Reconstruction, reconstruct

__version__ = "0.1.0"

__all__ = ["Document", "DocumentError", "Model", "Reconstruction", "Studio", "reconstruct", "studio"]


def __getattr__(name):
    # the model needs only traitlets; the widgets need the "widgets" extra: import them on first use
    if name == "Model":
        from .model import Model

        return Model
    if name in ("Studio", "studio"):
        from . import widgets

        return getattr(widgets, name)
    raise AttributeError(f"module 'ortho_widgets' has no attribute {name!r}")
