"""Edits of a document that build a new one and share every object they do not change.

The reactive model treats each :class:`~ortho_widgets.document.Document` it publishes as immutable: an
edit copies the document shallowly and replaces only the part, list or view it changes. A history of
documents is then a list of exact snapshots that costs a few objects per step, and "which parts did
this change touch" is an identity test (:func:`changed_parts`).

Points are pixels of their own view's image: x right, y down, origin at the top-left corner
(``docs/design.md`` and :mod:`ortho_widgets.geometry.cameras`).
"""

from __future__ import annotations

import copy
import re

import numpy as np

from ..base_mesh.boundaries import march_to_edges
from ..config import TOLERANCES
from ..document import Mark, Stroke
from ..geometry.cameras import VIEW_NAMES, StereoPair, other_view
from ..geometry.curves import SkeletonCurve, remove_coincident

#: stroke kind -> the part's list that holds it
STROKE_LISTS = {"addition": "additions", "erosion": "erosions", "edge": "marks", "background": "marks"}
#: skeleton samples used to map a stroke's offset from one view's skeleton to the other's (relocate)
SKELETON_SAMPLES = 64


def frozen(points) -> np.ndarray:
    """A read-only float64 copy of ``points``: what the model's documents hold, so no one edits them in place."""
    array = np.array(points, dtype=np.float64)
    array.setflags(write=False)
    return array


def freeze(doc) -> None:
    """Make every point array of ``doc`` read-only, in place (for a document the model has just copied)."""
    for part in doc.parts:
        part.alignment = {view: frozen(points) for view, points in part.alignment.items()}
        for key in ("additions", "erosions", "marks"):
            for stroke in getattr(part, key):
                stroke.points = frozen(stroke.points)


# -- sharing copies ---------------------------------------------------------------------------------
def with_parts(doc, parts):
    """A new document with ``parts`` (a list) and everything else shared with ``doc``."""
    new = copy.copy(doc)
    new.parts = list(parts)
    return new


def with_views(doc, views: dict):
    """A new document with the ``{"front": ViewSpec, "side": ViewSpec}`` ``views``, parts shared."""
    new = copy.copy(doc)
    new.views = dict(views)
    new.__post_init__()  # names the views and gives them the document's folder
    return new


def replace_part(doc, name: str, part):
    """A new document where the part called ``name`` is ``part`` (which may carry another name)."""
    parts = list(doc.parts)
    parts[doc.part_names.index(name)] = part
    return with_parts(doc, parts)


def part_with(part, **fields):
    """A shallow copy of ``part`` with ``fields`` (``alignment``, ``additions``, ``name``...) replaced."""
    new = copy.copy(part)
    for key, value in fields.items():
        setattr(new, key, value)
    return new


def stroke_with(stroke, view: str, points: np.ndarray):
    """A shallow copy of a :class:`Stroke` or :class:`Mark` in ``view`` with ``points``."""
    new = copy.copy(stroke)
    new.view, new.points = view, points
    return new


def new_stroke(kind: str, view: str, points: np.ndarray, width: float | None = None):
    """A :class:`Stroke` (addition, erosion) or a :class:`Mark` (edge, background; ``width`` pixels either side,
    default :data:`~ortho_widgets.document.MARK_WIDTH`)."""
    if STROKE_LISTS[kind] != "marks":
        return Stroke(view, points)
    return Mark(view, points, kind) if width is None else Mark(view, points, kind, width)


def changed_parts(old, new) -> tuple[list[str], list[str]]:
    """What an edit from document ``old`` to ``new`` touched, by object identity.

    Returns
    -------
    changed : names (in ``new``'s order) of the parts that are new or not the same object; every part when
        a view is not the same object
    removed : names in ``old`` that ``new`` lacks
    """
    names = new.part_names
    present = set(names)
    removed = [part.name for part in old.parts if part.name not in present]
    if any(old.views[view] is not new.views[view] for view in VIEW_NAMES):
        return names, removed
    before = {part.name: part for part in old.parts}
    return [part.name for part in new.parts if before.get(part.name) is not part], removed


# -- geometry of the edits ------------------------------------------------------------------------
def guess_columns(field, origin_x: float, rows) -> np.ndarray:
    """Where along each pixel row of a drawing a part probably lies: its horizontal position in that view.

    The paper generates the stroke of the other view on the same rows; the columns are a guess that the
    user then edits. From the view's origin column (the symmetry plane, h = 0) a ray goes left and one
    right to the first drawn line (Eq. 3's search, :func:`~ortho_widgets.base_mesh.boundaries.march_to_edges`);
    the guess is the centre between the two. A row with a line on one side only, or none, takes the centre
    of the ink on that row, and a row with no ink (or outside the image) the origin column.

    Parameters
    ----------
    field : the drawing's :class:`~ortho_widgets.base_mesh.boundaries.EdgeField`
    origin_x : the view's origin column (pixels)
    rows : (n,) float pixel rows

    Returns
    -------
    columns : (n,) float pixels
    """
    rows = np.asarray(rows, dtype=np.float64)
    height, width = field.shape
    n = len(rows)
    origins = np.column_stack((np.full(n, float(origin_x)), rows))
    right = march_to_edges(field, origins, np.tile([1.0, 0.0], (n, 1)), float(width))
    left = march_to_edges(field, origins, np.tile([-1.0, 0.0], (n, 1)), float(width))
    columns = origin_x + 0.5 * (right - left)
    for i in np.flatnonzero(~np.isfinite(columns)):
        row = int(np.floor(rows[i]))
        ink = np.flatnonzero(field.mask[row]) if 0 <= row < height else np.zeros(0, np.intp)
        columns[i] = 0.5 * (ink[0] + ink[-1] + 1.0) if ink.size else origin_x
    return columns


def projected_skeleton(part, cameras: StereoPair) -> dict:
    """``{view: (s, 2) pixels}``: the part's skeleton curve (Catmull-Rom through its key points) in both views."""
    points, _ = cameras.triangulate(part.alignment["front"], part.alignment["side"])
    distinct = remove_coincident(points, TOLERANCES.coincident_px / cameras.front.pixels_per_unit)
    if len(distinct) >= 2:
        points, _ = SkeletonCurve(distinct).evaluate(np.linspace(0.0, 1.0, SKELETON_SAMPLES))
    else:
        points = distinct[:1]
    return {view: cameras[view].project(points) for view in VIEW_NAMES}


def nearest_on_polyline(points: np.ndarray, polyline: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The nearest point of a polyline to each point.

    Parameters
    ----------
    points : (n, 2) float
    polyline : (m, 2) float, m >= 1

    Returns
    -------
    segment : (n,) int, the index of the segment (its start vertex); 0 for a single-vertex polyline
    fraction : (n,) float in [0, 1], where along that segment
    """
    if len(polyline) == 1:
        return np.zeros(len(points), np.intp), np.zeros(len(points))
    start, step = polyline[:-1], np.diff(polyline, axis=0)  # (m-1, 2)
    length2 = np.maximum((step**2).sum(axis=1), 1e-24)
    u = ((points[:, None, :] - start[None]) * step[None]).sum(axis=2) / length2[None]  # (n, m-1)
    u = np.clip(u, 0.0, 1.0)
    foot = start[None] + u[..., None] * step[None]
    segment = np.argmin(((points[:, None, :] - foot) ** 2).sum(axis=2), axis=1)
    return segment, u[np.arange(len(points)), segment]


def relocate_points(points: np.ndarray, view: str, part, cameras: StereoPair) -> np.ndarray:
    """Map a stroke of ``view`` into the other view of the same part (the paper's "relocation").

    Rows are kept (the epipolar rows of the points in the other view). Columns keep their offset from the
    skeleton: each point's nearest point on the projected skeleton of ``view`` has a curve parameter and a
    horizontal offset; the new column is the other view's skeleton column at that parameter plus the same
    offset, in world units (so scaled by the ratio of the views' ``pixels_per_unit``).

    Parameters
    ----------
    points : (n, 2) pixels of ``view``

    Returns
    -------
    (n, 2) pixels of the other view
    """
    there_view = other_view(view)
    skeleton = projected_skeleton(part, cameras)
    here, there = skeleton[view], skeleton[there_view]
    segment, fraction = nearest_on_polyline(points, here)
    nxt = np.minimum(segment + 1, len(here) - 1)
    anchor_here = here[segment] + fraction[:, None] * (here[nxt] - here[segment])
    anchor_there = there[segment] + fraction[:, None] * (there[nxt] - there[segment])
    scale = cameras[there_view].pixels_per_unit / cameras[view].pixels_per_unit
    columns = anchor_there[:, 0] + (points[:, 0] - anchor_here[:, 0]) * scale
    return np.column_stack((columns, cameras.epipolar_row(view, points)))


def mirrored_points(view: str, points: np.ndarray, origin_x: float) -> np.ndarray:
    """Front points reflected across the symmetry plane X = 0 (the column ``origin_x``); side points unchanged."""
    if view != "front":
        return points
    mirrored = np.array(points, dtype=np.float64)
    mirrored[:, 0] = 2.0 * origin_x - mirrored[:, 0]
    return frozen(mirrored)


def mirror_part(part, name: str, origin_x: float):
    """A new part called ``name``: ``part`` reflected across X = 0 (front x -> 2 ox - x; side unchanged)."""
    new = part_with(part, name=name, extra=copy.deepcopy(part.extra))
    new.alignment = {view: mirrored_points(view, points, origin_x) for view, points in part.alignment.items()}
    for key in ("additions", "erosions", "marks"):
        items = []
        for stroke in getattr(part, key):
            item = stroke_with(stroke, stroke.view, mirrored_points(stroke.view, stroke.points, origin_x))
            item.extra = copy.deepcopy(stroke.extra)
            items.append(item)
        setattr(new, key, items)
    return new


# -- names ----------------------------------------------------------------------------------------
_SIDES = {
    "l": "r",
    "r": "l",
    "L": "R",
    "R": "L",
    "left": "right",
    "right": "left",
    "Left": "Right",
    "Right": "Left",
    "LEFT": "RIGHT",
    "RIGHT": "LEFT",
}
_TOKENS = re.compile(r"[^_.\- ]+|[_.\- ]+")


def unique_name(base: str, taken) -> str:
    """``base``, or ``base_2``, ``base_3``... : the first not in ``taken``."""
    taken = set(taken)
    if base not in taken:
        return base
    number = 2
    while f"{base}_{number}" in taken:
        number += 1
    return f"{base}_{number}"


def mirror_name(name: str, taken) -> str:
    """The name of a part's mirror image: ``arm_r`` -> ``arm_l``, ``left_leg`` -> ``right_leg``,
    otherwise ``name + "_mirror"``; made unique among ``taken``.

    Side tokens (``l``/``r``, ``left``/``right`` in any common case) are swapped where they stand alone
    between the separators ``_ . -`` and space.
    """
    tokens = _TOKENS.findall(name)
    swapped = [_SIDES.get(token, token) for token in tokens]
    mirrored = "".join(swapped) if swapped != tokens else f"{name}_mirror"
    return unique_name(mirrored, taken)
