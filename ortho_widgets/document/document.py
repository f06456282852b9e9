"""The document: two views and the parts annotated on them; loading, validating and atomic saving.

The format is the spec ``document-v1.md``; ``docs/method.md`` lists the choices made here.
"""

from __future__ import annotations

import copy
import json
import os
import secrets
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..geometry.cameras import Camera, StereoPair
from ._fields import VIEWS, copy_json, extra_problems, outside_problem, per_view, show
from .annotations import MARK_KEYS, MARK_WIDTH, PART_KEYS, STROKE_KEYS, STROKE_LISTS, Mark, Part, Stroke
from .errors import DocumentError, UnknownPartError
from .views import VIEW_KEYS, ViewSpec

#: the ``format`` value of every document file
FORMAT = "ortho-widgets"
#: the newest format version this package reads and the one it writes
VERSION = 1
DOCUMENT_KEYS = ("format", "version", "views", "parts")
#: key point i's world Y seen from the front and from the side may differ by this many pixels of the finer view (spec)
EPIPOLAR_TOLERANCE_PX = 1.0
#: slack on the tolerance for floating-point round-off in the pixel -> world conversion
_ROUNDOFF = 1e-9


@dataclass(eq=False, repr=False)
class Document:
    """Everything a user made: the two views and the annotated parts.

    Parameters
    ----------
    views : ``{"front": ViewSpec, "side": ViewSpec}``
    parts : list of :class:`Part`, names unique
    base_dir : the document's folder: relative image paths of views without their own ``base_dir`` are
        relative to it (the current directory when None). Not part of the content (``==`` ignores it).
    extra : unknown top-level keys, written back in place; ``extra["views"]`` holds unknown entries of the
        views object
    """

    views: dict
    parts: list = field(default_factory=list)
    base_dir: Path | None = None
    extra: dict = field(default_factory=dict)
    _absent: frozenset = field(default=frozenset(), init=False)  # optional keys the file did not have

    def __post_init__(self) -> None:
        if self.base_dir is not None:
            self.base_dir = Path(self.base_dir)
        if isinstance(self.views, dict):
            for name, view in self.views.items():
                if isinstance(view, ViewSpec):
                    view._name = f"views.{name}"
                    if view.base_dir is None:
                        view.base_dir = self.base_dir

    # -- construction ---------------------------------------------------------------------------------
    @classmethod
    def load(cls, path, *, allow_outside: bool = False, strict: bool = False, check_images: bool = True) -> Document:
        """Read a document file.

        Parameters
        ----------
        path : the ``.json`` file; relative image paths are relative to its folder
        allow_outside : accept image paths that leave the folder (``..``, absolute)
        strict : unknown keys are errors
        check_images : image files must exist and embedded images must be base64 PNG (neither is decoded
            until :attr:`ViewSpec.pixels`); pass False to read the annotations of a document whose images are missing

        Raises :class:`DocumentError` listing every problem; ``OSError`` when the file cannot be read.
        """
        path = Path(path)
        return cls.from_dict(
            _read_json(path),
            base_dir=path.parent.absolute(),
            allow_outside=allow_outside,
            strict=strict,
            check_images=check_images,
        )

    @classmethod
    def check(cls, path, *, allow_outside: bool = False, strict: bool = False) -> list[str]:
        """Every problem of a document file, each ``"field.path: problem"``; empty when it loads and every
        point lies inside its image (what ``ortho-widgets validate`` prints).

        The format's problems (as :meth:`load`) and the images' (as :meth:`image_problems`: each image
        decodes, every point inside it) together: the points of every part the format accepts are checked
        against every image that decodes, even when some other field is wrong. Options as :meth:`load`;
        ``OSError`` when the file cannot be read.
        """
        path = Path(path)
        try:
            data = _read_json(path)
        except DocumentError as error:
            return error.problems
        doc, problems = _parsed(
            data, path.parent.absolute(), allow_outside=allow_outside, strict=strict, check_images=True
        )
        if doc is None:
            return problems
        # the parts whose points parsed and passed (a wrong name does not stop its points being checked)
        wrong = tuple(p.split(": ", 1)[0] for p in problems if not p.split(": ", 1)[0].endswith(".name"))
        parts = doc.parts if isinstance(doc.parts, list) else []
        sound = [
            i
            for i, part in enumerate(parts)
            if isinstance(part, Part) and not any(_under(field, (f"parts[{i}]",)) for field in wrong)
        ]
        problems += doc._image_problems(sound)
        return list(dict.fromkeys(problems))

    @classmethod
    def from_dict(
        cls,
        data,
        *,
        base_dir=None,
        allow_outside: bool = False,
        strict: bool = False,
        check_images: bool = False,
    ) -> Document:
        """The document of a parsed JSON object; options as :meth:`load` (``check_images`` is off here).

        Raises :class:`DocumentError` listing every problem.
        """
        doc, problems = _parsed(data, base_dir, allow_outside=allow_outside, strict=strict, check_images=check_images)
        if problems:
            raise DocumentError(list(dict.fromkeys(problems)))
        return doc

    @classmethod
    def from_images(cls, front, side, *, origin=None, pixels_per_unit=None) -> Document:
        """A document with no parts, from two drawings.

        Parameters
        ----------
        front, side : an image array (see :meth:`ViewSpec.from_array`) or a path to an image file
        origin : (2,) float for both views, or ``{"front": (2,), "side": (2,)}``; default: each image's
            horizontal centre, and the front image's middle row for both views
        pixels_per_unit : float for both views, or ``{"front": k, "side": k}``; default: the front image's
            height / 2 for both

        Both views share the front image's origin row and scale by default, so that a pixel row is an
        epipolar line in both. ``base_dir`` is the folder of the first image given as a path.
        """
        views = {name: _view_of(image, name) for name, image in (("front", front), ("side", side))}
        for name, view in views.items():
            view.origin = per_view(origin, name, "origin")
            view.pixels_per_unit = per_view(pixels_per_unit, name, "pixels_per_unit")
            if view.origin is None:
                view.origin = (view.shape[1] / 2.0, views["front"].shape[0] / 2.0)
            if view.pixels_per_unit is None:
                view.pixels_per_unit = views["front"].shape[0] / 2.0
            view.__post_init__()
        folders = [view.base_dir for view in views.values() if view.base_dir is not None]
        doc = cls(views, [], folders[0] if folders else None)
        problems = doc.validate(allow_outside=True)
        if problems:
            raise DocumentError(problems)
        return doc

    @classmethod
    def from_sheet(cls, image, **kw) -> Document:
        """A document with no parts from a Dust3D-style reference sheet: front left half, side right half.

        ``image`` is an array or a path; ``kw`` goes to :func:`ortho_widgets.geometry.sheets.split_sheet`,
        which chooses the shared origin row (the ground) and the scale. Both views are in memory (saving
        embeds them). Raises :class:`DocumentError` when a half of the sheet shows no drawing.
        """
        from ..geometry.sheets import split_sheet

        split = split_sheet(_view_of(image, "sheet").pixels, **kw)
        blank = [
            f"sheet: its {half} half ({view}) shows no drawing"
            for half, view, box in (("left", "front", split.box_front), ("right", "side", split.box_side))
            if box is None
        ]
        if blank:
            raise DocumentError(blank)
        views = {
            "front": ViewSpec.from_array(split.front, split.origin_front, split.pixels_per_unit),
            "side": ViewSpec.from_array(split.side, split.origin_side, split.pixels_per_unit),
        }
        return cls(views, [])

    # -- access ---------------------------------------------------------------------------------------
    @property
    def part_names(self) -> list[str]:
        """The parts' names, in order."""
        return [part.name for part in self.parts]

    def part(self, name: str) -> Part:
        """The part called ``name``; :class:`UnknownPartError` (a DocumentError and a KeyError) if none is."""
        for part in self.parts:
            if part.name == name:
                return part
        known = ", ".join(json.dumps(n) for n in self.part_names) or "none"
        raise UnknownPartError(f"parts: no part named {json.dumps(name)}; the parts are {known}")

    @property
    def cameras(self) -> StereoPair:
        """The front and side cameras of the views (:mod:`ortho_widgets.geometry.cameras`)."""
        return StereoPair(Camera.from_spec("front", self.views["front"]), Camera.from_spec("side", self.views["side"]))

    def key_points(self, name: str) -> np.ndarray:
        """(n, 3) world key points of part ``name``: X from front, Z from side, Y the mean of both (spec)."""
        part = self.part(name)
        points, _ = self.cameras.triangulate(part.alignment["front"], part.alignment["side"])
        return points

    def copy(self) -> Document:
        """A deep copy: points arrays and extras are copied (cached read-only pixels are shared)."""
        return copy.deepcopy(self)

    # -- checks ---------------------------------------------------------------------------------------
    def validate(self, *, allow_outside: bool = False, strict: bool = False, check_images: bool = False) -> list[str]:
        """Every problem of the document, each ``"field.path: problem"``; empty when it is valid.

        Options as :meth:`load`. Checks the spec's rules: views, parts, unique names, key point counts,
        stroke and mark fields, and the epipolar constraint on key points.
        """
        problems = []
        views_ok = isinstance(self.views, dict)
        cameras_ok = views_ok and all(isinstance(self.views.get(name), ViewSpec) for name in VIEWS)
        if not views_ok:
            problems.append(f"views: expected a dict of ViewSpec, got {show(self.views)}")
        for name in VIEWS:
            view = self.views.get(name) if views_ok else None
            if views_ok and view is None:
                problems.append(f"views.{name}: missing")
            elif isinstance(view, ViewSpec):
                geometry = view.camera_problems(f"views.{name}", side=name == "side")
                cameras_ok = cameras_ok and not geometry
                problems += geometry + view.problems(
                    f"views.{name}", allow_outside=allow_outside, strict=strict, check_images=check_images
                )
            elif views_ok:
                problems.append(f"views.{name}: expected a ViewSpec, got {type(view).__name__}")
        if views_ok:
            problems += [
                f"views.{name}: unknown view; put other keys in doc.extra['views']"
                for name in self.views
                if name not in VIEWS
            ]
        if not isinstance(self.parts, list):
            problems.append(f"parts: expected a list, got {show(self.parts)}")
        else:
            problems += self._parts_problems(strict=strict, cameras_ok=cameras_ok)
        problems += extra_problems(self.extra, DOCUMENT_KEYS, "", strict=strict, nested="views")
        return problems

    def image_problems(self, names=None) -> list[str]:
        """The problems :meth:`validate` leaves to the images: each view's image must decode, and every point
        of the parts ``names`` (default: all) must lie inside its view's image ([0, W] x [0, H]). Decodes the
        images (cached). Call it on a valid document; each problem is ``"field.path: problem"``.
        """
        wanted = None if names is None else set(names)
        return self._image_problems([i for i, part in enumerate(self.parts) if wanted is None or part.name in wanted])

    def _image_problems(self, indices) -> list[str]:
        """:meth:`image_problems` for the parts at positions ``indices``."""
        problems, sizes = [], {}
        for name in VIEWS:
            try:
                sizes[name] = self.views[name].shape
            except DocumentError as error:
                problems += error.problems
        for i in indices:
            problems += [
                found
                for path, view, points in self.parts[i].points_by_field(f"parts[{i}]")
                if view in sizes and (found := outside_problem(points, sizes[view], view, path))
            ]
        return problems

    def _parts_problems(self, *, strict: bool, cameras_ok: bool) -> list[str]:
        problems, seen = [], {}
        cameras = self.cameras if cameras_ok else None
        for i, part in enumerate(self.parts):
            path = f"parts[{i}]"
            if not isinstance(part, Part):
                problems.append(f"{path}: expected a Part, got {type(part).__name__}")
                continue
            own = part.problems(path, strict=strict)
            problems += own
            if isinstance(part.name, str) and part.name:
                seen.setdefault(part.name, []).append(i)
            if cameras is not None and not any(p.startswith(f"{path}.alignment") for p in own):
                problems += _epipolar_problems(cameras, part, path)
        for name, where in seen.items():
            if len(where) > 1:
                times = "twice" if len(where) == 2 else f"{len(where)} times"
                problems.append(f"parts[{where[1]}].name: {json.dumps(name)} is used {times}")
        return problems

    # -- writing --------------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The JSON object of the document (plain dicts, lists, floats), image paths relative to ``base_dir``.

        In-memory images become PNG data: URIs. Keys the source file did not have and that still hold their
        defaults stay out, so ``to_dict(from_dict(x)) == x``.
        """
        return self._to_dict(self.base_dir, embed_outside=False)

    def _to_dict(self, folder: Path | None, *, embed_outside: bool) -> dict:
        extra = copy_json(self.extra)
        views = {}
        for name in VIEWS:
            view = self.views[name]
            data = {
                "image": view.image_ref(folder, embed_outside=embed_outside),
                "origin": list(view.origin),
                "pixels_per_unit": view.pixels_per_unit,
            }
            # a view built in code writes flip on the side only; a parsed one wherever its file had it
            written = name == "side" if view._absent is None else "flip" not in view._absent
            if written or view.flip:
                data["flip"] = view.flip
            data.update(copy_json(view.extra))
            views[name] = data
        views.update(extra.pop("views", {}))
        data = {"format": FORMAT, "version": VERSION, "views": views}
        if self.parts or "parts" not in self._absent:
            data["parts"] = [part.to_json() for part in self.parts]
        data.update(extra)
        return data

    def save(self, path) -> None:
        """Write the document to ``path`` atomically: a temporary file in its folder, fsync, ``os.replace``.

        Relative image paths are rebased onto the new folder; an image that would then leave the folder, or
        that exists only in memory, is embedded as a ``data:image/png;base64,`` URI. The document in memory
        does not change. Raises :class:`DocumentError` if the document is invalid (nothing is written), and
        ``ValueError`` for a path that names a mesh or an image file (``character.glb``): the document is JSON.
        """
        path = Path(path)
        if path.suffix.lower() in NOT_DOCUMENT_SUFFIXES:
            raise ValueError(
                f"save writes the document as JSON; {path.name!r} names a mesh or image file: save to a .json "
                "file, and export the mesh with reconstruct(doc).mesh.export(path) (the studio's Export)"
            )
        problems = self.validate(allow_outside=True)
        if problems:
            raise DocumentError(problems)
        folder = path.parent.absolute()
        text = _format_json(self._to_dict(folder, embed_outside=True)) + "\n"
        _atomic_write(path, text.encode("utf-8"))

    # -- content --------------------------------------------------------------------------------------
    def __eq__(self, other) -> bool:
        if not isinstance(other, Document):
            return NotImplemented
        return self.views == other.views and self.parts == other.parts and self.extra == other.extra

    __hash__ = None

    def __repr__(self) -> str:
        names = self.part_names if isinstance(self.parts, list) else self.parts
        shown = ", ".join(map(repr, names[:5])) + (", ..." if len(names) > 5 else "")
        return f"Document(views={list(self.views)}, parts=[{shown}], base_dir={self.base_dir!r})"


#: file name endings :meth:`Document.save` refuses: meshes and images, not documents
NOT_DOCUMENT_SUFFIXES = (".glb", ".gltf", ".obj", ".stl", ".ply", ".off", ".png", ".jpg", ".jpeg")


# -- parsing ------------------------------------------------------------------------------------------
def _read_json(path: Path):
    """The parsed JSON of a document file; :class:`DocumentError` when it is not UTF-8 JSON, ``OSError``
    when it cannot be read."""
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise FileNotFoundError(f"document: no such file {str(path)!r}") from None
    except IsADirectoryError:
        raise IsADirectoryError(f"document: {str(path)!r} is a folder, not a document file") from None
    except UnicodeDecodeError as error:
        raise DocumentError(f"document: {path} is not UTF-8 text (byte {error.start}); save it as UTF-8") from None
    except json.JSONDecodeError as error:
        raise DocumentError(f"document: {path} is not valid JSON: {error}") from None


def _parsed(data, base_dir, *, allow_outside: bool, strict: bool, check_images: bool):
    """``(document or None, problems)`` of a parsed JSON object: its structure's problems, then
    :meth:`Document.validate`'s, less those inside a field whose structure is already wrong."""
    problems: list[str] = []
    doc = _parse_document(data, base_dir, problems)
    if doc is not None:
        reported = tuple(p.split(": ", 1)[0] for p in problems)
        problems += [
            p
            for p in doc.validate(allow_outside=allow_outside, strict=strict, check_images=check_images)
            if not _under(p.split(": ", 1)[0], reported)
        ]
    return doc, problems


def _parse_document(data, base_dir, problems: list[str]) -> Document | None:
    """The structure of a JSON object -> a Document; structural problems go to ``problems``.

    Values are not checked here (``Document.validate`` does that); None when the object is not a document
    of a version this package reads.
    """
    if not isinstance(data, dict):
        problems.append(f"document: expected a JSON object, got {show(data)}")
        return None
    fmt, version = data.get("format"), data.get("version")
    if fmt != FORMAT:
        problems.append(
            "format: missing" if "format" not in data else f"format: expected {json.dumps(FORMAT)}, got {show(fmt)}"
        )
    if "version" not in data:
        problems.append("version: missing")
    elif isinstance(version, bool) or not (
        isinstance(version, int) or (isinstance(version, float) and version.is_integer())
    ):
        problems.append(f"version: expected an integer, got {show(version)}")
    elif version > VERSION:
        problems.append(
            f"version: {show(version)} is newer than this ortho-widgets supports ({VERSION}); upgrade the package"
        )
    elif version < 1:
        problems.append(f"version: {show(version)} is not a version of the format (versions start at 1)")
    if problems:
        return None
    extra = {k: copy_json(v) for k, v in data.items() if k not in DOCUMENT_KEYS}
    views = {}
    raw_views = data.get("views")
    if raw_views is None:
        problems.append("views: missing")
    elif not isinstance(raw_views, dict):
        problems.append(f'views: expected an object with "front" and "side", got {show(raw_views)}')
    else:
        for name, raw in raw_views.items():
            if name not in VIEWS:
                extra.setdefault("views", {})[name] = copy_json(raw)
            elif not isinstance(raw, dict):
                problems.append(f"views.{name}: expected an object, got {show(raw)}")
            else:
                views[name] = _parse_view(raw, f"views.{name}", problems)
    parts = _parse_list(data, "parts", "", _parse_part, problems)
    doc = Document(views, parts if parts is not None else [], base_dir, extra)
    doc._absent = frozenset() if parts is not None else frozenset({"parts"})
    return doc


def _parse_view(raw: dict, path: str, problems: list[str]) -> ViewSpec:
    if "image" not in raw:
        problems.append(f"{path}.image: missing")
    view = ViewSpec(
        raw.get("image"),
        raw.get("origin"),
        raw.get("pixels_per_unit"),
        raw.get("flip", False),
        {k: copy_json(v) for k, v in raw.items() if k not in VIEW_KEYS},
    )
    view._absent = frozenset(k for k in ("flip",) if k not in raw)
    return view


def _parse_part(raw: dict, path: str, problems: list[str]) -> Part:
    extra = {k: copy_json(v) for k, v in raw.items() if k not in PART_KEYS}
    alignment = raw.get("alignment")
    if isinstance(alignment, dict):
        unknown = {k: copy_json(v) for k, v in alignment.items() if k not in VIEWS}
        if unknown:
            extra["alignment"] = unknown
        alignment = {k: v for k, v in alignment.items() if k in VIEWS}
    lists = {
        key: _parse_list(raw, key, path, _parse_mark if key == "marks" else _parse_stroke, problems)
        for key in STROKE_LISTS
    }
    part = Part(raw.get("name"), alignment, *(items or [] for items in lists.values()), extra)
    part._absent = frozenset(key for key, items in lists.items() if items is None)
    return part


def _parse_stroke(raw: dict, path: str, problems: list[str]) -> Stroke:
    return Stroke(raw.get("view"), raw.get("points"), {k: copy_json(v) for k, v in raw.items() if k not in STROKE_KEYS})


def _parse_mark(raw: dict, path: str, problems: list[str]) -> Mark:
    mark = Mark(
        raw.get("view"),
        raw.get("points"),
        raw.get("kind"),
        raw.get("width", MARK_WIDTH),
        {k: copy_json(v) for k, v in raw.items() if k not in MARK_KEYS},
    )
    mark._absent = frozenset() if "width" in raw else frozenset({"width"})
    return mark


def _parse_list(raw: dict, key: str, path: str, parse, problems: list[str]) -> list | None:
    """The parsed items of the optional list ``raw[key]``; None when the key is absent."""
    if key not in raw:
        return None
    here = f"{path}.{key}" if path else key
    items = raw[key]
    if not isinstance(items, list):
        problems.append(f"{here}: expected a list, got {show(items)}")
        return []
    parsed = []
    for i, item in enumerate(items):
        if isinstance(item, dict):
            parsed.append(parse(item, f"{here}[{i}]", problems))
        else:
            problems.append(f"{here}[{i}]: expected an object, got {show(item)}")
    return parsed


def _under(path: str, reported: tuple[str, ...]) -> bool:
    """True when ``path`` is, or lies inside, a field that already has a structural problem."""
    return any(path == r or path.startswith((r + ".", r + "[")) for r in reported)


def _epipolar_problems(cameras: StereoPair, part: Part, path: str) -> list[str]:
    """Key points whose front and side Y disagree by more than :data:`EPIPOLAR_TOLERANCE_PX` pixels of either view."""
    front, side = part.alignment["front"], part.alignment["side"]
    # finite but huge calibrations (an origin of 1e308) overflow to an infinite disagreement: a problem, not
    # a floating-point warning
    with np.errstate(over="ignore", invalid="ignore"):
        _, disagreement = cameras.triangulate(front, side)
    off = np.flatnonzero(~(disagreement <= EPIPOLAR_TOLERANCE_PX + _ROUNDOFF))  # (NaN: off too)
    if not off.size:
        return []
    with np.errstate(over="ignore", invalid="ignore"):
        side_rows = cameras.epipolar_row("front", front)
    name = json.dumps(part.name)
    front_view, side_view = cameras.front, cameras.side
    rows, scales = (front_view.origin[1], side_view.origin[1]), (front_view.pixels_per_unit, side_view.pixels_per_unit)
    apart = rows[0] != rows[1] or scales[0] != scales[1]  # then a key point's row differs between the views
    return [
        f"{path}.alignment: key point {i} of part {name} is {disagreement[i]:.3g} pixels "
        f"off its epipolar line (front y={show(front[i, 1])}, side y={show(side[i, 1])}"
        + (
            f"; the front's epipolar line is side y={side_rows[i]:.4g}, as the views' origin rows are "
            f"{show(rows[0])} and {show(rows[1])} and their pixels per unit {show(scales[0])} and {show(scales[1])}"
            if apart
            else ""
        )
        + f"); the views must agree within {show(EPIPOLAR_TOLERANCE_PX)} pixel"
        for i in off
    ]


# -- helpers ------------------------------------------------------------------------------------------
def _view_of(image, name: str) -> ViewSpec:
    """A view (origin and scale still to set) of an image array or an image file path; ``name`` for errors."""
    if isinstance(image, np.ndarray) or hasattr(image, "__array_interface__"):  # also a PIL image
        return ViewSpec.from_array(np.asarray(image), what=name)
    if not isinstance(image, (str, os.PathLike)):
        raise DocumentError(f"{name}: expected an image array or a path to an image file, got {type(image).__name__}")
    file = Path(image).absolute()
    view = ViewSpec(file.name, (0.0, 0.0), 1.0, base_dir=file.parent)
    view._name = name
    return view


def _format_json(value, depth: int = 0) -> str:
    """JSON text with objects and lists of objects one item a line, and number arrays on one line."""
    pad, inner = "  " * depth, "  " * (depth + 1)
    if isinstance(value, dict) and value:
        items = (f"{inner}{json.dumps(k, ensure_ascii=False)}: {_format_json(v, depth + 1)}" for k, v in value.items())
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
        return "[\n" + ",\n".join(inner + _format_json(v, depth + 1) for v in value) + "\n" + pad + "]"
    return json.dumps(value, ensure_ascii=False, allow_nan=False)


def _atomic_write(path: Path, data: bytes) -> None:
    """Replace ``path`` with ``data`` so that a reader sees the old or the new file, never a partial one.

    A symbolic link is followed (the file it names is replaced, the link kept). Raises ``OSError`` naming
    ``path``, not the temporary file.
    """
    shown = str(path)
    target = Path(os.path.realpath(path))
    if target.is_dir():
        raise IsADirectoryError(f"cannot save to {shown!r}: it is a folder")
    if not target.parent.is_dir():
        raise FileNotFoundError(f"cannot save to {shown!r}: the folder {str(target.parent)!r} does not exist")
    if target.exists() and not target.stat().st_mode & 0o222:  # a rename would replace it all the same
        raise PermissionError(f"cannot save to {shown!r}: the file is read-only")
    temp = target.with_name(f".{target.name}.{secrets.token_hex(4)}.tmp")
    try:
        fd = os.open(temp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        try:
            with os.fdopen(fd, "wb") as file:
                file.write(data)
                file.flush()
                os.fsync(file.fileno())
            if target.exists():
                os.chmod(temp, target.stat().st_mode & 0o7777)
            os.replace(temp, target)
        except BaseException:
            temp.unlink(missing_ok=True)
            raise
    except OSError as error:
        raise type(error)(f"cannot save to {shown!r}: {error.strerror or error}") from None
    _fsync_folder(target.parent)


def _fsync_folder(folder: Path) -> None:
    """Make the rename durable (POSIX; folders cannot be opened on Windows)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
