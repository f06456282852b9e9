"""Helpers shared by the document's classes: point arrays, value display and unknown keys."""

from __future__ import annotations

import json
from numbers import Real

import numpy as np

from .errors import DocumentError

VIEWS = ("front", "side")


def is_number(value) -> bool:
    """A JSON number: int or float, not bool."""
    return isinstance(value, Real) and not isinstance(value, (bool, np.bool_))


def as_points(value):
    """Best-effort ``(n, 2) float64`` array of ``value``, or ``value`` itself when it is not numeric.

    Only arrays of numbers convert: strings, booleans (also mixed in among numbers), ``None`` and ragged
    lists stay as they are, for :func:`points_problem` to report.
    """
    if isinstance(value, np.ndarray) and value.dtype == np.float64:
        return value
    if _holds_bool(value):
        return value
    try:
        array = np.asarray(value)
    except (ValueError, TypeError, OverflowError):
        return value
    if array.dtype.kind not in "iuf":
        return value
    if array.shape == (0,):  # an empty list: no points rather than a shape error
        array = array.reshape(0, 2)
    return array.astype(np.float64)


_BOOLS = frozenset((bool, np.bool_))


def _holds_bool(value) -> bool:
    """True when a list of points (or of numbers) holds a boolean, which JSON does not count as a number."""
    if not isinstance(value, (list, tuple)):
        return False
    for row in value:  # (plain loops: this runs on every point list a document reads)
        if type(row) in (list, tuple):
            for number in row:
                if type(number) in _BOOLS:
                    return True
        elif type(row) in _BOOLS:
            return True
    return False


def json_problem(value, path: str) -> str | None:
    """The problem with a value that must be JSON (objects with string keys, lists, finite numbers, strings,
    booleans, null), or None: an unknown key's value is written back as it was read."""
    if isinstance(value, dict):
        for key, item in value.items():
            if not isinstance(key, str):
                return f"{path}: keys must be strings, got {show(key)}"
            found = json_problem(item, f"{path}.{key}")
            if found:
                return found
        return None
    if isinstance(value, (list, tuple)):
        for i, item in enumerate(value):
            found = json_problem(item, f"{path}[{i}]")
            if found:
                return found
        return None
    if isinstance(value, float) and not np.isfinite(value):
        return f"{path}: {show(value)} is not a JSON number (JSON has no NaN or Infinity)"
    if value is None or isinstance(value, (bool, int, float, str)):
        return None
    return f"{path}: expected JSON data, got a {type(value).__name__}"


def points_problem(points, path: str, *, minimum: int, what: str = "points") -> str | None:
    """The problem with ``points`` (expected ``(n, 2)`` finite float array, ``n >= minimum``), or None."""
    if points is None:
        return f"{path}: missing"
    if not isinstance(points, np.ndarray) or points.dtype != np.float64:
        return f"{path}: expected a list of [x, y] number pairs, got {show(points)}"
    if points.ndim != 2 or points.shape[1] != 2:
        return f"{path}: expected a list of [x, y] number pairs, got an array of shape {points.shape}"
    if len(points) < minimum:
        return f"{path}: needs at least {minimum} {what}, got {len(points)}"
    if not np.isfinite(points).all():
        bad = int(np.flatnonzero(~np.isfinite(points).all(axis=1))[0])
        return f"{path}: {what} must be finite numbers, point {bad} is {show(points[bad].tolist())}"
    return None


def outside_problem(points: np.ndarray, shape: tuple[int, int], view: str, path: str) -> str | None:
    """The problem of the first of (n, 2) ``points`` outside ``view``'s image of ``shape`` (H, W), that is
    outside [0, W] x [0, H], naming ``path``; None if every point is inside."""
    height, width = shape
    x, y = points[:, 0], points[:, 1]
    outside = np.flatnonzero((x < 0) | (x > width) | (y < 0) | (y > height))
    if not outside.size:
        return None
    i = outside[0]
    return f"{path}: point {i} ({x[i]:.4g}, {y[i]:.4g}) lies outside the {view} image ({width} x {height} pixels)"


def positive_problem(value, path: str) -> str | None:
    """The problem with a number that must be finite and > 0, or None."""
    if value is None:
        return f"{path}: missing"
    if not is_number(value):
        return f"{path}: expected a number, got {show(value)}"
    if not np.isfinite(value) or value <= 0:
        return f"{path}: must be > 0, got {show(value)}"
    return None


def choice_problem(value, choices: tuple[str, ...], path: str) -> str | None:
    """The problem with a string that must be one of ``choices``, or None."""
    if value is None:
        return f"{path}: missing"
    if value not in choices or not isinstance(value, str):
        expected = " or ".join(json.dumps(c) for c in choices)
        return f"{path}: expected {expected}, got {show(value)}"
    return None


def extra_problems(
    extra,
    known: tuple[str, ...],
    path: str,
    *,
    strict: bool,
    nested: str | None = None,
    nested_known: tuple[str, ...] = VIEWS,
) -> list[str]:
    """Problems with an object's ``extra`` dict of unknown keys.

    An extra key may not shadow a known key, except ``nested``: the unknown entries of the mapping
    stored under that known key (``Document.extra["views"]``, ``Part.extra["alignment"]``).
    With ``strict``, every unknown key is a problem.
    """
    if not isinstance(extra, dict):
        return [f"{path or 'document'}.extra: expected a dict, got {show(extra)}"]
    prefix = f"{path}." if path else ""
    problems = []
    for key, value in extra.items():
        if key == nested:
            if not isinstance(value, dict) or any(k in nested_known for k in value):
                problems.append(f"{prefix}{key}: extra[{key!r}] must be a dict of unknown entries, got {show(value)}")
            elif strict:
                problems += [f"{prefix}{key}.{k}: unknown key (strict=True)" for k in value]
        elif key in known:
            problems.append(f"{prefix}{key}: is a known key, set the attribute instead of putting it in extra")
        elif strict:
            problems.append(f"{prefix}{key}: unknown key (strict=True)")
        found = json_problem(value, f"{prefix}{key}")
        if found:
            problems.append(found)
    return problems


def show(value, limit: int = 60) -> str:
    """Short JSON-like text of a value for error messages; integral floats show as integers (-3.0 as -3)."""
    text = _text(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _text(value) -> str:
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(map(_text, value)) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{json.dumps(str(k))}: {_text(v)}" for k, v in value.items()) + "}"
    if (
        isinstance(value, (float, np.floating))
        and np.isfinite(value)
        and float(value).is_integer()
        and abs(value) < 1e15
    ):
        return str(int(value))
    if isinstance(value, (np.generic,)):
        value = value.item()
    if value is None or isinstance(value, (bool, int, float, str)):
        return json.dumps(value)
    return type(value).__name__


def copy_json(value):
    """Deep copy of JSON data (dicts, lists, scalars); faster than ``copy.deepcopy``."""
    if isinstance(value, dict):
        return {k: copy_json(v) for k, v in value.items()}
    if isinstance(value, list):
        return [copy_json(v) for v in value]
    return value


def per_view(value, name: str, what: str):
    """``value`` for view ``name``: itself, or its entry when it is a per-view mapping ``{"front": .., "side": ..}``."""
    if isinstance(value, dict):
        if name not in value:
            raise DocumentError(f"{what}: a per-view mapping needs a {name!r} entry, got keys {list(value)}")
        unknown = [key for key in value if key not in ("front", "side")]
        if unknown:
            raise DocumentError(f"{what}: a per-view mapping has the keys 'front' and 'side' only, got {unknown}")
        return value[name]
    return value
