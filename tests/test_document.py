"""The document format (spec document-v1.md): round trips, validation, images, atomic saving, schema."""

from __future__ import annotations

import base64
import importlib.util
import json
import os
import re
from pathlib import Path

import cv2
import jsonschema
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ortho_widgets.document.document as document_module
from ortho_widgets.data import sample_path
from ortho_widgets.document import (
    Document,
    DocumentError,
    Mark,
    Part,
    Stroke,
    UnknownPartError,
    ViewSpec,
    schema,
)

SPEC = Path(__file__).resolve().parent.parent / "docs" / "document-v1.md"


def spec_example() -> dict:
    """The JSON example of the spec, parsed afresh."""
    return json.loads(re.search(r"```json\n(.*?)```", SPEC.read_text(), re.S).group(1))


def problems_of(data, **kw) -> list[str]:
    with pytest.raises(DocumentError) as info:
        Document.from_dict(data, **kw)
    assert str(info.value) == "\n".join(info.value.problems)
    return info.value.problems


def write_png(path: Path, rgb: np.ndarray) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    assert cv2.imwrite(str(path), np.ascontiguousarray(rgb[:, :, ::-1]))
    return path


def drawing(height=40, width=30, seed=0) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, 256, (height, width, 3), dtype=np.uint8)


def example_folder(tmp_path: Path) -> Path:
    """The spec example saved as tmp/doc.json with its front.png and side.png next to it."""
    write_png(tmp_path / "front.png", drawing(seed=1))
    write_png(tmp_path / "side.png", drawing(seed=2))
    (tmp_path / "doc.json").write_text(json.dumps(spec_example()))
    return tmp_path / "doc.json"


# -- the spec's example ----------------------------------------------------------------------------------
def test_spec_example_loads_with_its_content():
    doc = Document.from_dict(spec_example())
    assert doc.part_names == ["torso"]
    torso = doc.part("torso")
    assert torso.alignment["side"].dtype == np.float64 and torso.alignment["side"].shape == (3, 2)
    assert torso.additions == [Stroke("side", [[230.0, 300.0], [226.0, 220.0], [231.0, 140.0]])]
    assert torso.marks[0].kind == "background" and torso.marks[0].width == 6.0
    assert doc.views["side"].flip is False and doc.views["front"].pixels_per_unit == 220.0
    assert doc.to_dict() == spec_example()
    assert "flip" not in doc.to_dict()["views"]["front"]
    assert Document.from_dict({**spec_example(), "version": 1.0}) == doc


def test_key_points_average_y_and_take_z_from_the_side():
    doc = Document.from_dict(spec_example())
    points = doc.key_points("torso")
    # front x 256 at the origin -> X 0; side x 250 -> h = -6/220 = -Z; y 300 -> Y = 180/220
    np.testing.assert_allclose(points[0], [0.0, 180 / 220, 6 / 220])
    flipped = spec_example()
    flipped["views"]["side"]["flip"] = True
    assert Document.from_dict(flipped).key_points("torso")[0, 2] == pytest.approx(-6 / 220)


# -- round trips ------------------------------------------------------------------------------------------
KEYS = st.text("abcdefghij_", min_size=1, max_size=6).map(lambda s: "x_" + s)
JSON = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(10**6), 10**6)
    | st.floats(allow_nan=False, allow_infinity=False)
    | st.text(max_size=8),
    lambda children: st.lists(children, max_size=3) | st.dictionaries(st.text(max_size=5), children, max_size=3),
    max_leaves=6,
)
EXTRAS = st.dictionaries(KEYS, JSON, max_size=2)
COORD = st.floats(-1e4, 1e4, allow_nan=False)
POINTS = st.lists(st.tuples(COORD, COORD).map(list), min_size=2, max_size=6)


@st.composite
def documents(draw) -> dict:
    """A random valid document object, with optional keys present or not and unknown keys at every level."""
    views = {}
    for name in ("front", "side"):
        view = {
            "image": draw(st.sampled_from([f"{name}.png", f"img/{name}.jpg", "data:image/png;base64,AAAA"])),
            "origin": [draw(COORD), draw(COORD)],
            "pixels_per_unit": draw(st.floats(0.1, 1e4)),
        }
        if name == "side" and draw(st.booleans()):
            view["flip"] = draw(st.booleans())
        views[name] = {**view, **draw(EXTRAS)}
    data = {"format": "ortho-widgets", "version": 1, "views": views}
    if draw(st.booleans()):
        data["views"]["x_top"] = draw(JSON)
    front, side = views["front"], views["side"]
    parts = []
    for name in draw(st.lists(st.text(min_size=1, max_size=5), max_size=4, unique=True)):
        key_front = draw(POINTS)
        # the side key points on the same world Y: the epipolar constraint
        key_side = [
            [
                draw(COORD),
                side["origin"][1] - (front["origin"][1] - y) / front["pixels_per_unit"] * side["pixels_per_unit"],
            ]
            for _, y in key_front
        ]
        part = {"name": name, "alignment": {"front": key_front, "side": key_side}}
        if draw(st.booleans()):
            part["alignment"]["x_top"] = draw(POINTS)
        for key in ("additions", "erosions"):
            if draw(st.booleans()):
                part[key] = draw(
                    st.lists(
                        st.fixed_dictionaries({"view": st.sampled_from(["front", "side"]), "points": POINTS}),
                        max_size=2,
                    )
                )
        if draw(st.booleans()):
            marks = draw(
                st.lists(
                    st.fixed_dictionaries(
                        {
                            "view": st.sampled_from(["front", "side"]),
                            "kind": st.sampled_from(["edge", "background"]),
                            "points": POINTS,
                        },
                        optional={"width": st.floats(0.5, 50)},
                    ),
                    max_size=2,
                )
            )
            part["marks"] = [{**mark, **draw(EXTRAS)} for mark in marks]
        parts.append({**part, **draw(EXTRAS)})
    if parts or draw(st.booleans()):
        data["parts"] = parts
    return {**data, **draw(EXTRAS)}


@settings(max_examples=150, suppress_health_check=[HealthCheck.too_slow])
@given(documents())
def test_round_trip_is_lossless(data):
    doc = Document.from_dict(data)
    assert doc.to_dict() == data
    assert Document.from_dict(doc.to_dict()) == doc
    # through JSON text too: floats survive exactly
    again = Document.from_dict(json.loads(json.dumps(doc.to_dict())))
    assert again == doc and again.to_dict() == data
    jsonschema.validate(doc.to_dict(), schema())


@settings(max_examples=40)
@given(documents())
def test_copy_is_equal_and_independent(data):
    doc = Document.from_dict(data)
    twin = doc.copy()
    assert twin == doc
    for part in twin.parts:
        part.alignment["front"][0, 0] += 1.0
        part.extra["x_new"] = 1
    twin.extra["x_changed"] = True
    assert doc.to_dict() == data
    assert twin != doc


def test_equality_compares_points_by_value():
    a, b = Document.from_dict(spec_example()), Document.from_dict(spec_example())
    assert a == b
    b.part("torso").erosions[0].points = b.part("torso").erosions[0].points + 0.5
    assert a != b


def test_a_document_built_in_code_writes_every_list_and_the_side_flip():
    views = {"front": ViewSpec("f.png", (10, 20), 5), "side": ViewSpec("s.png", (10.0, 20.0), 5.0)}
    part = Part("leg", {"front": [[0, 0], [0, 10]], "side": [[1, 0], [1, 10]]})
    doc = Document(views, [part])
    data = doc.to_dict()
    assert data["parts"][0]["additions"] == [] and data["parts"][0]["marks"] == []
    assert data["views"]["side"]["flip"] is False and "flip" not in data["views"]["front"]
    assert isinstance(data["views"]["front"]["pixels_per_unit"], float)
    assert Document.from_dict(data) == doc


def test_optional_keys_absent_from_the_file_stay_absent_until_set():
    data = spec_example()
    del data["parts"][0]["additions"]
    del data["parts"][0]["marks"][0]["width"]
    doc = Document.from_dict(data)
    assert doc.part("torso").marks[0].width == 6.0
    assert doc.to_dict() == data
    doc.part("torso").additions.append(Stroke("front", [[0, 1], [2, 3]]))
    doc.part("torso").marks[0].width = 3.0
    out = doc.to_dict()["parts"][0]
    assert out["additions"] == [{"view": "front", "points": [[0.0, 1.0], [2.0, 3.0]]}]
    assert out["marks"][0]["width"] == 3.0


def test_unknown_keys_are_kept_in_extra_and_written_back_in_place():
    data = spec_example()
    data["x_app"] = {"zoom": 2}
    data["views"]["back"] = {"image": "back.png"}
    data["views"]["front"]["x_note"] = "scan"
    data["parts"][0]["x_colour"] = "#ff0000"
    data["parts"][0]["alignment"]["x_roll"] = [0, 1, 2]
    data["parts"][0]["marks"][0]["x_pressure"] = [0.5]
    doc = Document.from_dict(data)
    assert doc.extra == {"x_app": {"zoom": 2}, "views": {"back": {"image": "back.png"}}}
    assert doc.views["front"].extra == {"x_note": "scan"}
    assert doc.part("torso").extra == {"x_colour": "#ff0000", "alignment": {"x_roll": [0, 1, 2]}}
    assert doc.part("torso").marks[0].extra == {"x_pressure": [0.5]}
    assert doc.to_dict() == data
    data["x_app"]["zoom"] = 3  # the document holds its own copy
    assert doc.extra["x_app"] == {"zoom": 2}


def test_strict_mode_refuses_every_unknown_key():
    data = spec_example()
    data["x_app"] = 1
    data["views"]["back"] = {}
    data["views"]["side"]["x_note"] = 1
    data["parts"][0]["x_colour"] = 1
    data["parts"][0]["alignment"]["x_roll"] = 1
    data["parts"][0]["erosions"][0]["x_p"] = 1
    assert problems_of(data, strict=True) == [
        "views.side.x_note: unknown key (strict=True)",
        "parts[0].erosions[0].x_p: unknown key (strict=True)",
        "parts[0].x_colour: unknown key (strict=True)",
        "parts[0].alignment.x_roll: unknown key (strict=True)",
        "x_app: unknown key (strict=True)",
        "views.back: unknown key (strict=True)",
    ]
    Document.from_dict(data)  # fine without strict
    assert Document.from_dict(spec_example(), strict=True) == Document.from_dict(spec_example())


# -- validation -------------------------------------------------------------------------------------------
def _set(path: str, value):
    """A mutation of the spec example: set the value at a dotted path, ``parts.0.name``; ``...`` deletes."""

    def mutate(data):
        *parents, last = [int(k) if k.isdigit() else k for k in path.split(".")]
        node = data
        for key in parents:
            node = node[key]
        if value is ...:
            del node[last]
        else:
            node[last] = value
        return data

    return mutate


def _three_parts(data):
    torso = data["parts"][0]
    data["parts"] = [json.loads(json.dumps({**torso, "name": name})) for name in ("torso", "arm", "leg")]
    return data


@pytest.mark.parametrize(
    "mutate, message",
    [
        (_set("format", "foo"), 'format: expected "ortho-widgets", got "foo"'),
        (_set("format", ...), "format: missing"),
        (_set("version", 2), "version: 2 is newer than this ortho-widgets supports (1); upgrade the package"),
        (_set("version", "1"), 'version: expected an integer, got "1"'),
        (_set("version", 1.5), "version: expected an integer, got 1.5"),
        (
            _set("version", 2.0),
            "version: 2 is newer than this ortho-widgets supports (1); upgrade the package",
        ),
        (_set("version", 0), "version: 0 is not a version of the format (versions start at 1)"),
        (_set("views", ...), "views: missing"),
        (_set("views", []), 'views: expected an object with "front" and "side", got []'),
        (_set("views.side", ...), "views.side: missing"),
        (_set("views.front", 3), "views.front: expected an object, got 3"),
        (_set("views.front.image", ...), "views.front.image: missing"),
        (_set("views.front.image", 7), "views.front.image: expected a relative path or a data: URI, got 7"),
        (
            _set("views.front.image", "data:text/plain,hi"),
            "views.front.image: a data: URI must start 'data:image/png;base64,' (PNG only), got 'data:text/plain,hi'",
        ),
        (
            _set("views.front.image", "data:image/jpeg;base64,/9j/4AAQ"),
            "views.front.image: a data: URI must start 'data:image/png;base64,' (PNG only), "
            "got 'data:image/jpeg;base64,/9j/4AAQ'",
        ),
        (_set("views.front.origin", [1.0]), "views.front.origin: expected 2 numbers [x, y], got [1]"),
        (_set("views.front.origin", ["1", 2]), 'views.front.origin: expected 2 numbers [x, y], got ["1", 2]'),
        (_set("views.front.origin", [float("nan"), 2]), "views.front.origin: must be finite, got [NaN, 2]"),
        (_set("views.front.origin", ...), "views.front.origin: missing"),
        (_set("views.front.pixels_per_unit", -3), "views.front.pixels_per_unit: must be > 0, got -3"),
        (_set("views.front.pixels_per_unit", 0.0), "views.front.pixels_per_unit: must be > 0, got 0"),
        (_set("views.side.pixels_per_unit", True), "views.side.pixels_per_unit: expected a number, got true"),
        (
            _set("views.side.pixels_per_unit", float("inf")),
            "views.side.pixels_per_unit: must be > 0, got Infinity",
        ),
        (_set("views.side.flip", "yes"), 'views.side.flip: expected true or false, got "yes"'),
        (_set("views.front.flip", True), "views.front.flip: only the side view can be flipped"),
        (_set("parts", {}), "parts: expected a list, got {}"),
        (_set("parts.0", "torso"), 'parts[0]: expected an object, got "torso"'),
        (_set("parts.0.name", ""), 'parts[0].name: expected a non-empty string, got ""'),
        (_set("parts.0.name", 3), "parts[0].name: expected a non-empty string, got 3"),
        (_set("parts.0.name", ...), "parts[0].name: missing"),
        (_set("parts.0.alignment", ...), "parts[0].alignment: missing"),
        (
            _set("parts.0.alignment", [1]),
            'parts[0].alignment: expected an object with "front" and "side" key points, got [1]',
        ),
        (_set("parts.0.alignment.side", ...), "parts[0].alignment.side: missing"),
        (
            _set("parts.0.alignment.front", [[256.0, 300.0]]),
            "parts[0].alignment.front: needs at least 2 key points, got 1",
        ),
        (
            _set("parts.0.alignment.side", [[1, 2, 3], [4, 5, 6]]),
            "parts[0].alignment.side: expected a list of [x, y] number pairs, got an array of shape (2, 3)",
        ),
        (
            _set("parts.0.alignment.side", [[1, 2], [3]]),
            "parts[0].alignment.side: expected a list of [x, y] number pairs, got [[1, 2], [3]]",
        ),
        (
            _set("parts.0.alignment.side", [[1, "a"], [3, 4]]),
            'parts[0].alignment.side: expected a list of [x, y] number pairs, got [[1, "a"], [3, 4]]',
        ),
        (
            _set("parts.0.alignment.side", [[1, None], [3, 4]]),
            "parts[0].alignment.side: expected a list of [x, y] number pairs, got [[1, null], [3, 4]]",
        ),
        (
            _set("parts.0.alignment.front", [[True, 300.0], [256.0, 220.0], [256.0, 140.0]]),
            "parts[0].alignment.front: expected a list of [x, y] number pairs, got [[true, 300], [256, 220], "
            "[256, 140]]",
        ),
        (
            _set("parts.0.additions.0.points", [[True, False], [3, 4]]),
            "parts[0].additions[0].points: expected a list of [x, y] number pairs, got [[true, false], [3, 4]]",
        ),
        (
            _set("parts.0.alignment.side", [[np.True_, 300.0], [252.0, 220.0], [250.0, 140.0]]),
            "parts[0].alignment.side: expected a list of [x, y] number pairs, got [[true, 300], [252, 220], "
            "[250, 140]]",
        ),
        (_set("note", float("nan")), "note: NaN is not a JSON number (JSON has no NaN or Infinity)"),
        (
            _set("parts.0.alignment.tool", {"scale": [1, float("-inf")]}),
            "parts[0].alignment.tool.scale[1]: -Infinity is not a JSON number (JSON has no NaN or Infinity)",
        ),
        (
            _set("parts.0.alignment.side", [[1, 2], [float("nan"), 4], [5, 6]]),
            "parts[0].alignment.side: key points must be finite numbers, point 1 is [NaN, 4]",
        ),
        (
            _set("parts.0.alignment.side", [[250.0, 300.0], [252.0, 220.0], [250.0, 140.0], [250.0, 100.0]]),
            "parts[0].alignment.side: 4 key points, front has 3",
        ),
        (_set("parts.0.additions", "x"), 'parts[0].additions: expected a list, got "x"'),
        (_set("parts.0.additions.0", 5), "parts[0].additions[0]: expected an object, got 5"),
        (
            _set("parts.0.additions.0.view", "top"),
            'parts[0].additions[0].view: expected "front" or "side", got "top"',
        ),
        (_set("parts.0.additions.0.view", ...), "parts[0].additions[0].view: missing"),
        (
            _set("parts.0.erosions.0.points", [[1, 2]]),
            "parts[0].erosions[0].points: needs at least 2 points, got 1",
        ),
        (_set("parts.0.erosions.0.points", ...), "parts[0].erosions[0].points: missing"),
        (
            _set("parts.0.marks.0.kind", "line"),
            'parts[0].marks[0].kind: expected "edge" or "background", got "line"',
        ),
        (_set("parts.0.marks.0.kind", ...), "parts[0].marks[0].kind: missing"),
        (_set("parts.0.marks.0.width", 0), "parts[0].marks[0].width: must be > 0, got 0"),
        (_set("parts.0.marks.0.width", "6"), 'parts[0].marks[0].width: expected a number, got "6"'),
        (_set("parts.0.marks.0.width", None), "parts[0].marks[0].width: expected a number, got null"),
        (lambda d: _set("parts.1.name", "torso")(_three_parts(d)), 'parts[1].name: "torso" is used twice'),
        (
            lambda d: _set("parts.2.name", "torso")(_set("parts.1.name", "torso")(_three_parts(d))),
            'parts[1].name: "torso" is used 3 times',
        ),
    ],
)
def test_each_problem_is_reported_with_its_field_path(mutate, message):
    assert problems_of(mutate(spec_example())) == [message]


def test_every_problem_is_collected_before_raising():
    data = _three_parts(spec_example())
    data["views"]["front"]["pixels_per_unit"] = -3
    data["parts"][1]["name"] = "torso"
    data["parts"][2]["alignment"]["side"].append([250.0, 100.0])
    data["parts"][2]["marks"][0]["kind"] = "x"
    with pytest.raises(ValueError) as info:  # DocumentError is a ValueError
        Document.from_dict(data)
    assert info.value.problems == [
        "views.front.pixels_per_unit: must be > 0, got -3",
        "parts[2].alignment.side: 4 key points, front has 3",
        'parts[2].marks[0].kind: expected "edge" or "background", got "x"',
        'parts[1].name: "torso" is used twice',
    ]
    assert str(info.value).splitlines() == info.value.problems


def test_a_newer_or_foreign_file_is_refused_without_other_noise():
    data = spec_example()
    data["version"] = 2
    data["views"] = "something new"
    assert problems_of(data) == ["version: 2 is newer than this ortho-widgets supports (1); upgrade the package"]
    assert problems_of([1, 2]) == ["document: expected a JSON object, got [1, 2]"]


def test_epipolar_disagreement_over_one_pixel_names_the_part_and_key_point():
    data = spec_example()
    data["parts"][0]["alignment"]["side"][1][1] = 221.5
    assert problems_of(data) == [
        'parts[0].alignment: key point 1 of part "torso" is 1.5 pixels off its epipolar line '
        "(front y=220, side y=221.5); the views must agree within 1 pixel"
    ]
    data["parts"][0]["alignment"]["side"][1][1] = 221.0  # exactly 1 pixel: allowed
    Document.from_dict(data)


@pytest.mark.parametrize("finer", ["front", "side"])
def test_epipolar_check_measures_world_y_in_the_finer_views_pixels(finer):
    # the spec's "within 1 pixel" holds in both views, whichever view has the larger scale
    data = spec_example()
    coarse = data["views"]["side" if finer == "front" else "front"]
    coarse["pixels_per_unit"], coarse["origin"] = 110.0, [128.0, 240.0]  # half the scale, half the origin
    coarse_points = data["parts"][0]["alignment"]["side" if finer == "front" else "front"]
    coarse_points[:] = [[125.0, 150.0], [126.0, 110.0], [125.0, 70.0]]
    Document.from_dict(data)  # the same world Y as the finer view's key points
    coarse_points[2][1] = 70.6  # 0.6 coarse pixels = 1.2 pixels of the finer view
    (problem,) = problems_of(data)
    assert problem.startswith('parts[0].alignment: key point 2 of part "torso" is 1.2 pixels off')
    coarse_points[2][1] = 70.4  # 0.8 pixels of the finer view
    Document.from_dict(data)


def test_validate_lists_problems_of_a_document_built_in_code(tmp_path):
    views = {"front": ViewSpec("f.png", (0, 0), 1.0), "side": ViewSpec("s.png", (0, 0), 1.0, flip=True)}
    doc = Document(views, [Part("a", {"front": [[0, 0], [0, 1]], "side": [[0, 0], [0, 1]]})])
    assert doc.validate() == []
    doc.parts[0].marks.append(Mark("front", [[0, 0], [1, 1]], "edge", width=-1))
    doc.parts[0].additions.append("not a stroke")
    doc.views["side"].flip = 1
    doc.extra["views"] = {"front": 1}
    assert doc.validate() == [
        "views.side.flip: expected true or false, got 1",
        "parts[0].additions[0]: expected a Stroke, got str",
        "parts[0].marks[0].width: must be > 0, got -1",
        "views: extra['views'] must be a dict of unknown entries, got {\"front\": 1}",
    ]
    with pytest.raises(DocumentError):
        doc.save(tmp_path / "never-written.json")
    assert not (tmp_path / "never-written.json").exists()


json_values = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=4),
    lambda children: st.lists(children, max_size=3) | st.dictionaries(st.text(max_size=4), children, max_size=3),
    max_leaves=8,
)


def _paths(node, prefix=()):
    yield prefix
    children = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for key, child in children:
        yield from _paths(child, (*prefix, key))


@settings(max_examples=300)
@given(st.data())
def test_any_corruption_gives_a_document_error_never_a_crash(data):
    doc = spec_example()
    where = data.draw(st.sampled_from(list(_paths(doc))[1:]))
    node = doc
    for key in where[:-1]:
        node = node[key]
    node[where[-1]] = data.draw(json_values)
    try:
        Document.from_dict(doc, strict=data.draw(st.booleans()))
    except DocumentError as error:
        assert error.problems and all(": " in p for p in error.problems)


def test_a_huge_finite_origin_is_a_document_error_not_an_overflow():
    # found by the corruption test: the side view's origin row at the largest float puts every key point's Y
    # beyond what the disagreement can hold
    doc = spec_example()
    doc["views"]["side"]["origin"][1] = 1.7976931348623157e308
    with pytest.raises(DocumentError) as caught:
        Document.from_dict(doc)
    assert any("off its epipolar line" in p and "inf pixels" in p for p in caught.value.problems)


# -- lookups ----------------------------------------------------------------------------------------------
def test_missing_part_error_names_it_and_is_a_key_error():
    doc = Document.from_dict(spec_example())
    with pytest.raises(KeyError) as info:
        doc.part("arm")
    assert isinstance(info.value, DocumentError) and isinstance(info.value, UnknownPartError)
    assert str(info.value) == 'parts: no part named "arm"; the parts are "torso"'


# -- images -----------------------------------------------------------------------------------------------
def test_pixels_are_rgb_decoded_lazily_and_cached(tmp_path):
    rgb = np.zeros((4, 5, 3), np.uint8)
    rgb[0, 0] = (255, 0, 0)  # red
    write_png(tmp_path / "front.png", rgb)
    view = ViewSpec("front.png", (2, 2), 2.0, base_dir=tmp_path)
    assert view._pixels is None
    assert view.pixels[0, 0].tolist() == [255, 0, 0] and view.shape == (4, 5)
    assert view.pixels is view.pixels and not view.pixels.flags.writeable


def test_alpha_is_composited_on_white_and_gray_becomes_rgb(tmp_path):
    bgra = np.zeros((2, 2, 4), np.uint8)
    bgra[0, 0] = (0, 0, 0, 0)  # transparent -> white
    bgra[0, 1] = (0, 0, 255, 255)  # opaque red
    bgra[1, 0] = (0, 0, 0, 128)  # half black
    cv2.imwrite(str(tmp_path / "a.png"), bgra)
    pixels = ViewSpec("a.png", (0, 0), 1.0, base_dir=tmp_path).pixels
    assert pixels[0, 0].tolist() == [255, 255, 255]
    assert pixels[0, 1].tolist() == [255, 0, 0]
    assert pixels[1, 0].tolist() == [127, 127, 127]
    gray = ViewSpec.from_array(np.array([[0, 200]], np.uint8)).pixels
    assert gray.shape == (1, 2, 3) and gray[0, 1].tolist() == [200, 200, 200]


def test_from_array_defaults_and_data_uri_round_trip(tmp_path):
    rgb = drawing(40, 30)
    view = ViewSpec.from_array(rgb)
    assert view.image is None and view.origin == (15.0, 20.0) and view.pixels_per_unit == 20.0
    rgb[0, 0] = 0  # the view holds its own copy
    assert not np.array_equal(view.pixels, rgb)
    doc = Document({"front": view, "side": ViewSpec.from_array(drawing(40, 20, seed=3))})
    data = doc.to_dict()
    assert data["views"]["front"]["image"].startswith("data:image/png;base64,")
    back = Document.from_dict(data)
    assert np.array_equal(back.views["front"].pixels, view.pixels)
    assert back == doc  # an in-memory image equals a data: URI of the same pixels
    doc.save(tmp_path / "d.json")
    loaded = Document.load(tmp_path / "d.json")
    assert loaded == doc and np.array_equal(loaded.views["side"].pixels, doc.views["side"].pixels)


def test_a_bad_data_uri_is_named_at_load_or_when_its_pixels_are_read(tmp_path):
    data = spec_example()
    png = base64.b64encode(cv2.imencode(".png", drawing(40, 30))[1].tobytes()).decode("ascii")
    bad = {
        "data:image/png;base64,!!!": "the data: URI is not valid base64",
        "data:image/png;base64,AAAA": r"the data: URI does not hold a PNG file \(its first bytes are b'\\x00\\x00",
        "data:image/png;base64," + png[:40]: "cannot decode the image",  # a PNG cut short
    }
    for image, problem in bad.items():
        data["views"]["front"]["image"] = image
        doc = Document.from_dict(data)  # from_dict does not look at images by default
        with pytest.raises(DocumentError, match=rf"^views.front.image: {problem}"):
            _ = doc.views["front"].pixels
        (tmp_path / "doc.json").write_text(json.dumps(data))
        write_png(tmp_path / "side.png", drawing(seed=2))
        if "cannot decode" not in problem:  # the payload is checked at load; decoding waits for the pixels
            with pytest.raises(DocumentError, match=rf"^views.front.image: {problem}"):
                Document.load(tmp_path / "doc.json")


def test_nan_or_infinity_in_a_file_is_refused_at_load_naming_the_key(tmp_path):
    # Python's json reads the non-JSON tokens NaN and Infinity; the file could then never be saved again
    path = example_folder(tmp_path)
    text = path.read_text()
    path.write_text(text[:-1] + ', "note": {"weights": [1, NaN]}, "other": Infinity}')
    with pytest.raises(DocumentError) as caught:
        Document.load(path)
    assert caught.value.problems == [
        "note.weights[1]: NaN is not a JSON number (JSON has no NaN or Infinity)",
        "other: Infinity is not a JSON number (JSON has no NaN or Infinity)",
    ]


def test_missing_image_file_is_named_at_load_or_when_pixels_are_read(tmp_path):
    path = example_folder(tmp_path)
    (tmp_path / "side.png").unlink()
    assert problems_of(json.loads(path.read_text()), base_dir=tmp_path, check_images=True) == [
        f"views.side.image: file not found: 'side.png' (looked in {tmp_path})"
    ]
    with pytest.raises(DocumentError, match="views.side.image: file not found: 'side.png'"):
        Document.load(path)
    doc = Document.load(path, check_images=False)  # the annotations still load
    assert doc.part_names == ["torso"] and doc.views["front"].shape == (40, 30)
    with pytest.raises(
        DocumentError, match=re.escape(f"views.side.image: file not found: 'side.png' (looked in {tmp_path})")
    ):
        _ = doc.views["side"].pixels


@pytest.mark.parametrize("image", ["../front.png", "a/../../front.png", "/etc/front.png", "C:\\front.png"])
def test_image_paths_leaving_the_folder_are_refused_unless_allowed(image):
    data = spec_example()
    data["views"]["front"]["image"] = image
    assert problems_of(data) == [
        f"views.front.image: {image!r} leaves the document's folder; pass allow_outside=True to allow it"
    ]
    assert Document.from_dict(data, allow_outside=True).views["front"].image == image


def test_paths_that_stay_inside_are_fine():
    data = spec_example()
    data["views"]["front"]["image"] = "img/../front.png"
    data["views"]["side"]["image"] = "./drawings/side.png"
    assert Document.from_dict(data).to_dict() == data


# -- saving -----------------------------------------------------------------------------------------------
def test_save_and_load_in_the_same_folder_keeps_the_paths(tmp_path):
    path = example_folder(tmp_path)
    doc = Document.load(path)
    assert doc.base_dir == tmp_path
    doc.save(tmp_path / "copy.json")
    assert json.loads((tmp_path / "copy.json").read_text()) == spec_example()
    assert Document.load(tmp_path / "copy.json") == doc


def test_save_rebases_relative_paths_and_embeds_images_that_would_leave(tmp_path):
    write_png(tmp_path / "project" / "img" / "front.png", drawing(seed=1))
    write_png(tmp_path / "project" / "img" / "side.png", drawing(seed=2))
    data = spec_example()
    data["views"]["front"]["image"], data["views"]["side"]["image"] = "img/front.png", "img/side.png"
    (tmp_path / "project" / "doc.json").write_text(json.dumps(data))
    doc = Document.load(tmp_path / "project" / "doc.json")
    pixels = {name: doc.views[name].pixels for name in ("front", "side")}

    (tmp_path / "project" / "img" / "sub").mkdir()
    doc.save(tmp_path / "project" / "img" / "sub" / "deeper.json")  # the images would be at ../: embedded
    deeper = json.loads((tmp_path / "project" / "img" / "sub" / "deeper.json").read_text())
    png = (tmp_path / "project" / "img" / "front.png").read_bytes()
    assert deeper["views"]["front"]["image"].startswith("data:image/png;base64,")
    assert Document.from_dict(deeper).views["front"].pixels.tobytes() == pixels["front"].tobytes()
    assert len(deeper["views"]["front"]["image"]) == len("data:image/png;base64,") + 4 * -(-len(png) // 3)

    doc.save(tmp_path / "above.json")  # the images are below: rebased
    above = json.loads((tmp_path / "above.json").read_text())
    assert above["views"]["side"]["image"] == "project/img/side.png"
    loaded = Document.load(tmp_path / "above.json")
    assert np.array_equal(loaded.views["side"].pixels, pixels["side"])
    assert doc.views["front"].image == "img/front.png"  # saving leaves the document unchanged


def test_save_embeds_non_png_images_as_png_and_outside_paths(tmp_path):
    rgb = drawing(seed=4)
    cv2.imwrite(str(tmp_path / "front.bmp"), rgb[:, :, ::-1])
    write_png(tmp_path / "side.png", drawing(seed=5))
    data = spec_example()
    data["views"]["front"]["image"] = "../front.bmp"
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "doc.json").write_text(json.dumps(data))
    doc = Document.load(tmp_path / "sub" / "doc.json", allow_outside=True, check_images=False)
    doc.views["side"].image = "../side.png"
    doc.save(tmp_path / "sub" / "doc.json")
    saved = Document.load(tmp_path / "sub" / "doc.json")  # no path leaves the folder any more
    assert all(v.image.startswith("data:image/png;base64,") for v in saved.views.values())
    assert np.array_equal(saved.views["front"].pixels, rgb)


@pytest.mark.parametrize("name", ["character.glb", "character.OBJ", "front.png"])
def test_save_refuses_a_mesh_or_image_file_name(tmp_path, name):
    # model.save("out.glb") beside model.mesh.export("out.glb") wrote JSON into a .glb file
    with pytest.raises(ValueError, match="save to a .json file, and export the mesh"):
        Document.load(sample_path()).save(tmp_path / name)
    assert not (tmp_path / name).exists()


def test_save_is_atomic_when_replace_fails(tmp_path, monkeypatch):
    path = example_folder(tmp_path)
    before = path.read_bytes()
    doc = Document.load(path)
    doc.parts[0].name = "renamed"

    def boom(*args):
        raise OSError("disk full")

    monkeypatch.setattr(document_module.os, "replace", boom)
    with pytest.raises(OSError, match="disk full"):
        doc.save(path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["doc.json", "front.png", "side.png"]


def test_save_is_atomic_when_writing_fails_midway(tmp_path, monkeypatch):
    path = example_folder(tmp_path)
    before = path.read_bytes()

    def boom(fd):
        raise OSError("I/O error")

    monkeypatch.setattr(document_module.os, "fsync", boom)
    with pytest.raises(OSError, match="I/O error"):
        Document.load(path).save(path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["doc.json", "front.png", "side.png"]


def test_save_replaces_the_file_and_keeps_its_permissions(tmp_path):
    path = example_folder(tmp_path)
    os.chmod(path, 0o640)
    doc = Document.load(path)
    doc.parts[0].name = "chest"
    doc.save(path)
    assert Document.load(path).part_names == ["chest"]
    assert path.stat().st_mode & 0o777 == 0o640
    assert path.read_text().endswith("\n")


def test_save_errors_name_the_file_asked_for_not_the_temporary_one(tmp_path):
    doc = Document.load(example_folder(tmp_path))
    (tmp_path / "folder.json").mkdir()
    with pytest.raises(IsADirectoryError, match=r"^cannot save to '.*folder.json': it is a folder$"):
        doc.save(tmp_path / "folder.json")
    with pytest.raises(
        FileNotFoundError, match=r"^cannot save to '.*nowhere/doc.json': the folder '.*nowhere' does not"
    ):
        doc.save(tmp_path / "nowhere" / "doc.json")
    kept = tmp_path / "kept.json"
    kept.write_text("{}")
    kept.chmod(0o444)
    with pytest.raises(PermissionError, match=r"^cannot save to '.*kept.json': the file is read-only$"):
        doc.save(kept)
    assert kept.read_text() == "{}"
    assert not any(p.name.endswith(".tmp") for p in tmp_path.rglob("*"))


def test_save_through_a_symbolic_link_replaces_the_file_it_names(tmp_path):
    path = example_folder(tmp_path)
    link = tmp_path / "link.json"
    link.symlink_to(path.name)
    doc = Document.load(link)
    doc.parts[0].name = "chest"
    doc.save(link)
    assert link.is_symlink() and Document.load(path).part_names == ["chest"]


def test_load_refuses_a_file_that_is_not_utf8(tmp_path):
    path = example_folder(tmp_path)
    path.write_bytes(path.read_bytes().replace(b'"torso"', '"t\u00eate"'.encode("latin-1")))
    with pytest.raises(DocumentError, match=r"^document: .*doc.json is not UTF-8 text \(byte \d+\); save it as UTF-8$"):
        Document.load(path)


def test_image_problems_name_an_undecodable_image_and_points_outside_their_image(tmp_path):
    path = example_folder(tmp_path)  # 40 x 30 front, spec example points up to (292, 300)
    (tmp_path / "side.png").write_bytes(b"not a png")
    # the side image cannot be decoded, so the side's points (its key points, the addition) are not checked
    assert Document.load(path).image_problems() == [
        "views.side.image: cannot decode the image (9 bytes)",
        "parts[0].alignment.front: point 0 (256, 300) lies outside the front image (30 x 40 pixels)",
        "parts[0].erosions[0].points: point 0 (220, 150) lies outside the front image (30 x 40 pixels)",
        "parts[0].marks[0].points: point 0 (300, 200) lies outside the front image (30 x 40 pixels)",
    ]
    write_png(tmp_path / "side.png", drawing(600, 600))
    write_png(tmp_path / "front.png", drawing(600, 600))
    assert Document.load(path).image_problems() == []


def test_epipolar_problem_says_when_the_views_are_calibrated_apart():
    data = spec_example()
    data["views"]["side"]["origin"][1] = 466.0  # the side's origin row 14 pixels higher
    problems = problems_of(data)
    assert len(problems) == 3
    assert problems[0] == (
        'parts[0].alignment: key point 0 of part "torso" is 14 pixels off its epipolar line (front y=300, '
        "side y=300; the front's epipolar line is side y=286, as the views' origin rows are 480 and 466 and their "
        "pixels per unit 220 and 220); the views must agree within 1 pixel"
    )


def test_from_images_names_the_view_in_its_errors(tmp_path):
    write_png(tmp_path / "front.png", drawing())
    with pytest.raises(DocumentError, match=r"^side.image: file not found: 'nope.png'"):
        Document.from_images(tmp_path / "front.png", tmp_path / "nope.png")
    with pytest.raises(DocumentError, match=r"^front: expected an \(H, W\), \(H, W, 3\) or \(H, W, 4\) image"):
        Document.from_images(np.zeros((4, 4, 2), np.uint8), tmp_path / "front.png")
    with pytest.raises(DocumentError, match="^side: expected an image array or a path to an image file, got NoneType"):
        Document.from_images(tmp_path / "front.png", None)


def test_from_images_takes_anything_with_the_array_interface_such_as_a_pil_image():
    class Picture:  # what PIL.Image.Image offers numpy
        def __init__(self, rgb):
            self.__array_interface__ = rgb.__array_interface__
            self._rgb = rgb

    rgb = drawing()
    doc = Document.from_images(Picture(rgb), rgb)
    assert np.array_equal(doc.views["front"].pixels, rgb)


def test_load_reports_invalid_json(tmp_path):
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(DocumentError, match=r"^document: .*bad.json is not valid JSON"):
        Document.load(tmp_path / "bad.json")


# -- constructors -----------------------------------------------------------------------------------------
def test_from_images_shares_the_origin_row_and_scale(tmp_path):
    doc = Document.from_images(drawing(60, 40), drawing(60, 24, seed=1))
    front, side = doc.views["front"], doc.views["side"]
    assert front.origin == (20.0, 30.0) and side.origin == (12.0, 30.0)
    assert front.pixels_per_unit == side.pixels_per_unit == 30.0
    assert doc.parts == [] and doc.validate() == []
    files = Document.from_images(
        write_png(tmp_path / "f.png", drawing()),
        str(write_png(tmp_path / "s.png", drawing())),
        origin=(10, 35),
        pixels_per_unit={"front": 20, "side": 20},
    )
    assert files.base_dir == tmp_path and files.views["side"].image == "s.png"
    assert files.views["front"].origin == (10.0, 35.0) and files.views["side"].pixels_per_unit == 20.0
    files.save(tmp_path / "doc.json")
    assert Document.load(tmp_path / "doc.json") == files


def test_from_images_in_two_folders_rebases_onto_the_front_folder(tmp_path):
    front = write_png(tmp_path / "a" / "front.png", drawing())
    side = write_png(tmp_path / "b" / "side.png", drawing(seed=1))
    doc = Document.from_images(front, side)
    assert doc.to_dict()["views"]["side"]["image"] == "../b/side.png"
    doc.save(tmp_path / "doc.json")
    assert Document.load(tmp_path / "doc.json").to_dict()["views"]["side"]["image"] == "b/side.png"


@pytest.mark.skipif(
    importlib.util.find_spec("ortho_widgets.geometry.sheets") is None,
    reason="ortho_widgets.geometry.sheets (split_sheet) is not written yet",
)
def test_from_sheet_is_split_sheet_into_two_views():
    from ortho_widgets.geometry.sheets import split_sheet

    sheet = np.full((80, 120, 3), 255, np.uint8)
    cv2.rectangle(sheet, (20, 10), (40, 70), (0, 0, 0), 2)
    cv2.rectangle(sheet, (85, 10), (95, 70), (0, 0, 0), 2)
    split = split_sheet(sheet)
    doc = Document.from_sheet(sheet)
    front, side = doc.views["front"], doc.views["side"]
    assert np.array_equal(front.pixels, split.front) and np.array_equal(side.pixels, split.side)
    assert front.shape == side.shape == (80, 60)
    assert front.origin == split.origin_front and side.origin == split.origin_side
    assert front.origin[1] == side.origin[1]  # one ground row: the epipolar rows agree
    assert front.pixels_per_unit == side.pixels_per_unit == split.pixels_per_unit
    assert doc.validate() == [] and Document.from_dict(doc.to_dict()) == doc


def test_from_sheet_refuses_a_sheet_with_a_blank_half():
    sheet = np.full((80, 120, 3), 255, np.uint8)
    with pytest.raises(DocumentError) as caught:
        Document.from_sheet(sheet)
    assert caught.value.problems == [
        "sheet: its left half (front) shows no drawing",
        "sheet: its right half (side) shows no drawing",
    ]
    cv2.rectangle(sheet, (20, 10), (40, 70), (0, 0, 0), 2)
    with pytest.raises(DocumentError, match=r"^sheet: its right half \(side\) shows no drawing$"):
        Document.from_sheet(sheet)


# -- schema -----------------------------------------------------------------------------------------------
def test_schema_is_valid_draft_2020_12_and_accepts_the_spec_example():
    jsonschema.Draft202012Validator.check_schema(schema())
    assert schema()["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    jsonschema.Draft202012Validator(schema()).validate(spec_example())


@pytest.mark.parametrize(
    "mutate",
    [
        _set("format", "foo"),
        _set("version", 2),
        _set("views.side", ...),
        _set("views.front.pixels_per_unit", -3),
        _set("views.front.origin", [1.0]),
        _set("views.side.flip", "no"),
        _set("views.front.image", "data:text/x,1"),
        _set("views.front.image", "data:image/jpeg;base64,/9j/4AAQ"),
        _set("views.front.flip", True),
        _set("parts.0.name", ""),
        _set("parts.0.alignment.front", [[True, 300.0], [256.0, 220.0], [256.0, 140.0]]),
        _set("parts.0.marks.0.width", None),
        _set("parts.0.alignment.front", [[1, 2]]),
        _set("parts.0.alignment", ...),
        _set("parts.0.additions.0.view", "top"),
        _set("parts.0.marks.0.kind", "line"),
        _set("parts.0.marks.0.width", 0),
        _set("parts.0.erosions.0.points", [[1, 2, 3], [4, 5, 6]]),
    ],
)
def test_schema_rejects_what_the_loader_rejects(mutate):
    data = mutate(spec_example())
    assert not jsonschema.Draft202012Validator(schema()).is_valid(data)
    with pytest.raises(DocumentError):
        Document.from_dict(data)


# -- speed ------------------------------------------------------------------------------------------------
def test_a_document_with_64_parts_round_trips():
    # its speed is measured by benchmarks/core.py (docs/benchmarks.md), not here
    data = spec_example()
    torso = data["parts"][0]
    data["parts"] = [json.loads(json.dumps({**torso, "name": f"part{i}"})) for i in range(64)]
    doc = Document.from_dict(data)
    assert doc.to_dict() == data and len(doc.parts) == 64
