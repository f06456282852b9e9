"""A part's annotations: alignment key points, addition and erosion strokes, edge and background marks.

Every point is in pixels of its own view's image: x right, y down, origin at the top-left corner.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._fields import (
    VIEWS,
    as_points,
    choice_problem,
    copy_json,
    extra_problems,
    points_problem,
    positive_problem,
    show,
)

STROKE_KEYS = ("view", "points")
MARK_KEYS = ("view", "kind", "points", "width")
PART_KEYS = ("name", "alignment", "additions", "erosions", "marks")
MARK_KINDS = ("edge", "background")
#: a mark's ``width`` when the file gives none: pixels either side of its polyline
MARK_WIDTH = 6.0
#: the stroke lists of a part, in file order, with the class of their items
STROKE_LISTS = ("additions", "erosions", "marks")


@dataclass(eq=False, repr=False)
class Stroke:
    """An open polyline in one view (an addition or an erosion stroke).

    Parameters
    ----------
    view : ``"front"`` or ``"side"``
    points : (n, 2) float64 pixels of that view, n >= 2
    extra : unknown keys of the stroke object, written back in place
    """

    view: str
    points: np.ndarray
    extra: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.points = as_points(self.points)

    def problems(self, path: str, *, strict: bool) -> list[str]:
        """Every problem of this stroke, each naming ``path.field``."""
        found = [
            choice_problem(self.view, VIEWS, f"{path}.view"),
            points_problem(self.points, f"{path}.points", minimum=2),
        ]
        return [p for p in found if p is not None] + extra_problems(self.extra, STROKE_KEYS, path, strict=strict)

    def to_json(self) -> dict:
        """The stroke object of the file."""
        return {"view": self.view, "points": self.points.tolist(), **copy_json(self.extra)}

    def __eq__(self, other) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return self.view == other.view and _same_points(self.points, other.points) and self.extra == other.extra

    __hash__ = None

    def __repr__(self) -> str:
        return f"{type(self).__name__}(view={self.view!r}, points={_shape(self.points)})"


@dataclass(eq=False, repr=False)
class Mark:
    """A stroke that edits the image's edges for one part.

    Parameters
    ----------
    view : ``"front"`` or ``"side"``
    points : (n, 2) float64 pixels of that view, n >= 2
    kind : ``"edge"`` (counts as a drawn line) or ``"background"`` (erases edges within ``width`` pixels)
    width : float > 0, pixels either side of the polyline (default :data:`MARK_WIDTH`)
    extra : unknown keys of the mark object, written back in place
    """

    view: str
    points: np.ndarray
    kind: str
    width: float = MARK_WIDTH
    extra: dict = field(default_factory=dict)
    _absent: frozenset = field(default=frozenset(), init=False)  # optional keys the file did not have

    def __post_init__(self) -> None:
        self.points = as_points(self.points)
        if isinstance(self.width, (int, np.integer, np.floating)) and not isinstance(self.width, bool):
            self.width = float(self.width)

    def problems(self, path: str, *, strict: bool) -> list[str]:
        """Every problem of this mark, each naming ``path.field``."""
        found = [
            choice_problem(self.view, VIEWS, f"{path}.view"),
            choice_problem(self.kind, MARK_KINDS, f"{path}.kind"),
            points_problem(self.points, f"{path}.points", minimum=2),
            positive_problem(self.width, f"{path}.width")
            if self.width is not None or "width" in self._absent
            else f"{path}.width: expected a number, got null",
        ]
        return [p for p in found if p is not None] + extra_problems(self.extra, MARK_KEYS, path, strict=strict)

    def to_json(self) -> dict:
        """The mark object of the file (``width`` left out when the file had none and it is the default)."""
        data = {"view": self.view, "kind": self.kind, "points": self.points.tolist()}
        if not ("width" in self._absent and self.width == MARK_WIDTH):
            data["width"] = self.width
        data.update(copy_json(self.extra))
        return data

    def __eq__(self, other) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return (
            self.view == other.view
            and self.kind == other.kind
            and self.width == other.width
            and _same_points(self.points, other.points)
            and self.extra == other.extra
        )

    __hash__ = None

    def __repr__(self) -> str:
        points = _shape(self.points)
        return f"Mark(view={self.view!r}, kind={self.kind!r}, points={points}, width={self.width!r})"


@dataclass(eq=False, repr=False)
class Part:
    """One generalized cylinder and its annotations.

    Parameters
    ----------
    name : unique non-empty name in the document
    alignment : ``{"front": (n, 2), "side": (n, 2)}`` float64 key points of the skeleton, n >= 2,
        corresponding by index; key point i's Y must agree in both views within 1 pixel (epipolar constraint)
    additions, erosions : lists of :class:`Stroke`
    marks : list of :class:`Mark`
    extra : unknown keys of the part object, written back in place; ``extra["alignment"]`` holds the unknown
        keys of the alignment object
    """

    name: str
    alignment: dict
    additions: list = field(default_factory=list)
    erosions: list = field(default_factory=list)
    marks: list = field(default_factory=list)
    extra: dict = field(default_factory=dict)
    _absent: frozenset = field(default=frozenset(), init=False)  # optional keys the file did not have

    def __post_init__(self) -> None:
        if isinstance(self.alignment, dict):
            self.alignment = {view: as_points(points) for view, points in self.alignment.items()}

    def problems(self, path: str, *, strict: bool) -> list[str]:
        """Every problem of this part on its own (names and the epipolar check are the document's)."""
        found = []
        if not isinstance(self.name, str) or not self.name:
            found.append(
                f"{path}.name: missing"
                if self.name is None
                else f"{path}.name: expected a non-empty string, got {show(self.name)}"
            )
        found += _alignment_problems(self.alignment, f"{path}.alignment")
        for key in STROKE_LISTS:
            items, kind = getattr(self, key), Mark if key == "marks" else Stroke
            if not isinstance(items, list):
                found.append(f"{path}.{key}: expected a list, got {show(items)}")
                continue
            for i, item in enumerate(items):
                if not isinstance(item, kind):
                    found.append(f"{path}.{key}[{i}]: expected a {kind.__name__}, got {type(item).__name__}")
                else:
                    found += item.problems(f"{path}.{key}[{i}]", strict=strict)
        found += extra_problems(self.extra, PART_KEYS, path, strict=strict, nested="alignment")
        return found

    def points_by_field(self, path: str):
        """Yield ``(field path, view, (n, 2) points)`` for the key points and every stroke and mark of a valid part."""
        for view in VIEWS:
            yield f"{path}.alignment.{view}", view, self.alignment[view]
        for key in STROKE_LISTS:
            for i, item in enumerate(getattr(self, key)):
                yield f"{path}.{key}[{i}].points", item.view, item.points

    def to_json(self) -> dict:
        """The part object of the file (empty lists the file did not have stay out)."""
        alignment = {view: self.alignment[view].tolist() for view in VIEWS}
        extra = copy_json(self.extra)
        alignment.update(extra.pop("alignment", {}))
        data = {"name": self.name, "alignment": alignment}
        for key in STROKE_LISTS:
            items = getattr(self, key)
            if items or key not in self._absent:
                data[key] = [item.to_json() for item in items]
        data.update(extra)
        return data

    def __eq__(self, other) -> bool:
        if not isinstance(other, Part):
            return NotImplemented
        return (
            self.name == other.name
            and self.extra == other.extra
            and _same_alignment(self.alignment, other.alignment)
            and all(getattr(self, key) == getattr(other, key) for key in STROKE_LISTS)
        )

    __hash__ = None

    def __repr__(self) -> str:
        counts = ", ".join(
            f"{key}={len(getattr(self, key))}" for key in STROKE_LISTS if isinstance(getattr(self, key), list)
        )
        key_points = len(self.alignment.get("front", ())) if isinstance(self.alignment, dict) else "?"
        return f"Part(name={self.name!r}, key_points={key_points}, {counts})"


def _alignment_problems(alignment, path: str) -> list[str]:
    if alignment is None:
        return [f"{path}: missing"]
    if not isinstance(alignment, dict):
        return [f'{path}: expected an object with "front" and "side" key points, got {show(alignment)}']
    found = []
    for view in VIEWS:
        if view not in alignment:
            found.append(f"{path}.{view}: missing")
        else:
            problem = points_problem(alignment[view], f"{path}.{view}", minimum=2, what="key points")
            found += [problem] if problem else []
    if not found:
        counts = {view: len(alignment[view]) for view in VIEWS}
        if counts["front"] != counts["side"]:
            found.append(f"{path}.side: {counts['side']} key points, front has {counts['front']}")
    found += [
        f"{path}.{view}: unknown view; put other keys in part.extra['alignment']"
        for view in alignment
        if view not in VIEWS
    ]
    return found


def _same_points(a, b) -> bool:
    if isinstance(a, np.ndarray) and isinstance(b, np.ndarray):
        return np.array_equal(a, b)
    return type(a) is type(b) and a == b


def _same_alignment(a, b) -> bool:
    if not (isinstance(a, dict) and isinstance(b, dict)):
        return a == b
    return a.keys() == b.keys() and all(_same_points(a[k], b[k]) for k in a)


def _shape(points) -> str:
    return f"<{points.shape[0]} points>" if isinstance(points, np.ndarray) and points.ndim == 2 else repr(points)
