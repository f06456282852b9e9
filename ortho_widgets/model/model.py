"""The reactive model: a document, its part meshes, the editing actions and their history, as traitlets.

No view lives here and nothing imports ipywidgets: the widgets observe these traits and call these
methods, and so can a notebook cell. Choices where the paper and the issue leave room (lock semantics,
stroke ids, what a failure keeps, which parts an edit re-runs) are in ``docs/design.md``.

Every point is in pixels of its own view's image: x right, y down, origin at the top-left corner.
"""

from __future__ import annotations

import copy
import itertools
import time
import weakref
from contextlib import contextmanager
from dataclasses import dataclass, fields, is_dataclass
from functools import partial
from pathlib import Path

import numpy as np
import trimesh
from traitlets import Bool, Dict, Enum, Float, HasTraits, Instance, Int, List, TraitError, Unicode, validate

from ..config import Resolution, flag
from ..document import Document, DocumentError, Part, ViewSpec
from ..document._fields import as_points, outside_problem, per_view
from ..geometry.cameras import VIEW_NAMES, other_view
from ..reconstruct import Reconstruction, concatenate, edge_field, reconstruct
from ..refinement.contacts import readers_in_views as read_changes
from ..refinement.settings import SETTINGS
from . import edits
from .edits import STROKE_LISTS
from .history import History

#: the active tool of the canvases (the paper's annotation modes, plus edit and eraser)
TOOLS = ("alignment", "edge", "background", "addition", "erosion", "edit", "eraser")
#: what :meth:`Model.add_stroke` adds: addition and erosion strokes, edge and background marks
STROKE_KINDS = tuple(STROKE_LISTS)
#: an error message lists at most this many of a document's problems
MAX_PROBLEMS = 3


class Rejected(Exception):
    """An action's input or result is invalid: the model keeps its state and sets ``Model.error``."""


class _Same(Instance):
    """An ``Instance`` trait that notifies whenever a different object is assigned.

    Documents compare by content (decoded pixels included) and meshes not at all: identity is both
    cheaper and what "changed" means for the model's immutable snapshots.
    """

    def set(self, obj, value) -> None:
        new = self._validate(obj, value)
        old = obj._trait_values.get(self.name, self.default_value)
        obj._trait_values[self.name] = new
        if old is not new:
            obj._notify_trait(self.name, old, new)


@dataclass(frozen=True)
class StrokeRef:
    """A stroke of the current document and its id, as :meth:`Model.strokes` lists them.

    Attributes
    ----------
    id : stable id (kept by undo, redo and :meth:`Model.relocate`; not written into the file)
    part : the part's name
    kind : ``"addition"``, ``"erosion"``, ``"edge"`` or ``"background"``
    view : ``"front"`` or ``"side"``
    points : (n, 2) read-only float64 pixels of that view
    width : the mark's width in pixels (None for addition and erosion strokes)
    """

    id: str
    part: str
    kind: str
    view: str
    points: np.ndarray
    width: float | None


class Model(HasTraits):
    """A document and its 3D model, kept up to date as the document is edited.

    Parameters
    ----------
    doc : :class:`~ortho_widgets.document.Document` (copied: the model owns its documents)
    samples, ring : the meshes' resolution (cross-sections along a skeleton, vertices per section)
    refine : run the local refinement (additions, erosions, marks, occlusion)
    follow_overlaps : with ``refine``, re-run with a changed part the parts whose refinement reads
        something else of it than before (:mod:`~ortho_widgets.refinement.contacts`), and theirs in turn
        while a re-run part's refined boundary moves, so that every mesh equals a full reconstruction's;
        False re-runs the changed parts only. Every re-run part sees the others as they are
        (``reconstruct(..., context=)``)

    Every action applies and re-runs the touched parts synchronously, or is rejected with :attr:`error`
    set and nothing changed; inside :meth:`hold` actions apply to :attr:`document` at once and the meshes
    follow once, when the outermost ``hold`` ends. Raises :class:`DocumentError` for an invalid document or
    one with a point outside its image; a document whose reconstruction fails raises that failure (there is
    no earlier mesh to keep).
    """

    #: (Document) the current document; never edited in place: each change publishes a new object whose
    #: unchanged parts, strokes and views are shared with the previous one (treat it as read-only)
    document = _Same(Document, read_only=True)
    #: (dict) part name -> closed ``trimesh.Trimesh``, in document order; an untouched part keeps its object
    parts = _Same(dict, read_only=True)
    #: (dict) part name -> :class:`~ortho_widgets.reconstruct.PartGeometry` (skeleton, radii, boundaries)
    geometry = _Same(dict, read_only=True)
    #: (trimesh.Trimesh) all parts in one mesh; reassigned once per settled change of :attr:`parts` (its faces
    #: array is read-only: merges with the same faces share it; copy the mesh to edit it in place)
    mesh = _Same(trimesh.Trimesh, read_only=True)
    #: (str or None) the selected part's name
    selection = Unicode(None, allow_none=True)
    #: (str or None) the selected stroke's id (see :meth:`strokes`)
    selected_stroke = Unicode(None, allow_none=True)
    #: (str) the canvases' active tool, one of :data:`TOOLS`
    tool = Enum(TOOLS, default_value="alignment")
    #: (bool) the epipolar lock: dragged key points keep their row (see :meth:`move_point`)
    lock = Bool(True)
    #: (list of str) the reconstruction's warnings for the current document, each naming its part or view
    warnings = List(Unicode(), read_only=True)
    #: (str) why the last action was rejected; "" when it applied
    error = Unicode("", read_only=True)
    #: (float) milliseconds the last settled change took, from the call to the new meshes
    last_update_ms = Float(0.0, read_only=True)
    #: (dict) milliseconds of the last settled change: the reconstruction's steps summed over its runs
    #: (``"edges"``, ``"skeletons"``, ``"boundaries"``, ``"sections"``, ``"mesh"``, ``"refine"``, ``"total"``)
    #: and ``"model"``,
    #: what the model added (checks, history, which parts to re-run, the merged mesh)
    timings = Dict(read_only=True)
    #: (list of str) the parts the last settled change reconstructed, in document order
    rerun = List(Unicode(), read_only=True)
    #: (int) increments once per settled change of the document (an action, a hold, an undo or a redo)
    revision = Int(0, read_only=True)
    #: (bool) there is a change to undo
    can_undo = Bool(False, read_only=True)
    #: (bool) there is a change to redo
    can_redo = Bool(False, read_only=True)

    def __init__(
        self,
        doc,
        *,
        samples: int = Resolution.samples,
        ring: int = Resolution.ring,
        refine: bool = True,
        follow_overlaps: bool = True,
    ) -> None:
        if not isinstance(doc, Document):
            raise TypeError(f"doc must be an ortho_widgets.document.Document, got {type(doc).__name__}")
        problems = doc.validate(allow_outside=True)
        if problems:
            raise DocumentError(problems)
        resolution = Resolution(samples, ring)  # checks them
        refine, follow_overlaps = flag(refine, "refine"), flag(follow_overlaps, "follow_overlaps")
        super().__init__()
        self._options = {"samples": resolution.samples, "ring": resolution.ring, "refine": refine}
        self._follow = refine and follow_overlaps
        self._history = History()
        self._ids: dict[int, tuple[weakref.ref, str]] = {}
        self._numbers = itertools.count()
        self._holding = 0
        self._held_labels: list[str] = []
        self._part_warnings: dict[str, list] = {}
        self._view_warnings: list[str] = []
        #: stroke id -> (view, points) it was relocated to, and the points it came from
        self._relocations: dict[str, tuple[str, np.ndarray, np.ndarray]] = {}
        own = doc.copy()
        edits.freeze(own)
        outside = _first_outside(own, None)
        if outside:
            raise DocumentError(outside)
        start = time.perf_counter()
        meshes, geometry, warnings, timings = self._reconstruct(own, set(own.part_names), None)
        self._settled = own
        self._publish(own, meshes, geometry, warnings, timings, start, count=False)

    # -- construction -------------------------------------------------------------------------------
    @classmethod
    def from_images(cls, front, side, *, origin=None, pixels_per_unit=None, flip: bool = False, **options) -> Model:
        """A model with no parts, from two drawings (arrays or image paths).

        ``origin`` and ``pixels_per_unit`` as :meth:`Document.from_images` (one value for both views or a
        ``{"front": ..., "side": ...}`` mapping); ``flip`` (True or False) for the side view; ``options`` go to
        :class:`Model`. Raises :class:`DocumentError` naming ``views.side.flip`` for a flip that is not a bool.
        """
        doc = Document.from_images(front, side, origin=origin, pixels_per_unit=pixels_per_unit)
        doc.views["side"].flip = flip
        doc.views["side"].__post_init__()  # a numpy bool becomes a bool; anything else fails validation
        return cls(doc, **options)

    @classmethod
    def sample(cls, **options) -> Model:
        """The bundled sample character (:func:`ortho_widgets.data.sample_document`)."""
        from ..data import sample_document

        return cls(sample_document(), **options)

    @classmethod
    def load(cls, path, *, allow_outside: bool = False, **options) -> Model:
        """A model of the document file ``path`` (:meth:`Document.load`); ``options`` go to :class:`Model`.

        ``allow_outside`` accepts image paths that leave the file's folder (``..``, absolute).
        """
        return cls(Document.load(path, allow_outside=allow_outside), **options)

    def save(self, path) -> None:
        """Write the document to ``path`` atomically (:meth:`Document.save`); the history is not saved."""
        self.document.save(Path(path))

    # -- reading ------------------------------------------------------------------------------------
    @property
    def history(self) -> History:
        """The undo and redo stacks (their labels name the actions, for tooltips)."""
        return self._history

    def strokes(self, part: str | None = None) -> list[StrokeRef]:
        """The addition, erosion and mark strokes of one part (or of every part), in document order."""
        parts = self.document.parts if part is None else [self.document.part(part)]
        found = []
        for item in parts:
            for key in ("additions", "erosions", "marks"):
                for stroke in getattr(item, key):
                    kind = stroke.kind if key == "marks" else key[:-1]
                    found.append(
                        StrokeRef(
                            self._id_of(stroke, kind),
                            item.name,
                            kind,
                            stroke.view,
                            stroke.points,
                            stroke.width if key == "marks" else None,
                        )
                    )
        return found

    def stroke(self, stroke_id: str) -> StrokeRef:
        """The stroke with id ``stroke_id``; ``KeyError`` naming the known ids if none has it."""
        for ref in self.strokes():
            if ref.id == stroke_id:
                return ref
        known = ", ".join(ref.id for ref in self.strokes()) or "none"
        raise KeyError(f"stroke_id: no stroke {stroke_id!r} in the document; the strokes are {known}")

    def unique_name(self, base: str = "part") -> str:
        """``base``, or ``base_2``, ``base_3``...: the first name no part has."""
        return edits.unique_name(base, self.document.part_names)

    # -- parts --------------------------------------------------------------------------------------
    def add_part(self, name: str | None, front=None, side=None) -> str | None:
        """Add a part from its alignment key points in one view or both.

        Parameters
        ----------
        name : a new part name (None: :meth:`unique_name`)
        front, side : (n, 2) key points, n >= 2, inside their image. Given one view alone, the other view's
            key points are generated as the paper does: on the same (epipolar) rows, at columns guessed from
            that drawing (:func:`~ortho_widgets.model.edits.guess_columns`). Given both, they must
            correspond by index and agree on rows within 1 pixel.

        Returns the name and selects the part, or None when rejected (:attr:`error` says why).
        """
        name = self.unique_name() if name is None else name

        def build(doc):
            self._check_new_name(name, doc)
            if front is None and side is None:
                raise Rejected("give the key points of the front view, the side view or both")
            given = {
                view: None if points is None else self._points(doc, view, points, view, minimum=2)
                for view, points in (("front", front), ("side", side))
            }
            if given["front"] is not None and given["side"] is not None:
                if len(given["front"]) != len(given["side"]):
                    raise Rejected(
                        f"side: {len(given['side'])} key points, front has {len(given['front'])}; "
                        "they correspond by index"
                    )
            else:
                view = "front" if given["front"] is not None else "side"
                given[other_view(view)] = self._generated(doc, view, given[view])
            return edits.with_parts(doc, [*doc.parts, Part(name, given)])

        return name if self._apply(f"add part {name!r}", build, select=name) else None

    def set_alignment(self, name: str, view: str, points) -> bool:
        """Replace the key points of part ``name`` in ``view``.

        The other view follows: with as many key points it keeps its columns and takes the new rows (the
        epipolar rows); with another count it is generated again as in :meth:`add_part`.
        Returns True, or False when rejected.
        """
        self._check_view(view)

        def build(doc):
            part = doc.part(name)
            new = self._points(doc, view, points, "points", minimum=2)
            other = other_view(view)
            if len(new) == len(part.alignment[other]):
                follow = np.array(part.alignment[other])
                follow[:, 1] = doc.cameras.epipolar_row(view, new)
                follow = self._points(doc, other, follow, f"the {other} key points on the new rows", minimum=2)
            else:
                follow = self._generated(doc, view, new)
            return edits.replace_part(doc, name, edits.part_with(part, alignment={view: new, other: follow}))

        return self._apply(f"set alignment of {name!r}", build)

    def move_point(self, name: str, view: str, index: int, xy, lock: bool = True) -> bool:
        """Move key point ``index`` of part ``name`` in ``view`` to the pixel ``xy``.

        With ``lock`` (the epipolar lock) the point keeps its row: only x changes, in either view, so the
        two views stay in correspondence and the 2D drag becomes the paper's 1D edit. Without it the point
        goes to ``xy`` and the corresponding key point of the other view moves to the new epipolar row
        (keeping its column), so the constraint still holds. ``index`` counts from 0 (negative from the end).
        Returns True, or False when rejected.
        """
        self._check_view(view)

        def build(doc):
            part = doc.part(name)
            here = part.alignment[view]
            i = _index(index, len(here), "index")
            if np.ndim(xy) != 1 or len(xy) != 2:
                raise Rejected(f"xy: expected one pixel point [x, y], got {xy!r}")
            target = self._points(doc, view, [xy], "xy", minimum=1)[0]
            moved = np.array(here)
            moved[i, 0] = target[0]
            alignment = dict(part.alignment)
            if not lock:
                moved[i, 1] = target[1]
                other = other_view(view)
                follow = np.array(part.alignment[other])
                follow[i, 1] = doc.cameras.epipolar_row(view, moved[i : i + 1])[0]
                alignment[other] = self._points(doc, other, follow, f"the {other} key point on the new row", minimum=2)
            alignment[view] = edits.frozen(moved)
            return edits.replace_part(doc, name, edits.part_with(part, alignment=alignment))

        return self._apply(f"move key point {index} of {name!r}", build)

    def remove_part(self, name: str) -> bool:
        """Remove part ``name`` and its strokes. Returns True (an unknown name raises ``KeyError``)."""

        def build(doc):
            doc.part(name)
            return edits.with_parts(doc, [part for part in doc.parts if part.name != name])

        return self._apply(f"remove part {name!r}", build)

    def rename_part(self, old: str, new: str) -> str | None:
        """Rename part ``old`` to ``new`` (a new, non-empty name); its strokes keep their ids.

        Returns ``new`` (selected if ``old`` was), or None when rejected.
        """

        if new == old and old in self.document.part_names:
            return new  # already its name: nothing to do

        def build(doc):
            part = doc.part(old)
            self._check_new_name(new, doc)
            return edits.replace_part(doc, old, edits.part_with(part, name=new))

        select = new if self.selection == old else self.selection
        return new if self._apply(f"rename {old!r} to {new!r}", build, select=select) else None

    def mirror_part(self, name: str, new_name: str | None = None) -> str | None:
        """Add the mirror image of part ``name`` across the symmetry plane X = 0.

        Front points go to ``2 ox - x`` (``ox`` the front origin column), side points stay. The name is
        ``new_name`` or :func:`~ortho_widgets.model.edits.mirror_name` (``arm_r`` -> ``arm_l``, else
        ``name_mirror``). Returns the new name and selects it, or None when rejected.
        """
        # an unknown name (3, a typo) is rejected by the lookup, before a mirror name is made of it
        known = name in self.document.part_names
        chosen = new_name if new_name is not None or not known else edits.mirror_name(name, self.document.part_names)

        def build(doc):
            part = doc.part(name)
            self._check_new_name(chosen, doc)
            mirror = edits.mirror_part(part, chosen, doc.views["front"].origin[0])
            self._points(doc, "front", mirror.alignment["front"], "the mirrored front key points", minimum=2)
            for key in ("additions", "erosions", "marks"):
                for stroke in getattr(mirror, key):
                    self._points(doc, stroke.view, stroke.points, f"the mirrored {key[:-1]}", minimum=2)
            return edits.with_parts(doc, [*doc.parts, mirror])

        return chosen if self._apply(f"mirror {name!r}", build, select=chosen) else None

    # -- strokes ------------------------------------------------------------------------------------
    def add_stroke(self, name: str, kind: str, view: str, points, *, width: float | None = None) -> str | None:
        """Add a stroke of ``kind`` (:data:`STROKE_KINDS`) to part ``name`` in ``view``.

        ``points`` : (n, 2) pixels, n >= 2, inside the image; ``width`` : pixels either side, marks only
        (default :data:`~ortho_widgets.document.MARK_WIDTH`).
        Returns the stroke's id, or None when rejected.
        """
        if kind not in STROKE_LISTS:
            raise ValueError(f"kind: expected one of {', '.join(STROKE_KINDS)}, got {kind!r}")
        self._check_view(view)
        if width is not None and STROKE_LISTS[kind] != "marks":
            raise ValueError(f"width: only edge and background marks have a width, not {kind} strokes")
        created = []

        def build(doc):
            part = doc.part(name)
            stroke = edits.new_stroke(kind, view, self._points(doc, view, points, "points", minimum=2), width)
            created.append(stroke)
            key = STROKE_LISTS[kind]
            return edits.replace_part(doc, name, edits.part_with(part, **{key: [*getattr(part, key), stroke]}))

        if not self._apply(f"add {kind} stroke to {name!r}", build):
            return None
        return self._id_of(created[0], kind)

    def remove_stroke(self, stroke_id: str) -> bool:
        """Remove the stroke ``stroke_id`` (an unknown id raises ``KeyError``). Returns True."""

        def build(doc):
            part, key, position, _ = self._find(doc, stroke_id)
            items = list(getattr(part, key))
            del items[position]
            return edits.replace_part(doc, part.name, edits.part_with(part, **{key: items}))

        return self._apply(f"remove stroke {stroke_id}", build)

    def move_stroke_point(self, stroke_id: str, index: int, xy) -> bool:
        """Move vertex ``index`` of stroke ``stroke_id`` to the pixel ``xy`` (the edit tool). Returns True or False."""

        def build(doc):
            part, key, position, stroke = self._find(doc, stroke_id)
            i = _index(index, len(stroke.points), "index")
            moved = np.array(stroke.points)
            moved[i] = self._points(doc, stroke.view, [xy], "xy", minimum=1)[0]
            return self._with_stroke(
                doc, part, key, position, stroke_id, edits.stroke_with(stroke, stroke.view, edits.frozen(moved))
            )

        return self._apply(f"move a point of stroke {stroke_id}", build)

    def relocate(self, stroke_id: str) -> bool:
        """Move stroke ``stroke_id`` to the other view (front <-> side), keeping its id.

        Rows are kept (epipolar rows); each point keeps its horizontal offset from the part's skeleton
        (:func:`~ortho_widgets.model.edits.relocate_points`). Relocating a stroke back, unchanged since it was
        relocated, returns it exactly to the points it had (the mapping alone is not its own inverse where
        the skeleton turns differently in the two views). Returns True, or False when rejected.
        """
        moved = {}

        def build(doc):
            part, key, position, stroke = self._find(doc, stroke_id)
            other = other_view(stroke.view)
            there = self._relocations.get(stroke_id)
            if there is not None and there[0] == stroke.view and np.array_equal(there[1], stroke.points):
                points = there[2]
            else:
                points = edits.relocate_points(stroke.points, stroke.view, part, doc.cameras)
                points = self._points(doc, other, points, f"the relocated stroke in the {other} view", minimum=2)
            moved.update(view=other, points=points, before=stroke.points)
            return self._with_stroke(doc, part, key, position, stroke_id, edits.stroke_with(stroke, other, points))

        if not self._apply(f"relocate stroke {stroke_id}", build):
            return False
        self._relocations[stroke_id] = (moved["view"], moved["points"], moved["before"])
        return True

    # -- views --------------------------------------------------------------------------------------
    def set_images(self, front=None, side=None) -> bool:
        """Replace the drawing of one view or both (image arrays or file paths); calibrations stay.

        Returns True, or False when rejected (an image that cannot be read).
        """
        if front is None and side is None:
            raise ValueError("set_images: give a front image, a side image or both")

        def build(doc):
            views = dict(doc.views)
            for view, image in (("front", front), ("side", side)):
                if image is not None:
                    views[view] = _new_view(image, doc.views[view], view)
            return edits.with_views(doc, views)

        return self._apply("set images", build)

    def set_calibration(self, *, origin=None, pixels_per_unit=None, flip: bool | None = None) -> bool:
        """Change where the drawings sit in the world (:class:`~ortho_widgets.document.ViewSpec`).

        Parameters
        ----------
        origin : (x, y) pixel of the world origin for both views, or ``{"front": (x, y), "side": (x, y)}``
        pixels_per_unit : float for both views, or a per-view mapping
        flip : the side drawing faces the other way (h = +Z)

        Points stay on their pixels, so key points must still agree on rows (the epipolar constraint)
        under the new calibration. Returns True, or False when rejected.
        """
        if origin is None and pixels_per_unit is None and flip is None:
            raise ValueError("set_calibration: give origin, pixels_per_unit or flip")

        def build(doc):
            views = {}
            for view in VIEW_NAMES:
                spec = copy.copy(doc.views[view])
                try:  # a per-view mapping without a view's entry is rejected like any bad calibration
                    if origin is not None:
                        spec.origin = per_view(origin, view, "origin")
                    if pixels_per_unit is not None:
                        spec.pixels_per_unit = per_view(pixels_per_unit, view, "pixels_per_unit")
                except DocumentError as problem:
                    raise Rejected(str(problem)) from None
                if flip is not None and view == "side":
                    spec.flip = flip
                spec.__post_init__()
                views[view] = spec
            return edits.with_views(doc, views)

        return self._apply("set calibration", build)

    def set_document(self, doc) -> bool:
        """Replace the whole document (the studio's Load); undoable. Returns True, or False when rejected."""
        if not isinstance(doc, Document):
            raise TypeError(f"doc must be an ortho_widgets.document.Document, got {type(doc).__name__}")

        def build(_):
            own = doc.copy()
            edits.freeze(own)
            return own

        return self._apply("set document", build)

    # -- selection ----------------------------------------------------------------------------------
    def select(self, name: str | None = None, stroke: str | None = None) -> None:
        """Select part ``name`` (None: nothing), or stroke ``stroke`` and its part."""
        if stroke is not None:
            name = self.stroke(stroke).part
        with self.hold_trait_notifications():
            self.selection = name
            self.selected_stroke = stroke

    @validate("selection")
    def _valid_selection(self, proposal):
        name = proposal["value"]
        if name is not None and name not in self.document.part_names:
            known = ", ".join(map(repr, self.document.part_names)) or "none"
            raise TraitError(f"selection: no part named {name!r}; the parts are {known}")
        return name

    @validate("selected_stroke")
    def _valid_selected_stroke(self, proposal):
        stroke_id = proposal["value"]
        if stroke_id is not None and self._find(self.document, stroke_id, missing=None) is None:
            raise TraitError(f"selected_stroke: no stroke {stroke_id!r} in the document")
        return stroke_id

    # -- history ------------------------------------------------------------------------------------
    def undo(self) -> bool:
        """Restore the document before the last settled change. Returns False when there is none."""
        return self._travel(self._history.undo_target(), self._history.back, "undo")

    def redo(self) -> bool:
        """Restore the document the last undo left. Returns False when there is none."""
        return self._travel(self._history.redo_target(), self._history.forward, "redo")

    @contextmanager
    def hold(self):
        """Coalesce the actions inside into one update and one undo step (a drag, a burst of edits).

        Inside, each action is checked and applied to :attr:`document` at once (the canvases can follow);
        the meshes, :attr:`revision` and the history change once, when the outermost ``hold`` ends. If that
        final reconstruction fails, the document returns to what it was before the hold and :attr:`error`
        says why; otherwise :attr:`error` keeps what the last action inside said (a rejection outlives the
        hold). Holds nest; undo and redo are not allowed inside one. If the block raises, what it
        applied is still settled (nothing the user did is lost) and the exception propagates.
        """
        if not self._holding:
            self._held_labels = []
        self._holding += 1
        try:
            yield self
        finally:
            self._holding -= 1
            if not self._holding and self.document is not self._settled:
                labels = list(dict.fromkeys(self._held_labels))
                label = labels[0] if len(labels) == 1 else f"{len(self._held_labels)} edits"
                commit = partial(self._history.record, label=label)
                self._settle(self.document, label, time.perf_counter(), commit, error=self.error)

    def discard_held(self) -> None:
        """Inside :meth:`hold`: drop what the actions inside applied so far, so that the hold ends with no
        change and no undo step (a drag cancelled with Escape). Outside a hold it does nothing."""
        if self._holding and self.document is not self._settled:
            self._held_labels = []
            self._publish_document(self._settled, False, self.error)

    def dismiss_error(self) -> None:
        """Clear :attr:`error` once a view has shown it and the user starts something new."""
        self.set_trait("error", "")

    # -- internals: applying changes -----------------------------------------------------------------
    def _apply(self, label: str, build, *, select=False) -> bool:
        """Build the new document from the current one, check it, and settle it (or hold it)."""
        start = time.perf_counter()
        current = self.document
        try:
            new = build(current)
            self._check(current, new)
        except Rejected as problem:
            self._reject(f"{label}: {problem}")
            return False
        if self._holding:
            self._publish_document(new, select)
            self._held_labels.append(label)
            return True
        return self._settle(new, label, start, partial(self._history.record, label=label), select=select)

    def _travel(self, target, step, label: str) -> bool:
        if self._holding:
            raise RuntimeError(f"{label} inside Model.hold(): end the hold first")
        if target is None:
            return False
        return self._settle(target, label, time.perf_counter(), step)

    def _check(self, old, new) -> None:
        """Raise :class:`Rejected` with the document's problems in what ``new`` changed.

        An action's own points are bounded to the image by :meth:`_points`; a new view (a smaller drawing) or
        a new document can leave existing points outside, so those are checked here, all of them.
        """
        changed, _ = edits.changed_parts(old, new)
        whole = len(changed) == len(new.parts) or old.views is not new.views
        if whole:
            problems = new.validate(allow_outside=True)
        else:  # only the touched parts: a drag stays cheap however many parts there are
            touched = [part for part in new.parts if part.name in set(changed)]
            problems = Document(new.views, touched).validate(allow_outside=True)
            index = {j: new.part_names.index(part.name) for j, part in enumerate(touched)}
            problems = [_reindex(problem, index) for problem in problems]
        if problems:
            more = f" (and {len(problems) - MAX_PROBLEMS} more)" if len(problems) > MAX_PROBLEMS else ""
            raise Rejected("; ".join(problems[:MAX_PROBLEMS]) + more)
        outside = _first_outside(new, None) if whole else None
        if outside:
            raise Rejected(outside)

    def _settle(self, new, label: str, start: float, commit, select=False, error: str = "") -> bool:
        """Reconstruct what ``new`` changed since the settled document and publish it; False if that failed.

        ``commit(base)`` updates the history with the document ``base`` the change leaves, before publishing;
        ``error`` is what :attr:`error` then says (a rejection inside a hold outlives it).
        """
        base = self._settled
        changed, removed = edits.changed_parts(base, new)
        names = new.part_names
        parts, geometry = dict(self.parts), dict(self.geometry)  # the latest of every part
        run, pending, first_run, timings, warnings = set(), set(changed), set(changed), {}, []
        sources = {name: self.geometry[name] for name in removed}  # part -> its state its readers saw
        try:
            if self._follow and sources:  # what read a removed part runs with the changed parts
                pending |= self._readers(sources, geometry, new, base, exclude=pending)
                sources = {}
            while pending:
                meshes, fresh, more, spent = self._reconstruct(new, pending, Reconstruction(parts, geometry))
                for step, ms in spent.items():
                    timings[step] = timings.get(step, 0.0) + ms
                warnings = [entry for entry in warnings if not _named(entry[1], pending)] + more
                for name in pending:
                    # a changed part is read differently; another only if its refined boundary moved
                    if name in first_run or _boundary_moved(fresh[name], geometry[name]):
                        sources[name] = geometry.get(name)
                first_run -= pending
                parts.update(meshes)
                geometry.update(fresh)
                run |= pending
                pending = self._readers(sources, geometry, new, base, exclude=pending) if self._follow else set()
                sources = {}
        except Exception as failure:  # noqa: BLE001 - any failure keeps the last good meshes
            if self.document is not base:
                self._publish_document(base, False)
            self._reject(
                f"{label}: the reconstruction failed, the change was not applied ({type(failure).__name__}: {failure})"
            )
            return False
        commit(base)
        self._settled = new
        for name in removed:
            self._part_warnings.pop(name, None)
        # a part re-run only as a reader keeps its mesh object when the mesh came out the same, and its
        # geometry object when all of that did too (the next edit's caches, keyed by identity, still answer)
        same = {name for name in run.difference(changed) if _same_mesh(parts[name], self.parts[name])}
        parts = {name: self.parts[name] if name in same else parts[name] for name in names}
        kept = {name for name in same if _same_values(geometry[name], self.geometry[name])}
        geometry = {name: self.geometry[name] if name in kept else geometry[name] for name in names}
        self._publish(new, parts, geometry, warnings, timings, start, run=run, select=select, error=error)
        return True

    @staticmethod
    def _readers(sources: dict, geometry: dict, doc, base, *, exclude) -> set:
        """The parts of ``doc`` (not in ``exclude``) whose refinement reads something else of the
        ``sources`` (name -> its earlier :class:`PartGeometry`, None if it did not exist) than before;
        ``geometry`` has every part's latest (:mod:`~ortho_widgets.refinement.contacts`)."""
        names = doc.part_names
        candidates = [name for name in names if name not in exclude]
        if not sources or not candidates:
            return set()
        position = {name: float(i) for i, name in enumerate(names)}
        for name in sources:  # a removed part keeps its place among the others (turns tie-break by it)
            if name not in position:
                before = [n for n in base.part_names[: base.part_names.index(name)] if n in position]
                position[name] = (position[before[-1]] if before else -1.0) + 0.5
        readers, present, cameras = np.zeros(len(candidates), bool), set(names), doc.cameras
        margins = tuple(SETTINGS.depth_margin_px / cameras[view].pixels_per_unit for view in VIEW_NAMES)
        contacts = [[geometry[name].contacts[view] for name in candidates] for view in VIEW_NAMES]
        for name, earlier in sources.items():
            now = tuple(geometry[name].contacts[view] for view in VIEW_NAMES) if name in present else None
            was = None if earlier is None else tuple(earlier.contacts[view] for view in VIEW_NAMES)
            readers |= read_changes(
                contacts,
                [position[n] for n in candidates],
                (was, position[name]),
                (now, position[name]),
                SETTINGS,
                margins=margins,
            )
        return {name for name, flag in zip(candidates, readers, strict=True) if flag}

    def _reconstruct(self, doc, names, context) -> tuple[dict, dict, list, dict]:
        """(meshes, geometry, [(names, warning)], timings) of the parts ``names`` of ``doc``; the
        :class:`Reconstruction` ``context`` (or None) stands for the parts not re-run (they still hide
        and twin)."""
        if not names:
            return {}, {}, [], {}
        ordered = [name for name in doc.part_names if name in names]
        result = reconstruct(doc, parts=ordered, context=context, check=False, **self._options)
        return result.parts, result.geometry, [(ordered, message) for message in result.warnings], result.timings

    def _publish(
        self, doc, parts, geometry, warnings, timings, start, *, run=None, select=False, count=True, error: str = ""
    ) -> None:
        """Set every trait of a settled change (:attr:`error` to ``error``), then notify (each trait once)."""
        names = doc.part_names
        run = set(names) if run is None else run
        self._file_warnings(warnings, run)
        listed = [m for name in names for m in self._part_warnings.get(name, [])]
        mesh = concatenate(list(parts.values()))
        elapsed = (time.perf_counter() - start) * 1e3
        with self.hold_trait_notifications():
            self._publish_document(doc, select, error)
            self.set_trait("parts", parts)
            self.set_trait("geometry", geometry)
            self.set_trait("mesh", mesh)
            self.set_trait("warnings", list(dict.fromkeys(self._view_warnings + listed)))
            self.set_trait("last_update_ms", elapsed)
            self.set_trait("timings", {**timings, "model": elapsed - timings.get("total", 0.0)})
            self.set_trait("rerun", [name for name in names if name in run])
            if count:
                self.set_trait("revision", self.revision + 1)
            self.set_trait("can_undo", self._history.undo_target() is not None)
            self.set_trait("can_redo", self._history.redo_target() is not None)

    def _publish_document(self, doc, select, error: str = "") -> None:
        """Show ``doc`` (settled or held) with :attr:`error` ``error`` and keep the selection valid in it."""
        with self.hold_trait_notifications():
            self.set_trait("document", doc)
            self.set_trait("error", error)
            names = set(doc.part_names)
            if select is not False:
                self.selection = select if select in names else None
            elif self.selection is not None and self.selection not in names:
                self.selection = None
            if self.selected_stroke is not None and self._find(doc, self.selected_stroke, missing=None) is None:
                self.selected_stroke = None

    def _reject(self, message: str) -> None:
        self.set_trait("error", message)

    def _file_warnings(self, warnings, run) -> None:
        """Replace the warnings of the re-run parts with this run's: a message goes to the parts it names
        (``'name'`` quoted, as the pipeline writes them), the rest (about a view) replace the view warnings."""
        if not run:
            return
        for name in run:
            self._part_warnings[name] = []
        general = []
        for names, message in warnings:
            owners = _named(message, names)
            for name in owners:
                self._part_warnings[name].append(message)
            if not owners:
                general.append(message)
        self._view_warnings = list(dict.fromkeys(general))

    # -- internals: strokes ---------------------------------------------------------------------------
    def _id_of(self, stroke, kind: str) -> str:
        """The stable id of a stroke object: assigned on first sight, shared by the copies that keep it."""
        key = id(stroke)
        entry = self._ids.get(key)
        if entry is not None and entry[0]() is stroke:
            return entry[1]
        stroke_id = f"{kind}-{next(self._numbers)}"
        self._register(stroke, stroke_id)
        return stroke_id

    def _register(self, stroke, stroke_id: str) -> None:
        key, ids = id(stroke), self._ids

        def forget(ref, key=key):
            if ids.get(key, (None,))[0] is ref:
                del ids[key]

        ids[key] = (weakref.ref(stroke, forget), stroke_id)

    def _find(self, doc, stroke_id: str, missing=KeyError):
        """(part, list key, position, stroke) of ``stroke_id`` in ``doc``; raises KeyError, or returns ``missing``."""
        for part in doc.parts:
            for key in ("additions", "erosions", "marks"):
                for position, stroke in enumerate(getattr(part, key)):
                    entry = self._ids.get(id(stroke))
                    if entry is not None and entry[1] == stroke_id and entry[0]() is stroke:
                        return part, key, position, stroke
        if missing is KeyError:
            self.stroke(stroke_id)  # raises the KeyError that lists the ids
        return missing

    def _with_stroke(self, doc, part, key, position, stroke_id, stroke):
        """``doc`` with stroke ``position`` of ``part.key`` replaced by ``stroke``, which keeps ``stroke_id``."""
        self._register(stroke, stroke_id)
        items = list(getattr(part, key))
        items[position] = stroke
        return edits.replace_part(doc, part.name, edits.part_with(part, **{key: items}))

    # -- internals: checks ----------------------------------------------------------------------------
    def _points(self, doc, view: str, points, what: str, *, minimum: int) -> np.ndarray:
        """(n, 2) read-only float64 pixels inside ``view``'s image, or :class:`Rejected` naming ``what``."""
        numbers = as_points(points)  # strings and booleans stay as they are
        if not isinstance(numbers, np.ndarray) or numbers.dtype != np.float64:
            raise Rejected(
                f"{what}: expected (n, 2) pixel points [[x, y], ...] of numbers (not strings or booleans), "
                f"got {points!r:.60}"
            )
        array = np.array(numbers)
        if array.ndim != 2 or array.shape[1] != 2:
            raise Rejected(f"{what}: expected (n, 2) pixel points [[x, y], ...], got shape {array.shape}")
        if len(array) < minimum:
            raise Rejected(f"{what}: needs at least {minimum} points, got {len(array)}")
        bad = np.flatnonzero(~np.isfinite(array).all(axis=1))
        if bad.size:
            raise Rejected(f"{what}: point {bad[0]} is {array[bad[0]].tolist()}, not finite numbers")
        outside = outside_problem(array, doc.views[view].shape, view, what)
        if outside:
            raise Rejected(outside)
        array.setflags(write=False)
        return array

    def _generated(self, doc, view: str, points: np.ndarray) -> np.ndarray:
        """The other view's key points for ``points`` of ``view``: same rows, guessed columns."""
        other = other_view(view)
        spec = doc.views[other]
        rows = doc.cameras.epipolar_row(view, points)
        columns = edits.guess_columns(edge_field(spec.pixels), spec.origin[0], rows)
        return self._points(
            doc, other, np.column_stack((columns, rows)), f"the generated {other} key points", minimum=2
        )

    @staticmethod
    def _check_view(view) -> None:
        if view not in VIEW_NAMES:
            raise ValueError(f"view: expected 'front' or 'side', got {view!r}")

    @staticmethod
    def _check_new_name(name, doc) -> None:
        if not isinstance(name, str) or not name:
            raise Rejected(f"name: expected a non-empty string, got {name!r}")
        if name in doc.part_names:
            raise Rejected(f"name: a part is already called {name!r}")

    def __repr__(self) -> str:
        names = self.document.part_names
        shown = ", ".join(map(repr, names[:5])) + (", ..." if len(names) > 5 else "")
        return f"Model(parts=[{shown}], revision={self.revision}, error={self.error!r})"


def _index(index, count: int, what: str) -> int:
    """``index`` as a position in a sequence of ``count`` (negative from the end); IndexError if out of range."""
    if isinstance(index, bool) or not isinstance(index, (int, np.integer)):
        raise TypeError(f"{what}: expected an integer, got {index!r}")
    if not -count <= index < count:
        raise IndexError(f"{what}: {index} is out of range for {count} points")
    return int(index) % count


def _first_outside(doc, names) -> str | None:
    """The problem of the first point of the parts ``names`` of ``doc`` (None: all; key points, then strokes)
    outside its image; None if every point is inside."""
    problems = doc.image_problems(names)
    return problems[0] if problems else None


def _reindex(problem: str, index: dict) -> str:
    """A problem of the touched-parts document with its ``parts[j]`` path given the real index."""
    if problem.startswith("parts["):
        j = int(problem[6 : problem.index("]")])
        return f"parts[{index[j]}]{problem[problem.index(']') + 1 :]}"
    return problem


def _same_mesh(a: trimesh.Trimesh, b: trimesh.Trimesh) -> bool:
    """The two meshes have the same vertices and faces, exactly."""
    return np.array_equal(a.vertices, b.vertices) and np.array_equal(a.faces, b.faces)


def _same_values(a, b) -> bool:
    """Whether ``a`` and ``b`` hold the same values bit for bit: arrays (shape, dtype and bytes), dicts, lists,
    tuples and dataclasses of them (a :class:`PartGeometry`, its :class:`Contacts` and silhouettes), other values by
    ``repr`` (a float's is exact: -0.0 and 0.0 differ, NaN is NaN)."""
    if a is b:
        return True
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_same_values(a[key], b[key]) for key in a)
    if isinstance(a, list | tuple):  # (not by repr: numpy shortens a long array's)
        return type(a) is type(b) and len(a) == len(b) and all(map(_same_values, a, b))
    if is_dataclass(a):
        return type(a) is type(b) and all(
            _same_values(getattr(a, field.name), getattr(b, field.name)) for field in fields(a)
        )
    return type(a) is type(b) and repr(a) == repr(b)


def _boundary_moved(new, old) -> bool:
    """Whether a part's refined boundary (its :class:`PartGeometry` ``new`` against ``old``) changed."""
    if old is None or old.positions.shape != new.positions.shape:
        return True
    return any(not np.array_equal(new.distances[view], old.distances[view], equal_nan=True) for view in VIEW_NAMES)


def _named(message: str, names) -> list:
    """The ``names`` a pipeline message names (it quotes them with ``repr``)."""
    return [name for name in names if repr(name) in message]


def _new_view(image, old: ViewSpec, view: str) -> ViewSpec:
    """A view of ``image`` (array or path) with ``old``'s calibration; :class:`Rejected` if it cannot be read."""
    try:
        if isinstance(image, np.ndarray):
            spec = ViewSpec.from_array(image, old.origin, old.pixels_per_unit, flip=old.flip)
        else:
            file = Path(image).absolute()
            spec = ViewSpec(file.name, old.origin, old.pixels_per_unit, old.flip, base_dir=file.parent)
            _ = spec.pixels  # decodes now, so a bad file is rejected here
    except DocumentError as problem:
        raise Rejected(f"{view}: {problem}") from None
    spec.extra = copy.deepcopy(old.extra)
    return spec
