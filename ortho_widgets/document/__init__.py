"""The ortho-widgets document: one JSON file with the two drawings and every annotation (format version 1).

The format is specified in ``document-v1.md``; :func:`schema` returns its JSON Schema.
"""

from __future__ import annotations

import json
from importlib import resources

from .annotations import MARK_WIDTH, Mark, Part, Stroke
from .document import EPIPOLAR_TOLERANCE_PX, FORMAT, VERSION, Document
from .errors import DocumentError, UnknownPartError
from .views import ViewSpec

__all__ = [
    "EPIPOLAR_TOLERANCE_PX",
    "FORMAT",
    "MARK_WIDTH",
    "VERSION",
    "Document",
    "DocumentError",
    "Mark",
    "Part",
    "Stroke",
    "UnknownPartError",
    "ViewSpec",
    "schema",
]


def schema() -> dict:
    """The JSON Schema (draft 2020-12) of the document format, a new dict each call.

    It checks structure and value ranges; the rules a schema cannot state (unique part names, equal key point
    counts, the epipolar constraint, image paths staying in the folder) are :meth:`Document.validate`'s.
    """
    return json.loads(resources.files(__package__).joinpath("schema.json").read_text(encoding="utf-8"))
